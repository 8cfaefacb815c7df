#!/usr/bin/env python3
"""Checks the shipped maps (a ctest, see src/map/CMakeLists.txt):

1. data/maps/*.json are what tools/maps/make_maps.py writes today (run it
   into a temporary folder and compare bytes), so the committed maps are
   reproducible; the MRCLAM maps only when the dataset is beside the clone;
2. each map is valid against schema/map.schema.json (JSON Schema 2020-12,
   with the python3-jsonschema package; skipped when it is missing).

Exit 0 when everything checked passed, 1 on a difference or a schema error.
"""

import filecmp
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MAPS = ["paper_corridor.json", "office_t.json", "mrclam.json", "mrclam_semantic.json"]


def main():
    failures = 0
    with tempfile.TemporaryDirectory() as out:
        run = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "maps", "make_maps.py"),
                              "--out", out], capture_output=True, text=True)
        written = [m for m in MAPS if os.path.exists(os.path.join(out, m))]
        if "paper_corridor.json" not in written:
            print("make_maps.py failed:", run.stderr)
            return 1
        for m in MAPS:
            if m not in written:
                print("skip %s: MRCLAM dataset not found (%s)" % (m, run.stderr.strip()))
                continue
            same = filecmp.cmp(os.path.join(out, m), os.path.join(ROOT, "data", "maps", m),
                               shallow=False)
            print("%s %s reproducible" % ("ok  " if same else "FAIL", m))
            failures += not same
    try:
        import jsonschema
    except ImportError:
        print("skip schema validation: python3-jsonschema is not installed")
        jsonschema = None
    if jsonschema:
        with open(os.path.join(ROOT, "schema", "map.schema.json")) as f:
            schema = json.load(f)
        jsonschema.Draft202012Validator.check_schema(schema)
        validator = jsonschema.Draft202012Validator(schema)
        for m in MAPS:
            with open(os.path.join(ROOT, "data", "maps", m)) as f:
                errors = list(validator.iter_errors(json.load(f)))
            for e in errors[:5]:
                print("FAIL %s: %s: %s" % (m, e.json_path, e.message))
            if not errors:
                print("ok   %s valid against schema/map.schema.json" % m)
            failures += bool(errors)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
