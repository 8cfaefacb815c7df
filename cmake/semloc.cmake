# semloc_library(NAME SOURCES ... DEPS ...): one stage library, semloc_<NAME>,
# whose public headers are included as "<stage>/<header>.h" from src/.
function(semloc_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(semloc_${name} STATIC ${ARG_SOURCES})
  target_include_directories(semloc_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(semloc_${name} PUBLIC ${ARG_DEPS})
  target_compile_definitions(semloc_${name} PRIVATE
    SEMLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

# semloc_test(NAME SOURCES ... DEPS ...): a GoogleTest executable registered
# with ctest, one ctest entry per TEST().
function(semloc_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    SEMLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SEMLOC_BINARY="$<TARGET_FILE:semloc>")
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "SEMLOC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()
