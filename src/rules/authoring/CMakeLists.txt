# Rule authoring tools behind `semloc rules test | fmt | lint` (rules/README.md):
# the .test file parser and runner, the formatter and the linter. Depends on
# semloc_contextmap for the geometry functors a test case's map needs (the
# target is defined later in the stage order; CMake resolves link targets at
# generate time).
semloc_library(rules_authoring
  SOURCES test_file.cc test_runner.cc formatter.cc linter.cc
  DEPS semloc_rules semloc_kb semloc_common semloc_map semloc_ontology semloc_contextmap
       nlohmann_json::nlohmann_json)
semloc_test(semloc_rules_authoring_test
  SOURCES test_file_test.cc test_runner_test.cc formatter_test.cc linter_test.cc
          rules_authoring_cli_test.cc
  DEPS semloc_rules_authoring semloc_test_support)
# The shipped rule sets' regression tests, with full rule coverage
# (rules/tests/*.test, rules/README.md).
semloc_add_test(NAME rules_authoring.shipped_rule_tests
         COMMAND $<TARGET_FILE:semloc> rules test rules/ --coverage --threshold 100
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(rules_authoring.shipped_rule_tests PROPERTIES TIMEOUT 120 LABELS "rules")
# The shipped rule programs stay in the formatter's canonical layout, so that
# `semloc rules fmt` on them changes nothing (a reformat shows up as a diff
# here, not in the next author's change).
file(GLOB _shipped_rule_programs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/rules/*.dl)
list(SORT _shipped_rule_programs)
semloc_add_test(NAME rules_authoring.shipped_rules_formatted
         COMMAND $<TARGET_FILE:semloc> rules fmt --check ${_shipped_rule_programs}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(rules_authoring.shipped_rules_formatted PROPERTIES TIMEOUT 60 LABELS "rules")
