add_library(semloc_cli_output STATIC output.cc validators.cc progress.cc)
target_include_directories(semloc_cli_output PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(semloc_cli_output PUBLIC CLI11::CLI11 nlohmann_json::nlohmann_json)
# The forward modes' names (AddForwardModeOption).
target_link_libraries(semloc_cli_output PRIVATE semloc_plan)

add_executable(semloc
  main.cc
  demo_commands.cc
  kb_commands.cc
  query_commands.cc
  rules_commands.cc
  map_commands.cc
  import_commands.cc
  vision_commands.cc
  localize_commands.cc
  calibrate_commands.cc
  plan_commands.cc
  sim_commands.cc
  serve_commands.cc)
target_compile_definitions(semloc PRIVATE
  SEMLOC_VERSION="${PROJECT_VERSION}"
  SEMLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(semloc PRIVATE semloc_cli_output semloc_common)
# The command line sits on top of every stage library that exists.
foreach(_stage kb rules rules_authoring ontology map log contextmap imageio vision filter context localize calibrate render plan sim service)
  if(TARGET semloc_${_stage})
    target_link_libraries(semloc PRIVATE semloc_${_stage})
  endif()
endforeach()
set_target_properties(semloc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

semloc_test(semloc_cli_test SOURCES output_test.cc validators_test.cc progress_test.cc cli_test.cc import_commands_test.cc kb_commands_test.cc DEPS semloc_cli_output semloc_test_support semloc_log semloc_kb)
# CLI11 and nlohmann-json are large header-only libraries included by every
# command file: precompile them once.
target_precompile_headers(semloc PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <string> <vector>)
