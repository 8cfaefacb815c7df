add_library(semloc_test_support STATIC process.cc)
target_include_directories(semloc_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(semloc_test_support PRIVATE
  SEMLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SEMLOC_BINARY="$<TARGET_FILE:semloc>")
add_dependencies(semloc_test_support semloc)
