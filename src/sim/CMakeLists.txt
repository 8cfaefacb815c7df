# Simulator and closed-loop evaluation (issue 7 items 4-6): a robot on a map
# executing the planner's actions with odometry and sensor noise
# (simulator.h), global-localization trials under a policy (closed_loop.h)
# and the paper's figs 5 and 6 (paper_scene.h).
if(TARGET semloc_plan)
  semloc_library(sim
    SOURCES simulator.cc closed_loop.cc paper_scene.cc gain_calibration.cc
    DEPS semloc_plan semloc_localize semloc_filter semloc_contextmap semloc_map semloc_log
         semloc_context semloc_render semloc_common Threads::Threads)
  target_compile_definitions(semloc_sim PUBLIC SEMLOC_HAVE_CLOSED_LOOP=1)
  semloc_test(semloc_sim_test
    SOURCES simulator_test.cc closed_loop_test.cc consistency_test.cc paper_scene_test.cc gain_calibration_test.cc
            sim_cli_test.cc
    DEPS semloc_sim semloc_test_support)
else()
  # The planner library is not built yet: the simulator alone.
  semloc_library(sim
    SOURCES simulator.cc
    DEPS semloc_localize semloc_map semloc_log semloc_common)
  semloc_test(semloc_sim_test SOURCES simulator_test.cc DEPS semloc_sim semloc_test_support)
endif()
