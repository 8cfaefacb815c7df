# Sourced by the Google Benchmark scripts (tools/results/localize_bench.sh,
# tools/bench/rules/closure.sh): runs a benchmark binary RUNS times, and a
# BASELINE binary (an older build) interleaved with it (new, old, new, ...)
# on the same core, so that both see the same load. Pinned to CORE when
# taskset works. Each run writes DIR/new_I.json (and DIR/base_I.json); the
# medians and the table come from bench_table.py beside this file.

# bench_require SCRIPT BENCH BASELINE: exit 2 when a binary is missing.
bench_require() {
  [[ -x $2 ]] || { echo "$1: no benchmark binary at $2 (set BENCH)" >&2; exit 2; }
  [[ -z $3 || -x $3 ]] || { echo "$1: no baseline binary at $3" >&2; exit 2; }
}

# bench_run BINARY OUT.json CORE: one run of every benchmark.
bench_run() {
  taskset -c "$3" "$1" --benchmark_format=json > "$2" 2>/dev/null ||
    "$1" --benchmark_format=json > "$2"
}

# bench_interleave DIR BENCH BASELINE RUNS CORE
bench_interleave() {
  local i
  for ((i = 0; i < $4; ++i)); do
    bench_run "$2" "$1/new_$i.json" "$5"
    [[ -z $3 ]] || bench_run "$3" "$1/base_$i.json" "$5"
  done
}
