cmake_minimum_required(VERSION 3.25)
project(semloc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SEMLOC_WERROR "Treat warnings as errors" OFF)
option(SEMLOC_BUILD_BENCH "Build the benchmarks in tools/bench" ON)
option(SEMLOC_FUZZ "Link the fuzz targets of tools/fuzz with libFuzzer (clang; preset fuzz)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(SEMLOC_WERROR)
  add_compile_options(-Werror)
endif()

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(GTest REQUIRED)
pkg_check_modules(SERD REQUIRED IMPORTED_TARGET serd-0)
pkg_check_modules(RE2 REQUIRED IMPORTED_TARGET re2)

enable_testing()
include(GoogleTest)
# Every test makes its scratch files under build/<preset>/test-tmp (TMPDIR),
# which the fixture below empties at the start of each ctest run: a failed
# test's files stay there for inspection until the next run, and runs do not
# pile up in /tmp. semloc_test() and semloc_add_test() give tests both.
set(SEMLOC_TEST_TMPDIR ${CMAKE_BINARY_DIR}/test-tmp)
add_test(NAME semloc_test_tmpdir
         COMMAND ${CMAKE_COMMAND} -DDIR=${SEMLOC_TEST_TMPDIR}
                 -P ${PROJECT_SOURCE_DIR}/cmake/fresh_directory.cmake)
set_tests_properties(semloc_test_tmpdir PROPERTIES FIXTURES_SETUP semloc_test_tmpdir)
include(cmake/semloc.cmake)

# Path of the repository, so that tests and the demo find bundled data.
set(SEMLOC_SOURCE_DIR "${CMAKE_SOURCE_DIR}")

# One folder per stage of the data flow (DESIGN.md); a stage links only to
# the stages before it in this list.
add_subdirectory(src/common)
add_subdirectory(src/kb)
add_subdirectory(src/rules)
add_subdirectory(src/ontology)
add_subdirectory(src/map)
add_subdirectory(src/log)
add_subdirectory(src/contextmap)
add_subdirectory(src/imageio)
add_subdirectory(src/vision)
add_subdirectory(src/filter)
add_subdirectory(src/context)
add_subdirectory(src/localize)
add_subdirectory(src/calibrate)
add_subdirectory(src/render)
add_subdirectory(src/plan)
add_subdirectory(src/sim)
add_subdirectory(src/service)
add_subdirectory(src/cli)

# `cmake --install BUILD --prefix P`: P/bin/semloc, its image codec module in
# P/lib/semloc, and the files it reads when no option names others (rules,
# ontology, schemas, the demo's data) in P/share/semloc
# (src/common/install_layout.h).
install(TARGETS semloc RUNTIME DESTINATION bin)
install(TARGETS semloc_imageio_module LIBRARY DESTINATION lib/semloc)
install(DIRECTORY rules ontology schema DESTINATION share/semloc)
install(DIRECTORY data/maps data/logs data/vision DESTINATION share/semloc/data)

add_subdirectory(tests)
add_subdirectory(tools/fuzz)
if(SEMLOC_BUILD_BENCH)
  add_subdirectory(tools/bench)
endif()
