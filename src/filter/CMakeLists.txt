# The false-positive filter (detection_filter.h): the plausibility rules
# evaluated frame-scoped (plausibility_filter.h).
semloc_library(filter
  SOURCES plausibility_filter.cc landmark_check.cc
  DEPS semloc_common semloc_log semloc_map semloc_rules semloc_contextmap)
semloc_test(semloc_filter_test
  SOURCES plausibility_filter_test.cc landmark_check_test.cc filter_cli_test.cc
  DEPS semloc_filter semloc_test_support)
