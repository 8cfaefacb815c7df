#!/usr/bin/env bash
# Closed-loop results of issue 7 (targets in docs/simulator.md): the three
# policies (active, forward, random) on paper_corridor.json and
# mrclam_semantic.json, TRIALS global-localization trials of at most MAX_STEPS
# actions each, one seed, every other parameter the defaults of `semloc sim`
# (docs/simulator.md). Also replays the paper's figs 5 and 6 (`semloc sim
# scene`). Prints one table per map, then the oracle's summary on the same
# trials (`--policy oracle`, a ceiling that knows the true pose:
# docs/simulator.md "The oracle"; about 4x the active policy's time), and
# writes per-trial CSVs and the pictures to OUT.
#
#   tools/results/sim.sh                     # uses build/default/bin/semloc
#   SEMLOC=build/sim/bin/semloc TRIALS=50 tools/results/sim.sh
#
# Environment: SEMLOC (binary), OUT (work folder, default build/results/sim),
# TRIALS (default 200), MAX_STEPS (default 40), PARTICLES (default 2000),
# SEED (default 1), THREADS (default: cores; results do not depend on it),
# ORACLE (default 1; 0 skips the oracle's trials),
# SIM_ARGS (extra arguments of `semloc sim` and `semloc sim scene`, e.g.
# --no-negative-information to measure without the localizer's negative
# information on maps whose camera states p_detect).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SEMLOC=${SEMLOC:-$ROOT/build/default/bin/semloc}
OUT=${OUT:-$ROOT/build/results/sim}
TRIALS=${TRIALS:-200}
MAX_STEPS=${MAX_STEPS:-40}
PARTICLES=${PARTICLES:-2000}
SEED=${SEED:-1}
THREADS=${THREADS:-$(nproc)}
ORACLE=${ORACLE:-1}
read -r -a EXTRA <<< "${SIM_ARGS:-}"

[[ -x $SEMLOC ]] || { echo "sim.sh: no semloc binary at $SEMLOC (set SEMLOC)" >&2; exit 2; }
mkdir -p "$OUT"

for map in paper_corridor mrclam_semantic; do
  echo "== $map: $TRIALS trials, max $MAX_STEPS steps, $PARTICLES particles, seed $SEED"
  "$SEMLOC" sim --map "$ROOT/data/maps/$map.json" --policy all --trials "$TRIALS" \
    --max-steps "$MAX_STEPS" --particles "$PARTICLES" --seed "$SEED" --threads "$THREADS" \
    --trials-csv "$OUT/${map}_trials.csv" "${EXTRA[@]}" | tee "$OUT/${map}_summary.txt"
  if [[ $ORACLE != 0 ]]; then
    echo "-- $map, the oracle (knows the true pose; a ceiling, not a policy)"
    "$SEMLOC" sim --map "$ROOT/data/maps/$map.json" --policy oracle --trials "$TRIALS" \
      --max-steps "$MAX_STEPS" --particles "$PARTICLES" --seed "$SEED" --threads "$THREADS" \
      --trials-csv "$OUT/${map}_oracle_trials.csv" "${EXTRA[@]}" --json |
      tee "$OUT/${map}_oracle.json"
  fi
done

echo "== paper scene (figs 5 and 6)"
"$SEMLOC" sim scene --map "$ROOT/data/maps/paper_corridor.json" --out-dir "$OUT/scene" \
  --seed "$SEED" "${EXTRA[@]}" | tee "$OUT/scene.json"
