#!/usr/bin/env bash
# Runs tools/bench/localize_bench (Google Benchmark, one core) and states the
# localizer's speed targets (issue 6) as ratios measured in the same run:
#   - one update (motion + 8 detections) at 10,000 particles, contextual: <= 2 ms
#   - contextual / metric cost at 1,000 and 10,000 particles (reported)
#   - cost at 1,500 vs 15 landmarks (constant density), both models: <= 2x
# Exits 1 when a target is missed. The targets are checked on CPU time (the
# benchmark is single-threaded and pinned to one core, so its CPU time is
# the one-core cost even when other jobs share the machine and inflate wall
# time); wall times are printed beside them.
#
#   BENCH=build/default/tools/bench/localize_bench tools/results/localize_bench.sh
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BENCH=${BENCH:-$ROOT/build/default/tools/bench/localize_bench}
[[ -x $BENCH ]] || { echo "localize_bench.sh: no benchmark binary at $BENCH (set BENCH)" >&2; exit 2; }
json=$(mktemp)
trap 'rm -f "$json"' EXIT
taskset -c 0 "$BENCH" --benchmark_format=json --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true > "$json" 2>/dev/null ||
  "$BENCH" --benchmark_format=json --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true > "$json"
python3 - "$json" <<'PY'
import json, sys
data = json.load(open(sys.argv[1]))
ms, wall = {}, {}
for b in data["benchmarks"]:
    if b.get("aggregate_name") != "median": continue
    name = b["run_name"]
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
    ms[name] = b["cpu_time"] * scale
    wall[name] = b["real_time"] * scale
print(f"{'benchmark (medians of 3)':45s} {'cpu ms':>9s} {'wall ms':>9s}")
for k, v in sorted(ms.items()):
    print(f"{k:45s} {v:9.3f} {wall[k]:9.3f}")
ok = True
def check(text, value, limit):
    global ok
    good = value <= limit
    ok &= good
    print(f"{'PASS' if good else 'FAIL'}  {text}: {value:.3f} (target <= {limit})")
ctx10k = ms["BM_Update/contextual/10000"]
check("contextual update, 10,000 particles, cpu ms", ctx10k, 2.0)
for n in (1000, 10000):
    r = ms[f"BM_Update/contextual/{n}"] / ms[f"BM_Update/metric/{n}"]
    print(f"INFO  contextual / metric cost at {n} particles: {r:.2f}")
for model in ("contextual", "metric"):
    r = ms[f"BM_MapSize/{model}/1500"] / ms[f"BM_MapSize/{model}/15"]
    check(f"{model}: cost at 1,500 / 15 landmarks", r, 2.0)
print("INFO  resampling 10,000 particles (systematic + KLD bins): %.3f ms" % ms["BM_Resample"])
sys.exit(0 if ok else 1)
PY
