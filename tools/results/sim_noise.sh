#!/usr/bin/env bash
# Which of the simulated robot's noise sources cost the active policy its
# successes (issue 7, docs/simulator.md "Session 7")? Runs the closed loop on
# MAP once with the simulator's defaults, once with each source switched off
# alone, once noise-free, once each with more particles, and once each with
# a set outlier floor z_rand of the filter (Session 8; the default is the
# floor the map's false_positive_rate implies, or 0.05, Session 9); prints one
# markdown row per run: success_rate, median_steps, mean_plan_ms and the
# failure kinds of --trials-csv (sim::ClassifyFailure).
#
#   tools/results/sim_noise.sh                       # paper_corridor, build/default
#   SEMLOC=build/lead/bin/semloc MAP=data/maps/mrclam_semantic.json tools/results/sim_noise.sh
#
# Environment: SEMLOC (binary), MAP (default data/maps/paper_corridor.json),
# TRIALS (200), MAX_STEPS (40), SEED (1), THREADS (default: cores; results do
# not depend on it), OUT (work folder, default build/results/sim_noise),
# SIM_ARGS (extra arguments for every run), ONLY (an extended regular
# expression: only the runs whose names match, e.g. ONLY='defaults|z_rand').
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SEMLOC=${SEMLOC:-$ROOT/build/default/bin/semloc}
MAP=${MAP:-$ROOT/data/maps/paper_corridor.json}
TRIALS=${TRIALS:-200}
MAX_STEPS=${MAX_STEPS:-40}
SEED=${SEED:-1}
THREADS=${THREADS:-$(nproc)}
OUT=${OUT:-$ROOT/build/results/sim_noise}
read -r -a EXTRA <<< "${SIM_ARGS:-}"
ONLY=${ONLY:-}

[[ -x $SEMLOC ]] || { echo "sim_noise.sh: no semloc binary at $SEMLOC (set SEMLOC)" >&2; exit 2; }
mkdir -p "$OUT"

echo "| run | success_rate | median_steps | mean_plan_ms | failures |"
echo "|---|---|---|---|---|"
i=0
while IFS='|' read -r name flags; do
  i=$((i + 1))
  [[ -z $ONLY ]] || [[ $name =~ $ONLY ]] || continue
  read -r -a run_flags <<< "$flags"
  json=$("$SEMLOC" sim --map "$MAP" --policy active --trials "$TRIALS" --max-steps "$MAX_STEPS" \
    --seed "$SEED" --threads "$THREADS" --json --trials-csv "$OUT/run$i.csv" \
    "${run_flags[@]}" "${EXTRA[@]}")
  python3 - "$name" "$OUT/run$i.csv" "$json" <<'PY'
import csv, json, sys
from collections import Counter
name, csv_path, summary = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
kinds = Counter(row["failure"] for row in csv.DictReader(open(csv_path)))
fails = ", ".join(f"{k} {v}" for k, v in sorted(kinds.items()) if k != "none") or "none"
print(f"| {name} | {summary['success_rate']:.3f} | {summary['median_steps']:g} | "
      f"{summary['mean_plan_ms']:.2f} | {fails} |")
PY
done <<'RUNS'
simulator defaults|
detection certain (p_detect 1)|--p-detect-near 1 --p-detect-far 1
no misclassification|--p-misclass 0
no false positives|--false-positive-rate 0 --p-implausible 0
no odometry noise|--odometry-noise 0
no range or bearing noise|--symbol-noise-scale 0
noise-free|--noise-free
5000 particles|--particles 5000
10000 particles|--particles 10000
filter z_rand 0.05 (no map floor)|--z-rand 0.05
filter z_rand 0.02|--z-rand 0.02
filter z_rand 0.01|--z-rand 0.01
filter z_rand 0.005|--z-rand 0.005
RUNS
