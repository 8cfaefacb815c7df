#!/usr/bin/env bash
# Runs one conformance case of the rule engine, the way Souffle's own test
# suite runs a case:  semloc rules run prog.dl -F facts -D OUT  (from inside
# the case directory, so diagnostics name "prog.dl").
#
# Usage: run_conformance.sh [--check] SEMLOC_BINARY CASE_DIR
#   --check runs `semloc rules check prog.dl` (analysis only) instead: a
#   passing case must then exit 0 and a rejected one must give the same
#   diagnostics (only for cases whose error needs no facts and no limits).
#
# A case directory holds prog.dl, optionally facts/ (<Rel>.facts), and either
#  - expected outputs <Rel>.csv: the run must exit 0, write exactly these
#    relations, and each file must equal the expected one with rows sorted
#    (LC_ALL=C sort); or
#  - expected_error.txt: one requirement per line, each line a set of
#    alternative substrings separated by '|', at least one of which must
#    appear in standard error (case-insensitive); expected_exit holds the
#    exit code (default 2).
# A passing case may also hold expected_stderr.txt (same format as
# expected_error.txt), e.g. for warnings.
# An optional file `args` holds extra command-line arguments (e.g. limits).
set -uo pipefail

mode=run
if [ "${1:-}" = "--check" ]; then
  mode=check
  shift
fi
if [ $# -ne 2 ]; then
  echo "usage: $0 [--check] SEMLOC_BINARY CASE_DIR" >&2
  exit 2
fi
# Both made absolute: the program runs from inside the case directory.
semloc=$1
case "$semloc" in /*) ;; *) semloc="$PWD/$semloc" ;; esac
case_dir=$2
case "$case_dir" in /*) ;; *) case_dir="$PWD/$case_dir" ;; esac
case_dir=${case_dir%/}
name=$(basename "$case_dir")
[ "$mode" = run ] || name="$name (rules check)"

fail() {
  echo "FAIL $name: $*" >&2
  exit 1
}

[ -x "$semloc" ] || fail "semloc binary not found or not executable: $semloc"
[ -f "$case_dir/prog.dl" ] || fail "no prog.dl in $case_dir"

work=$(mktemp -d "${TMPDIR:-/tmp}/semloc-conf.XXXXXX")
trap 'rm -rf "$work"' EXIT
out="$work/out"
mkdir -p "$out"

# git does not keep empty directories: a case without facts/ gets an empty one.
facts="$case_dir/facts"
if [ ! -d "$facts" ]; then
  facts="$work/facts"
  mkdir -p "$facts"
fi

extra=()
if [ -f "$case_dir/args" ]; then
  read -r -a extra < "$case_dir/args"
fi

# A hang is a failure too: no case should need more than a few seconds.
if [ "$mode" = run ]; then
  (cd "$case_dir" && timeout 60 "$semloc" rules run prog.dl -F "$facts" -D "$out" "${extra[@]}" \
    > "$work/stdout" 2> "$work/stderr")
else
  (cd "$case_dir" && timeout 60 "$semloc" rules check prog.dl > "$work/stdout" 2> "$work/stderr")
fi
code=$?

show_output() {
  echo "--- exit code: $code" >&2
  echo "--- stdout:" >&2
  head -c 4000 "$work/stdout" >&2
  echo "--- stderr:" >&2
  head -c 4000 "$work/stderr" >&2
}

# Every line of $1 is a set of '|'-separated alternatives; one of them must
# occur in standard error (case-insensitive). Returns 1 if a line is unmet.
check_stderr() {
  local spec=$1 line alt alt_lower found all=0
  local stderr_lower
  stderr_lower=$(tr '[:upper:]' '[:lower:]' < "$work/stderr")
  while IFS= read -r line || [ -n "$line" ]; do
    [ -n "$line" ] || continue
    found=0
    IFS='|' read -r -a alternatives <<< "$line"
    for alt in "${alternatives[@]}"; do
      alt_lower=$(printf '%s' "$alt" | tr '[:upper:]' '[:lower:]')
      if [[ "$stderr_lower" == *"$alt_lower"* ]]; then
        found=1
        break
      fi
    done
    if [ "$found" -eq 0 ]; then
      echo "stderr lacks: $line" >&2
      all=1
    fi
  done < "$spec"
  return $all
}

[ "$code" -ne 124 ] || { show_output; fail "timed out after 60 s"; }

if [ -f "$case_dir/expected_error.txt" ]; then
  want_code=2
  [ -f "$case_dir/expected_exit" ] && want_code=$(tr -d '[:space:]' < "$case_dir/expected_exit")
  ok=1
  if [ "$code" -ne "$want_code" ]; then
    echo "expected exit code $want_code, got $code" >&2
    ok=0
  fi
  check_stderr "$case_dir/expected_error.txt" || ok=0
  if [ "$ok" -ne 1 ]; then
    show_output
    fail "diagnostics differ from expected_error.txt"
  fi
  echo "PASS $name"
  exit 0
fi

if [ "$code" -ne 0 ]; then
  show_output
  fail "expected exit code 0"
fi

ok=1
if [ -f "$case_dir/expected_stderr.txt" ]; then
  check_stderr "$case_dir/expected_stderr.txt" || ok=0
fi
if [ "$mode" = check ]; then
  [ "$ok" -eq 1 ] || { show_output; fail "warnings differ from expected_stderr.txt"; }
  echo "PASS $name"
  exit 0
fi
shopt -s nullglob
expected_files=("$case_dir"/*.csv)
[ "${#expected_files[@]}" -gt 0 ] || fail "case has neither expected *.csv nor expected_error.txt"
for exp in "${expected_files[@]}"; do
  rel=$(basename "$exp")
  got="$out/$rel"
  if [ ! -f "$got" ]; then
    echo "missing output relation file $rel" >&2
    ok=0
    continue
  fi
  LC_ALL=C sort "$exp" > "$work/want.sorted"
  LC_ALL=C sort "$got" > "$work/got.sorted"
  if ! diff -u --label "expected/$rel (sorted)" --label "actual/$rel (sorted)" \
      "$work/want.sorted" "$work/got.sorted" >&2; then
    ok=0
  fi
done
for got in "$out"/*.csv; do
  rel=$(basename "$got")
  if [ ! -f "$case_dir/$rel" ]; then
    echo "unexpected output relation file $rel (not declared .output in the expected set)" >&2
    ok=0
  fi
done
if [ "$ok" -ne 1 ]; then
  show_output
  fail "outputs differ"
fi
echo "PASS $name"
