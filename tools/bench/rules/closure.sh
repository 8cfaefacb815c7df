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
[[ -x $BENCH ]] || { echo "closure.sh: no benchmark binary at $BENCH (set BENCH)" >&2; exit 2; }
[[ -z $BASELINE || -x $BASELINE ]] || { echo "closure.sh: no baseline binary at $BASELINE" >&2; exit 2; }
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
python3 - "$dir" "$RUNS" "${BASELINE:+1}" "$MAX_CLOSURE_RATIO" "$MAX_REPEAT_RATIO" <<'PY'
import json, statistics, sys
d, runs, has_base = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "1"
max_closure, max_repeat = float(sys.argv[4]), float(sys.argv[5])
def medians(prefix):
    cpu, wall = {}, {}
    for i in range(runs):
        for b in json.load(open(f"{d}/{prefix}_{i}.json"))["benchmarks"]:
            if b.get("error_occurred"):
                sys.exit(f"{prefix} binary: {b['name']}: {b.get('error_message')}")
            name = b["name"].removesuffix("/iterations:1/process_time")
            scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
            cpu.setdefault(name, []).append(b["cpu_time"] * scale)
            wall.setdefault(name, []).append(b["real_time"] * scale)
    return ({k: statistics.median(v) for k, v in cpu.items()},
            {k: statistics.median(v) for k, v in wall.items()})
ms, wall = medians("new")
base = medians("base")[0] if has_base else {}
head = f"{'benchmark (medians of %d runs)' % runs:40s} {'cpu ms':>10s} {'wall ms':>10s}"
if has_base: head += f" {'base cpu':>10s} {'speedup':>8s}"
print(head)
for k, v in ms.items():
    line = f"{k:40s} {v:10.2f} {wall[k]:10.2f}"
    if has_base and k in base: line += f" {base[k]:10.2f} {base[k] / v:7.1f}x"
    print(line)
ok = True
def check(text, value, limit):
    global ok
    good = value <= limit
    ok &= good
    print(f"{'PASS' if good else 'FAIL'}  {text}: {value:.1f} (limit {limit:g})")
for n in (500, 2000):
    r = ms[f"BM_Closure/nodes:{n}/linear:0"] / ms[f"BM_Closure/nodes:{n}/linear:1"]
    if n == 2000:
        check("non-linear / linear closure, 2000-node chain, cpu", r, max_closure)
    else:
        print(f"INFO  non-linear / linear closure, {n}-node chain, cpu: {r:.1f}")
check("2000 identical body atoms / one atom, cpu",
      ms["BM_RepeatedAtom/copies:2000"] / ms["BM_RepeatedAtom/copies:1"], max_repeat)
sys.exit(0 if ok else 1)
PY
