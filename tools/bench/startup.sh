#!/usr/bin/env bash
# Start-up cost of the `semloc` binary (docs/vision.md, "Image files and the
# codec module"): wall and CPU time of three short commands, RUNS runs each,
# median, for SEMLOC and for a BASELINE binary in the same run, runs
# interleaved (new, baseline, new, ...) so that a change in machine load hits
# both alike; then the ratio baseline / new (> 1: SEMLOC starts faster).
#   version  semloc --version
#   check    semloc rules check on a tiny program (3 rules)
#   image    semloc models train on data/vision/training (reads one PNG, the
#            image codec module is loaded; SIFT training of a small image)
# Also: shared libraries at start (ldd | wc -l) and peak RSS of `--version`.
#
# Usage: tools/bench/startup.sh SEMLOC BASELINE [RUNS]
#   e.g. tools/bench/startup.sh build/img/bin/semloc build/lead/bin/semloc 21
# STARTUP_CPU=N pins every run to CPU N (taskset -c; default 1, empty: no pin).
# Exit status 0, or 2 on bad usage or when a command fails.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)

if [ $# -lt 2 ] || [ ! -x "$1" ] || [ ! -x "$2" ]; then
  echo "usage: $0 SEMLOC BASELINE [RUNS]  (both executable semloc binaries)" >&2
  exit 2
fi
new=$1
base=$2
runs=${3:-21}
cpu=${STARTUP_CPU-1}
pin=()
if [ -n "$cpu" ] && command -v taskset > /dev/null; then pin=(taskset -c "$cpu"); fi

work=$(mktemp -d "${TMPDIR:-/tmp}/semloc-startup-XXXXXX")
trap 'rm -rf "$work"' EXIT
cat > "$work/tiny.dl" << 'DL'
.decl edge(x: number, y: number)
.decl path(x: number, y: number)
.output path
edge(1, 2). edge(2, 3).
path(x, y) :- edge(x, y).
path(x, z) :- path(x, y), edge(y, z).
DL

names=(version check image)
# The arguments of command $1 for output folder $2.
args_of() {
  case $1 in
    version) echo "--version" ;;
    check) echo "rules check $work/tiny.dl" ;;
    image) echo "models train --images $repo/data/vision/training --out $2" ;;
  esac
}

# Runs BINARY with the arguments of NAME once; prints "wall_ms cpu_ms".
time_once() {
  local binary=$1 name=$2 out=$3 line
  local TIMEFORMAT='%3R %3U %3S'
  # shellcheck disable=SC2046  # the arguments are split on purpose
  if ! line=$({ time "${pin[@]}" "$binary" $(args_of "$name" "$out") > /dev/null 2> "$work/err"; } 2>&1); then
    echo "$0: $binary $(args_of "$name" "$out") failed:" >&2
    cat "$work/err" >&2
    exit 2
  fi
  awk '{printf "%.1f %.1f\n", $1 * 1000, ($2 + $3) * 1000}' <<< "$line"
}

median() { sort -n | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }

echo "startup.sh: $runs runs per command, ${pin[*]:-unpinned}, $(nproc) cores, $(uptime | sed 's/.*load/load/')"
echo "  new:      $new"
echo "  baseline: $base"
for name in "${names[@]}"; do
  : > "$work/new.$name"
  : > "$work/base.$name"
done
for ((i = 0; i < runs; i++)); do
  for name in "${names[@]}"; do
    time_once "$new" "$name" "$work/models-new" >> "$work/new.$name"
    time_once "$base" "$name" "$work/models-base" >> "$work/base.$name"
  done
done

printf '%-8s %12s %12s %8s %12s %12s %8s\n' command new_wall_ms base_wall_ms ratio \
  new_cpu_ms base_cpu_ms ratio
for name in "${names[@]}"; do
  nw=$(cut -d' ' -f1 "$work/new.$name" | median)
  bw=$(cut -d' ' -f1 "$work/base.$name" | median)
  nc=$(cut -d' ' -f2 "$work/new.$name" | median)
  bc=$(cut -d' ' -f2 "$work/base.$name" | median)
  awk -v n="$name" -v nw="$nw" -v bw="$bw" -v nc="$nc" -v bc="$bc" 'BEGIN {
    printf "%-8s %12.1f %12.1f %7.1fx %12.1f %12.1f %7.1fx\n", n, nw, bw,
      (nw > 0 ? bw / nw : 0), nc, bc, (nc > 0 ? bc / nc : 0) }'
done
rss() { /usr/bin/time -f '%M' "$1" --version 2>&1 > /dev/null | tail -1; }
printf 'libraries at start (ldd | wc -l): new %d, baseline %d\n' \
  "$(ldd "$new" | wc -l)" "$(ldd "$base" | wc -l)"
if [ -x /usr/bin/time ]; then
  printf 'peak RSS of --version: new %s kB, baseline %s kB\n' "$(rss "$new")" "$(rss "$base")"
fi
