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
    PROPERTIES ENVIRONMENT "TMPDIR=${SEMLOC_TEST_TMPDIR}"
               FIXTURES_REQUIRED semloc_test_tmpdir)
endfunction()

# semloc_add_test(NAME <name> COMMAND ... [WORKING_DIRECTORY ...]): add_test()
# with the scratch directory that semloc_test() gives GoogleTest cases (TMPDIR
# under the build tree, emptied by the semloc_test_tmpdir fixture).
function(semloc_add_test)
  cmake_parse_arguments(ARG "" "NAME" "" ${ARGN})
  add_test(NAME ${ARG_NAME} ${ARG_UNPARSED_ARGUMENTS})
  set_tests_properties(${ARG_NAME} PROPERTIES
    ENVIRONMENT "TMPDIR=${SEMLOC_TEST_TMPDIR}"
    FIXTURES_REQUIRED semloc_test_tmpdir)
endfunction()
