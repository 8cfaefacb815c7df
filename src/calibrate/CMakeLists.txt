# Calibration (docs/calibration.md): sensor noise, detection probability and
# odometry noise measured from a detection log with ground truth. Uses the
# localizer's odometry decomposition (localize/motion_model.h).
semloc_library(calibrate
  SOURCES sensor_calibration.cc
  DEPS semloc_common semloc_map semloc_log semloc_localize)
semloc_test(semloc_calibrate_test
  SOURCES sensor_calibration_test.cc calibrate_cli_test.cc
  DEPS semloc_calibrate semloc_test_support)
