# cmake -DDIR=<path> -P fresh_directory.cmake: leaves DIR existing and empty
# (the tests' scratch directory at the start of a ctest run).
if(NOT DIR)
  message(FATAL_ERROR "fresh_directory.cmake: set -DDIR=<path>")
endif()
file(REMOVE_RECURSE "${DIR}")
file(MAKE_DIRECTORY "${DIR}")
