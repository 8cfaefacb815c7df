#!/usr/bin/env bash
# Rule-engine benchmarks, all in one run on one machine (see bench.py):
#  (a) transitive closure of a seeded random graph (1000 nodes, 4000 edges)
#      with semloc, SWI-Prolog tabling and the sqlite3 shell's recursive CTE;
#  (b) a join-heavy program (3-way join, negation, aggregates), 10^5 tuples;
#  (c) frame-scoped evaluation, when its benchmark binary is built.
#
# Usage: tools/bench/rules/run.sh [SEMLOC_BINARY] [bench.py options...]
#   SEMLOC_BINARY defaults to build/release/bin/semloc, then build/default/bin/semloc.
#   Peers: SEMLOC_BENCH_PEERS=1 tools/setup installs swi-prolog-nox.
#   SEMLOC_FRAME_BENCH=path runs the frame benchmark binary too.
# Exit status: 0 agree and targets met, 1 outputs disagree, 3 a target missed.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../../.." && pwd)

semloc=""
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then
  semloc=$1
  shift
fi
if [ -z "$semloc" ]; then
  for candidate in "$repo/build/release/bin/semloc" "$repo/build/default/bin/semloc"; do
    if [ -x "$candidate" ]; then semloc=$candidate; break; fi
  done
fi
if [ -z "$semloc" ] || [ ! -x "$semloc" ]; then
  echo "run.sh: no semloc binary; pass its path as the first argument" >&2
  exit 2
fi
for tool in python3 swipl sqlite3; do
  if ! command -v "$tool" > /dev/null; then
    echo "run.sh: $tool is not installed (SEMLOC_BENCH_PEERS=1 tools/setup installs the peers)" >&2
    exit 2
  fi
done
exec python3 "$here/bench.py" --semloc "$semloc" "$@"
