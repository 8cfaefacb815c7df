semloc_library(common
  SOURCES error.cc diagnostic.cc text.cc geometry.cc json_lines.cc json_document.cc
          output_file.cc install_layout.cc
  DEPS nlohmann_json::nlohmann_json)
semloc_test(semloc_common_test
  SOURCES diagnostic_test.cc text_test.cc geometry_test.cc json_lines_test.cc json_document_test.cc
          output_file_test.cc install_layout_test.cc
          counter_random_test.cc
  DEPS semloc_common)
