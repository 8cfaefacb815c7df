# Benchmarks: one executable or script per stage.

# kb_bench: the fact store against an SQLite in-memory table (src/kb/README.md).
if(NOT TARGET benchmark::benchmark)
  find_package(benchmark REQUIRED)
endif()
add_executable(kb_bench kb_bench.cc)
target_link_libraries(kb_bench PRIVATE semloc_kb SQLite::SQLite3 benchmark::benchmark)

# map_bench: map geometry queries at 16 vs 1,600 landmarks (src/map).
add_executable(map_bench map_bench.cc)
target_link_libraries(map_bench PRIVATE semloc_map benchmark::benchmark)
target_compile_definitions(map_bench PRIVATE SEMLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# vision_bench: a 640 x 480 frame against 1/4/16 object models, one core.
add_executable(vision_bench vision_bench.cc)
target_link_libraries(vision_bench PRIVATE semloc_vision semloc_vision_testdata benchmark::benchmark)

# localize_bench: one localizer update at 1,000 / 10,000 particles, both
# models, and against map size (src/localize; ratios: tools/results/localize_bench.sh).
add_executable(localize_bench localize_bench.cc)
target_link_libraries(localize_bench PRIVATE semloc_localize benchmark::benchmark)

# rules_frame_bench: frame-scoped rule evaluation, 50 rules, 10^4 / 10^5 static
# facts, 20 detections a frame (src/rules; driven by tools/bench/rules/run.sh).
add_executable(rules_frame_bench rules/frame_bench.cc)
target_link_libraries(rules_frame_bench PRIVATE semloc_rules benchmark::benchmark)

# rules_closure_bench: non-linear transitive closure and repeated body atoms
# on a chain, each against a baseline program deriving the same tuples
# (src/rules; ratios checked by tools/bench/rules/closure.sh).
add_executable(rules_closure_bench rules/closure_bench.cc)
target_link_libraries(rules_closure_bench PRIVATE semloc_rules benchmark::benchmark)

# plan_bench: the active planner, 12 actions x 5,000 particles on
# paper_corridor.json against the brute-force eq 19 (src/plan; prints the
# ratio to the 10 ms target and the speedup).
if(TARGET semloc_plan)
  add_executable(plan_bench plan_bench.cc)
  target_link_libraries(plan_bench PRIVATE semloc_plan benchmark::benchmark)
  target_compile_definitions(plan_bench PRIVATE SEMLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
