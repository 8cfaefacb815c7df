# Detection logs (JSON Lines) and the MRCLAM importer. The importer reads a
# map::Map (its landmarks' classes and positions).
semloc_library(log
  SOURCES detection_log.cc mrclam_importer.cc
  DEPS semloc_common semloc_map nlohmann_json::nlohmann_json)
semloc_test(semloc_log_test
  SOURCES detection_log_test.cc mrclam_importer_test.cc
  DEPS semloc_log)
