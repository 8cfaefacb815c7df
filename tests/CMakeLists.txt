# Cross-stage tests: the CLI end to end, conformance suites, integration.
# Unit tests live beside the code they test (src/<stage>/*_test.cc).
add_subdirectory(support)
file(GLOB _semloc_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_dir IN LISTS _semloc_test_dirs)
  if(IS_DIRECTORY ${_dir} AND EXISTS ${_dir}/CMakeLists.txt AND NOT _dir MATCHES "/support$")
    add_subdirectory(${_dir})
  endif()
endforeach()
