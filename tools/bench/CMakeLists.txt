# Benchmarks: one executable or script per stage.
