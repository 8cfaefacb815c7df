# Fuzz targets (fuzz_target.h): one executable per input format, and one for
# the service's requests.
#
# SEMLOC_FUZZ=ON (preset `fuzz`, clang): each target links libFuzzer and
# searches (tools/fuzz/run). Otherwise each links replay_main.cc, and ctest
# replays the target's seed inputs and its regressions/ folder — the inputs
# searches have found — so a fixed crash stays fixed in every preset.
function(semloc_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;SEEDS" ${ARGN})
  set(target fuzz_${name})
  if(SEMLOC_FUZZ)
    add_executable(${target} ${name}_fuzz.cc ${ARG_SOURCES})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} ${name}_fuzz.cc ${ARG_SOURCES} replay_main.cc)
  endif()
  target_link_libraries(${target} PRIVATE ${ARG_DEPS})
  target_compile_definitions(${target} PRIVATE SEMLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set(inputs ${ARG_SEEDS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name})
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  # The seed folders, one a line, for tools/fuzz/run.
  list(JOIN inputs "\n" inputs_lines)
  file(WRITE ${CMAKE_BINARY_DIR}/fuzz/${target}.inputs "${inputs_lines}\n")
  if(NOT SEMLOC_FUZZ)
    semloc_add_test(NAME fuzz_replay.${name} COMMAND ${target} ${inputs})
    # As tools/fuzz/run: under ASan a malloc too large for the machine fails
    # as it does outside (regressions/object_model), whatever ctest is given.
    set_tests_properties(fuzz_replay.${name} PROPERTIES TIMEOUT 300 LABELS "fuzz"
      ENVIRONMENT_MODIFICATION "ASAN_OPTIONS=string_append::allocator_may_return_null=1")
  endif()
endfunction()

set(_src ${PROJECT_SOURCE_DIR})
semloc_fuzz_target(rules_program DEPS semloc_rules semloc_rules_authoring
                   SEEDS ${_src}/rules ${_src}/tests/rules/conformance)
semloc_fuzz_target(rules_query DEPS semloc_rules)
semloc_fuzz_target(facts DEPS semloc_rules SEEDS ${_src}/tests/rules/conformance)
semloc_fuzz_target(rules_test_file DEPS semloc_rules_authoring SEEDS ${_src}/rules/tests)
semloc_fuzz_target(map DEPS semloc_map SEEDS ${_src}/data/maps ${_src}/rules/tests/maps)
semloc_fuzz_target(belief DEPS semloc_localize)
semloc_fuzz_target(detection_log DEPS semloc_log SEEDS ${_src}/data/logs)
semloc_fuzz_target(mrclam DEPS semloc_log semloc_map)
semloc_fuzz_target(turtle DEPS semloc_ontology SEEDS ${_src}/ontology)
semloc_fuzz_target(camera DEPS semloc_vision SEEDS ${_src}/data/vision/camera.json)
semloc_fuzz_target(object_model DEPS semloc_vision)
semloc_fuzz_target(training_spec DEPS semloc_vision SEEDS ${_src}/data/vision/training/box.json)
semloc_fuzz_target(image_list DEPS semloc_vision
                   SEEDS ${_src}/data/vision/sequence/images.jsonl)
semloc_fuzz_target(service SOURCES ${_src}/src/service/service_test_support.cc
                   DEPS semloc_service semloc_test_support semloc_kb SQLite::SQLite3)
# service_test_support.cc names the binary (for ServeProcess, unused here).
target_compile_definitions(fuzz_service PRIVATE SEMLOC_BINARY="$<TARGET_FILE:semloc>")
