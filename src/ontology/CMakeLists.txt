# The ontology stage: Turtle files read with serd into triple/literal facts
# (turtle_loader.h); the reasoning over them is rules/ontology.dl.
semloc_library(ontology
  SOURCES turtle_loader.cc
  DEPS semloc_common semloc_kb PkgConfig::SERD)
semloc_test(semloc_ontology_test
  SOURCES turtle_loader_test.cc
  DEPS semloc_ontology)
# The ontology rule program must pass the rule checker (unknown relations,
# types, stratification) as a user would run it.
semloc_add_test(NAME ontology_rules_check
  COMMAND $<TARGET_FILE:semloc> rules check ${PROJECT_SOURCE_DIR}/rules/ontology.dl
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(ontology_rules_check PROPERTIES
  PASS_REGULAR_EXPRESSION "ontology.dl: ok" FAIL_REGULAR_EXPRESSION "warning")
