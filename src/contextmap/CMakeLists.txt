# The contextual map in the store (contextual_map.h): map facts, ontology and
# its rules, geometry functors, node contexts (rules/context.dl).
semloc_library(contextmap
  SOURCES checked_map.cc contextual_map.cc geometry_functors.cc
  DEPS semloc_common semloc_kb semloc_rules semloc_ontology semloc_map)
semloc_test(semloc_contextmap_test
  SOURCES checked_map_test.cc geometry_functors_test.cc contextual_map_test.cc
  DEPS semloc_contextmap semloc_test_support)
