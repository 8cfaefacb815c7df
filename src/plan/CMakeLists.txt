# Active planner (paper section III, eqs 15-20): actions, observation
# prediction from the contextual map in the store, sensor confusion, expected
# entropy and information gain.
semloc_library(plan
  SOURCES candidate_grid.cc actions.cc observation_predictor.cc sensor_confusion.cc planner.cc
          route_planner.cc
  DEPS semloc_common semloc_map semloc_contextmap semloc_localize)
semloc_test(semloc_plan_test
  SOURCES actions_test.cc observation_predictor_test.cc sensor_confusion_test.cc planner_test.cc
          route_planner_test.cc plan_cli_test.cc
  DEPS semloc_plan semloc_test_support)
