# The map stage (map.h): map files, their validation and geometry, and the
# map's facts for the rule engine (map_facts.h).
semloc_library(map
  SOURCES map.cc map_loader.cc spatial_grid.cc map_facts.cc
  DEPS semloc_common semloc_kb nlohmann_json::nlohmann_json)
semloc_test(semloc_map_test
  SOURCES map_loader_test.cc map_geometry_test.cc map_facts_test.cc paper_map_test.cc
  DEPS semloc_map)
# The shipped maps against the shipped ontology through rules/ontology.dl.
semloc_test(semloc_map_ontology_test
  SOURCES map_ontology_test.cc
  DEPS semloc_map semloc_ontology semloc_rules)
# The committed maps are what tools/maps/make_maps.py writes, and valid
# against schema/map.schema.json.
semloc_add_test(NAME maps_reproducible_and_valid
  COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/maps/check_maps.py
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
