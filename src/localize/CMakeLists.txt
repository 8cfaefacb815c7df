# Localizer (paper II.B): particle filter, motion models (odometry, eq 11),
# contextual (eq 13) and metric measurement models, batch runner, metrics.
semloc_library(localize
  SOURCES topology.cc motion_model.cc measurement_model.cc particle_filter.cc pose_histogram.cc metrics.cc
          frame_step.cc runner.cc synthetic.cc belief_file.cc
  DEPS semloc_common semloc_map semloc_log semloc_context Threads::Threads
       nlohmann_json::nlohmann_json)
# The runner takes any filter::DetectionFilter (header-only interface), so the
# localizer does not link the rule engine; the CLI links the filter stage.
semloc_test(semloc_localize_test
  SOURCES topology_test.cc motion_model_test.cc measurement_model_test.cc
          particle_filter_test.cc pose_histogram_test.cc metrics_test.cc frame_step_test.cc runner_test.cc localize_cli_test.cc belief_file_test.cc
  DEPS semloc_localize semloc_test_support)
