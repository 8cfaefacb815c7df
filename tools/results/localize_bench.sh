#!/usr/bin/env bash
# Runs tools/bench/localize_bench (Google Benchmark, one core) and states the
# localizer's speed targets (issue 6) as ratios measured in the same run:
#   - one update (motion + 8 detections) at 10,000 particles, contextual: <= 2 ms
#   - contextual / metric cost at 1,000 and 10,000 particles (reported)
#   - cost at 1,500 vs 15 landmarks (constant density), both models: <= 2x
# Exits 1 when a target is missed. The targets are checked on CPU time (the
# benchmark is single-threaded and pinned to one core, so its CPU time is
# the one-core cost even when other jobs share the machine and inflate wall
# time); wall times are printed beside them. Figures are medians over RUNS
# runs (default 3) of the whole benchmark.
#
# With BASELINE set to another localize_bench binary (an older build), the
# two binaries run interleaved (new, old, new, old, ...) on the same core, so
# both see the same load, and the table gains the baseline's CPU time and the
# speedup; the targets are checked on BENCH only.
#
#   BENCH=build/default/tools/bench/localize_bench tools/results/localize_bench.sh
#   BENCH=... BASELINE=/tmp/localize_bench_old RUNS=5 tools/results/localize_bench.sh
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BENCH=${BENCH:-$ROOT/build/default/tools/bench/localize_bench}
BASELINE=${BASELINE:-}
RUNS=${RUNS:-3}
CORE=${CORE:-0}
[[ -x $BENCH ]] || { echo "localize_bench.sh: no benchmark binary at $BENCH (set BENCH)" >&2; exit 2; }
[[ -z $BASELINE || -x $BASELINE ]] ||
  { echo "localize_bench.sh: no baseline binary at $BASELINE" >&2; exit 2; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
run() {  # run BINARY OUT.json: one run of every benchmark, pinned when possible
  taskset -c "$CORE" "$1" --benchmark_format=json > "$2" 2>/dev/null ||
    "$1" --benchmark_format=json > "$2"
}
for ((i = 0; i < RUNS; ++i)); do
  run "$BENCH" "$dir/new_$i.json"
  [[ -z $BASELINE ]] || run "$BASELINE" "$dir/base_$i.json"
done
python3 - "$dir" "$RUNS" "${BASELINE:+1}" <<'PY'
import json, statistics, sys
d, runs, has_base = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "1"
def medians(prefix):
    cpu, wall = {}, {}
    for i in range(runs):
        for b in json.load(open(f"{d}/{prefix}_{i}.json"))["benchmarks"]:
            if "error_occurred" in b and b["error_occurred"]:
                sys.exit(f"{prefix} binary: {b['name']}: {b.get('error_message')}")
            scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
            cpu.setdefault(b["name"], []).append(b["cpu_time"] * scale)
            wall.setdefault(b["name"], []).append(b["real_time"] * scale)
    return ({k: statistics.median(v) for k, v in cpu.items()},
            {k: statistics.median(v) for k, v in wall.items()})
ms, wall = medians("new")
base = medians("base")[0] if has_base else {}
head = f"{'benchmark (medians of %d runs)' % runs:45s} {'cpu ms':>9s} {'wall ms':>9s}"
if has_base: head += f" {'base cpu':>9s} {'speedup':>8s}"
print(head)
for k, v in sorted(ms.items()):
    line = f"{k:45s} {v:9.3f} {wall[k]:9.3f}"
    if has_base and k in base: line += f" {base[k]:9.3f} {base[k] / v:7.2f}x"
    print(line)
ok = True
def check(text, value, limit):
    global ok
    good = value <= limit
    ok &= good
    print(f"{'PASS' if good else 'FAIL'}  {text}: {value:.3f} (target <= {limit})")
check("contextual update, 10,000 particles, cpu ms", ms["BM_Update/contextual/10000"], 2.0)
for n in (1000, 10000):
    r = ms[f"BM_Update/contextual/{n}"] / ms[f"BM_Update/metric/{n}"]
    print(f"INFO  contextual / metric cost at {n} particles: {r:.2f}")
for model in ("contextual", "metric"):
    r = ms[f"BM_MapSize/{model}/1500"] / ms[f"BM_MapSize/{model}/15"]
    check(f"{model}: cost at 1,500 / 15 landmarks", r, 2.0)
print("INFO  resampling 10,000 particles (systematic + KLD bins): %.3f ms" % ms["BM_Resample"])
sys.exit(0 if ok else 1)
PY
