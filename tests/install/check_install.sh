#!/usr/bin/env bash
# InstalledSemlocUsesItsOwnFiles: `cmake --install` of this build into a
# scratch prefix; the installed semloc must run the main job from there, with
# the rules, data and image codec module of the prefix (common/install_layout.h,
# imageio/image_io.h), from any working directory.
#   check_install.sh BUILD_DIR
set -euo pipefail
build=$1
scratch=${TMPDIR:-/tmp}/install-test
prefix=$scratch/prefix
rm -rf "$scratch"
mkdir -p "$scratch"
fail() { echo "FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" > "$scratch/install.log"
semloc=$prefix/bin/semloc
[ -x "$semloc" ] || fail "no $semloc"
[ -f "$prefix/lib/semloc/semloc_imageio.so" ] || fail "no image codec module in $prefix/lib/semloc"
for d in rules ontology schema data/maps data/logs; do
  [ -d "$prefix/share/semloc/$d" ] || fail "no $prefix/share/semloc/$d"
done

# 1. The demo runs from the prefix and writes its belief pictures.
(cd "$scratch" && "$semloc" demo --out-dir "$scratch/demo") > "$scratch/demo.log" 2>&1 ||
  { cat "$scratch/demo.log" >&2; fail "the installed demo failed"; }
[ -s "$scratch/demo/fig5_belief.png" ] || fail "the installed demo wrote no fig5_belief.png"

# 2. The rules it reads are the prefix's copy: a rule file broken there breaks
#    the installed semloc, and the message names that file.
echo 'broken(' >> "$prefix/share/semloc/rules/context.dl"
map=$prefix/share/semloc/data/maps/paper_corridor.json
if (cd / && env -u SEMLOC_RULES_DIR "$semloc" map check "$map") > "$scratch/broken.log" 2>&1; then
  fail "semloc map check accepted a broken installed rules/context.dl"
fi
grep -q "$prefix/share/semloc/rules/context.dl:" "$scratch/broken.log" ||
  { cat "$scratch/broken.log" >&2; fail "the error does not name the installed rules/context.dl"; }
echo "PASS: installed into $prefix"
