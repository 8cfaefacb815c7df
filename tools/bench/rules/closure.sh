#!/usr/bin/env bash
# Runs rules_closure_bench (closure_bench.cc) and checks the rule engine's
# cost on non-linear recursion and on repeated body atoms as ratios to a
# baseline program measured in the same run, on CPU time (single-threaded,
# pinned to one core when taskset works, so a loaded machine inflates wall
# time but not these):
#   - non-linear / linear transitive closure of a 2000-node chain (both give
#     the same 2,001,000 paths; the non-linear rule meets ~1.3e9 join
#     results, the linear one 2e6): <= MAX_CLOSURE_RATIO (default 250; about
#     200 measured, docs/benchmarks.md: a guard, not a target met)
#   - a body of 2000 identical atoms / one atom over the same chain:
#     <= MAX_REPEAT_RATIO (default 100; ~25 measured, ~3e5 before repeated
#     atoms were planned as one premise)
# Exits 1 when a ratio is over its limit (or a result size is wrong).
# Figures are medians of RUNS runs (default 3).
#
# With BASELINE set to another rules_closure_bench binary (an older build),
# the two run interleaved (new, old, new, ...) and the table gains the
# baseline's CPU time and the speedup; the limits are checked on BENCH only.
#
#   BENCH=build/default/tools/bench/rules_closure_bench tools/bench/rules/closure.sh
#   BENCH=... BASELINE=/tmp/rules_closure_bench_old RUNS=1 tools/bench/rules/closure.sh
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../../.." && pwd)
BENCH=${BENCH:-$ROOT/build/default/tools/bench/rules_closure_bench}
BASELINE=${BASELINE:-}
RUNS=${RUNS:-3}
CORE=${CORE:-0}
MAX_CLOSURE_RATIO=${MAX_CLOSURE_RATIO:-250}
MAX_REPEAT_RATIO=${MAX_REPEAT_RATIO:-100}
. "$ROOT/tools/bench/lib/interleaved.sh"
bench_require closure.sh "$BENCH" "$BASELINE"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
bench_interleave "$dir" "$BENCH" "$BASELINE" "$RUNS" "$CORE"
PYTHONPATH="$ROOT/tools/bench/lib" python3 - "$dir" "$RUNS" "${BASELINE:+1}" \
  "$MAX_CLOSURE_RATIO" "$MAX_REPEAT_RATIO" <<'PY'
import sys
from bench_table import Checks, medians, print_table
d, runs, has_base = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "1"
max_closure, max_repeat = float(sys.argv[4]), float(sys.argv[5])
ms, wall = medians(d, "new", runs)
base = medians(d, "base", runs)[0] if has_base else {}
print_table(ms, wall, base, runs, name_width=40, col_width=10, decimals=2, speedup_decimals=1)
checks = Checks("limit {limit:g}", ".1f")
for n in (500, 2000):
    r = ms[f"BM_Closure/nodes:{n}/linear:0"] / ms[f"BM_Closure/nodes:{n}/linear:1"]
    if n == 2000:
        checks.check("non-linear / linear closure, 2000-node chain, cpu", r, max_closure)
    else:
        print(f"INFO  non-linear / linear closure, {n}-node chain, cpu: {r:.1f}")
checks.check("2000 identical body atoms / one atom, cpu",
             ms["BM_RepeatedAtom/copies:2000"] / ms["BM_RepeatedAtom/copies:1"], max_repeat)
sys.exit(0 if checks.ok else 1)
PY
