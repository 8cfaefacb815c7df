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
. "$ROOT/tools/bench/lib/interleaved.sh"
bench_require localize_bench.sh "$BENCH" "$BASELINE"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
bench_interleave "$dir" "$BENCH" "$BASELINE" "$RUNS" "$CORE"
PYTHONPATH="$ROOT/tools/bench/lib" python3 - "$dir" "$RUNS" "${BASELINE:+1}" <<'PY'
import sys
from bench_table import Checks, medians, print_table
d, runs, has_base = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "1"
ms, wall = medians(d, "new", runs)
base = medians(d, "base", runs)[0] if has_base else {}
print_table(ms, wall, base, runs, name_width=45, col_width=9, decimals=3, speedup_decimals=2,
            sort=True)
checks = Checks("target <= {limit}", ".3f")
checks.check("contextual update, 10,000 particles, cpu ms", ms["BM_Update/contextual/10000"], 2.0)
for n in (1000, 10000):
    r = ms[f"BM_Update/contextual/{n}"] / ms[f"BM_Update/metric/{n}"]
    print(f"INFO  contextual / metric cost at {n} particles: {r:.2f}")
for model in ("contextual", "metric"):
    r = ms[f"BM_MapSize/{model}/1500"] / ms[f"BM_MapSize/{model}/15"]
    checks.check(f"{model}: cost at 1,500 / 15 landmarks", r, 2.0)
print("INFO  resampling 10,000 particles (systematic + KLD bins): %.3f ms" % ms["BM_Resample"])
sys.exit(0 if checks.ok else 1)
PY
