# Detection logs (JSON Lines) and the MRCLAM importer. The importer reads a
# map::Map (header only: landmark classes), so this library does not link
# semloc_map; whoever loads the map (the CLI) does.
semloc_library(log
  SOURCES detection_log.cc mrclam_importer.cc
  DEPS semloc_common nlohmann_json::nlohmann_json)
semloc_test(semloc_log_test
  SOURCES detection_log_test.cc mrclam_importer_test.cc
  DEPS semloc_log)
