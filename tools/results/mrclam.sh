#!/usr/bin/env bash
# Localization results on real data (issue 6 item 5), written to docs/results.md:
# MRCLAM dataset 6, robots 1-5, {contextual, metric} x {mrclam.json,
# mrclam_semantic.json} x {truth, global} init, seeds 1, 2, 3 (the table of
# the first seed and the median over the seeds per cell), every parameter
# from the map or the localizer's defaults (the same for every robot).
#
#   tools/results/mrclam.sh                 # uses build/default/bin/semloc
#   SEMLOC=build/loc/bin/semloc PARTICLES=2000 tools/results/mrclam.sh
#
# Environment: SEMLOC (binary), DATASET (MRCLAM_Dataset6 folder), OUT (work
# folder for logs and results), PARTICLES (default 2000), SEEDS (default
# "1 2 3"; the first one is the per-run table's), DOC (the markdown file to
# write, default docs/results.md), THREADS (worker threads of the manifest
# run, default all cores; 1 on a shared machine), Z_RAND (the measurement
# models' outlier floor for every run, `semloc localize --z-rand`; default:
# the localizer's).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SEMLOC=${SEMLOC:-$ROOT/build/default/bin/semloc}
DATASET=${DATASET:-$ROOT/../shared/data/mrclam/MRCLAM_Dataset6}
OUT=${OUT:-$ROOT/build/results/mrclam}
PARTICLES=${PARTICLES:-2000}
SEEDS=${SEEDS:-1 2 3}
SEED=${SEEDS%% *}
DOC=${DOC:-$ROOT/docs/results.md}
THREADS=${THREADS:-}
export Z_RAND=${Z_RAND:-}

[[ -x $SEMLOC ]] || { echo "mrclam.sh: no semloc binary at $SEMLOC (set SEMLOC)" >&2; exit 2; }
[[ -d $DATASET ]] || { echo "mrclam.sh: no dataset at $DATASET (set DATASET)" >&2; exit 2; }
mkdir -p "$OUT"

# 1. Import: the importer labels landmark detections with the map's classes,
#    so each robot is imported once per map.
for map in mrclam mrclam_semantic; do
  for robot in 1 2 3 4 5; do
    "$SEMLOC" import mrclam --dataset "$DATASET" --robot "$robot" \
      --map "$ROOT/data/maps/$map.json" --out "$OUT/${map}_robot$robot.jsonl" 2>/dev/null
  done
done

# 1b. Calibration (docs/calibration.md): all 5 robots pooled, per map. The
#     maps' camera p_detect_near/far and noise come from these numbers.
for map in mrclam mrclam_semantic; do
  logs=()
  for robot in 1 2 3 4 5; do logs+=("$OUT/${map}_robot$robot.jsonl"); done
  "$SEMLOC" calibrate --map "$ROOT/data/maps/$map.json" --log "${logs[@]}" --format json \
    > "$OUT/calibration_$map.json"
done

# 2. One manifest of the 40 runs per seed, run in parallel on the local cores.
python3 - "$ROOT" "$OUT" "$PARTICLES" "$SEEDS" > "$OUT/manifest.json" <<'PY'
import json, sys
root, out, particles = sys.argv[1], sys.argv[2], int(sys.argv[3])
seeds = [int(s) for s in sys.argv[4].split()]
runs = []
for m in ["mrclam", "mrclam_semantic"]:
    for model in ["contextual", "metric"]:
        for init in ["truth", "global"]:
            for robot in range(1, 6):
                for seed in seeds:
                    runs.append({"name": f"{m}/{model}/{init}/robot{robot}/seed{seed}",
                                 "map": f"{root}/data/maps/{m}.json",
                                 "log": f"{out}/{m}_robot{robot}.jsonl",
                                 "model": model, "init": init,
                                 "particles": particles, "seed": seed})
print(json.dumps({"runs": runs}, indent=1))
PY
start=$(date +%s.%N)
"$SEMLOC" localize --manifest "$OUT/manifest.json" --out "$OUT/results.json" --format csv \
  ${THREADS:+--threads "$THREADS"} ${Z_RAND:+--z-rand "$Z_RAND"} > "$OUT/results.csv"
end=$(date +%s.%N)

# 3. One whole robot log alone, for wall time and peak memory (longest log,
#    robot 3, contextual model, global init).
cut -d' ' -f1 /proc/loadavg > "$OUT/load.txt"
/usr/bin/time -f "%e %M %U %S" -o "$OUT/time.txt" "$SEMLOC" localize \
  --map "$ROOT/data/maps/mrclam.json" --log "$OUT/mrclam_robot3.jsonl" --model contextual \
  --init global --particles "$PARTICLES" --seed "$SEED" ${Z_RAND:+--z-rand "$Z_RAND"} \
  --out "$OUT/single.json" > /dev/null

# 4. The report: the generated table and target checks, then the hand-written
#    analysis in tools/results/mrclam_notes.md.
python3 - "$OUT" "$DOC" "$PARTICLES" "$SEED" "$start" "$end" "$ROOT/tools/results/mrclam_notes.md" "$SEEDS" <<'PY'
import json, math, os, statistics, sys
out, doc, particles, seed, start, end = sys.argv[1:7]
seeds = sys.argv[8].split()
all_rows = json.load(open(f"{out}/results.json"))
def cell(r): return "/".join(r["name"].split("/")[:4])
def seed_of(r): return r["name"].split("/")[4][4:]
# The first seed's runs, named by their cell (map/model/init/robotN).
rows = [dict(r, name=cell(r)) for r in all_rows if seed_of(r) == seed]
def median_row(name):
    rs = [r for r in all_rows if cell(r) == name]
    if any("error" in r for r in rs):
        return {"name": name, "error": next(r["error"] for r in rs if "error" in r)}
    def med(key):  # a run that never converged counts as +inf
        v = statistics.median([math.inf if r.get(key) is None else r[key] for r in rs])
        return None if math.isinf(v) else v
    n_conv = sum(1 for r in rs if r.get("converged"))
    return {"name": name, "ate_rmse_m": med("ate_rmse_m"), "converged": 2 * n_conv > len(rs),
            "converged_runs": f"{n_conv}/{len(rs)}", "time_to_converge_s": med("time_to_converge_s"),
            "ate_rmse_converged_m": med("ate_rmse_converged_m"),
            "node_accuracy": med("node_accuracy"), "mean_update_ms": med("mean_update_ms")}
med_rows = [median_row(r["name"]) for r in rows]
wall, rss_kb, user_s, sys_s = open(f"{out}/time.txt").read().split()[-4:]
load = open(f"{out}/load.txt").read().strip()
single = json.load(open(f"{out}/single.json"))
def get(m, model, init, rows):
    return [r for r in rows if r["name"].startswith(f"{m}/{model}/{init}/")]
def fmt(v, nd=2):
    if v is None: return "–"
    if isinstance(v, bool): return "yes" if v else "no"
    if isinstance(v, float): return f"{v:.{nd}f}"
    return str(v)
lines = []
w = lines.append
w("# Localization results on MRCLAM dataset 6")
w("")
w("Produced by `tools/results/mrclam.sh` (do not edit by hand): every robot of MRCLAM")
w("dataset 6 (UTIAS, Leung et al. 2011; real monocular range/bearing detections of barcode")
w("tubes, commanded odometry, Vicon truth), imported with `semloc import mrclam`, localized")
w(f"with `semloc localize --manifest` at {particles} particles (KLD-adaptive, min")
w(f"max(100, N/10)), seeds {', '.join(seeds)}. All parameters come from the map (camera, symbol")
w("thresholds, noise) or the localizer's defaults (docs/localizer.md); nothing is set per")
z_rand = os.environ.get("Z_RAND")
w(f"robot{f' (z_rand {z_rand} for every run: Z_RAND)' if z_rand else ''}. Every frame goes "
  "through the plausibility rules (rules/plausibility.dl, no pose):")
w("robot detections and unknown barcodes are rejected before the update (`detections_rejected`).")
w("")
w("Metrics (DESIGN.md): `ate_rmse_m` position RMSE over all frames; `converged` / `time_to_converge_s`:")
w("first frame after which the error stays below 1.0 m for 10 s of log time;")
w("`ate_rmse_converged_m` RMSE from that frame on; `node_accuracy` share of frames whose")
w("estimated nearest node is the truth's; `mean_update_ms` per frame (predict + weight +")
w(f"resample) while all {len(all_rows)} runs share the machine's cores.")
w("")
w(f"### Seed {seed}")
w("")
def write_table(rows, columns):
    # One row per run cell: map, model, init, robot, then `columns` ((header, value) pairs).
    w("| map | model | init | robot | " + " | ".join(h for h, _ in columns) + " |")
    w("|---|---|---|---|" + "---|" * len(columns))
    for r in rows:
        m, model, init, robot = r["name"].split("/")
        if "error" in r:
            w(f"| {m} | {model} | {init} | {robot} | error: {r['error']} |" + " |" * (len(columns) - 1))
            continue
        w(f"| {m} | {model} | {init} | {robot[5:]} | " + " | ".join(v(r) for _, v in columns) + " |")
common = [("ate_rmse_m", lambda r: fmt(r["ate_rmse_m"])),
          ("converged", lambda r: fmt(r["converged"])),
          ("time_to_converge_s", lambda r: fmt(r["time_to_converge_s"], 1)),
          ("ate_rmse_converged_m", lambda r: fmt(r["ate_rmse_converged_m"])),
          ("node_accuracy", lambda r: fmt(r["node_accuracy"]))]
write_table(rows, common + [("mean_update_ms", lambda r: fmt(r["mean_update_ms"], 3))])
w("")
w(f"### Median over seeds {', '.join(seeds)} (a run that did not converge counts as +inf; converged = runs that did)")
w("")
write_table(med_rows, [(h, (lambda r: r["converged_runs"]) if h == "converged" else v) for h, v in common])
w("")
w("## Targets (issue 6)")
w("")
def verdict(ok): return "**met**" if ok else "**missed**"
def targets(rows):
  res = []
  get_ = lambda m, model, init: get(m, model, init, rows)
  mt = get_("mrclam", "metric", "truth") + get_("mrclam_semantic", "metric", "truth")
  worst = max(r.get("ate_rmse_m") if r.get("ate_rmse_m") is not None else 1e9 for r in mt)
  res.append(("metric model, truth init: ate_rmse_m <= 0.20 m on every robot (both maps)",
              worst <= 0.20, f"worst {worst:.2f} m; per robot: " +
              ", ".join(f"{r['name'].split('/')[0]} r{r['name'][-1]} {r['ate_rmse_m']:.2f}" for r in mt)))
  for model in ["contextual", "metric"]:
      g = get_("mrclam", model, "global")
      ok = all(r.get("converged") and r["time_to_converge_s"] <= 60 for r in g)
      res.append((f"identity map (mrclam.json), global init, {model}: every robot converges within 60 s",
                  ok, ", ".join(f"r{r['name'][-1]} {fmt(r.get('time_to_converge_s'),1)} s" for r in g)))
  cg = [r for r in get_("mrclam", "contextual", "global") + get_("mrclam", "contextual", "truth")]
  ok = all(r.get("ate_rmse_converged_m") is not None and r["ate_rmse_converged_m"] <= 0.5 for r in cg)
  res.append(("contextual model after convergence: ate_rmse_converged_m <= 0.5 m (mrclam.json, both inits)", ok,
              ", ".join(f"{r['name'].split('/')[2]} r{r['name'][-1]} {fmt(r.get('ate_rmse_converged_m'))}" for r in cg)))
  for model in ["contextual", "metric"]:
      g = get_("mrclam_semantic", model, "global")
      n = sum(1 for r in g if r.get("converged"))
      res.append((f"semantic map, global init, {model}: at least 4 of 5 robots converge", n >= 4, f"{n} of 5"))
  return res
for title, rs in [(f"seed {seed}", rows), (f"median over seeds {', '.join(seeds)}", med_rows)]:
  w(f"{title[0].upper()}{title[1:]}:")
  w("")
  for text, ok, detail in targets(rs):
    w(f"- {text}: {verdict(ok)} ({detail}).")
  w("")
w("## Speed of a whole log")
w("")
w(f"Robot 3 (the longest log: {single['frames']} frames, {single['detections_in']} detections,")
w(f"about 15 minutes of log time), contextual model, global init, {particles} particles,")
w(f"run by itself: **{wall} s wall time ({user_s} s user + {sys_s} s system CPU), peak memory {int(rss_kb)/1024:.1f} MB**")
w(f"(`/usr/bin/time`; machine load average {load} when it started: wall time is inflated when")
w("other jobs share the cores),")
w(f"mean update {single['mean_update_ms']:.3f} ms, p99 {single['p99_update_ms']:.3f} ms.")
w(f"The {len(all_rows)} runs of the tables took {float(end)-float(start):.1f} s together.")
w("")
w("")
w("## Sensor calibration (all 5 robots pooled)")
w("")
w("`semloc calibrate --map MAP --log robot1.jsonl ... robot5.jsonl` (docs/calibration.md) on the")
w("imports above; the maps' camera and noise values are chosen from these (see the analysis).")
w("")
w("| map | matched | range robust sigma m | range p99 abs m | range tail share | bearing robust sigma rad | bearing p99 abs rad | fit sigma_r0 | fit sigma_r_per_m | p_detect_near | p_detect_far | in view | false pos / frame | unknown labels / frame | alpha1 | alpha2 | alpha3 | alpha4 | rot gain | trans gain |")
w("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for m in ["mrclam", "mrclam_semantic"]:
    c = json.load(open(f"{out}/calibration_{m}.json"))
    n, o, re_, be = c.get("noise", {}), c["odometry"], c["range_error"], c["bearing_error"]
    d = c.get("detection", {})
    w(f"| {m} | {c['matched']} | {re_['robust_sigma']:.3f} | {re_['p99_abs']:.3f} | {re_['tail_share']:.3f} | "
      f"{be['robust_sigma']:.4f} | {be['p99_abs']:.4f} | {n.get('sigma_r0', 0):.3f} | {n.get('sigma_r_per_m', 0):.4f} | "
      f"{d.get('p_detect_near', 0):.3f} | {d.get('p_detect_far', 0):.3f} | {c['in_view']} | "
      f"{c['false_positive_rate']:.4f} | {c['unknown_label_rate']:.4f} | {o['alpha1']:.4f} | {o['alpha2']:.4f} | "
      f"{o['alpha3']:.4f} | {o['alpha4']:.4f} | {o['rotation_gain']:.3f} | {o['translation_gain']:.3f} |")
w("")
w("Per-update costs against particle count and map size: `tools/results/localize_bench.sh`")
w("(Google Benchmark, `tools/bench/localize_bench.cc`); see docs/localizer.md.")
w("")
w("## Active localization (issue 7)")
w("")
w("The closed-loop results of the planner against the passive policies (paper_corridor.json and")
w("mrclam_semantic.json, 200 trials) and the paper's figs 5 and 6 are in docs/simulator.md")
w("(`tools/results/sim.sh`), because they come from the simulator, not from MRCLAM logs.")
if len(sys.argv) > 7 and os.path.exists(sys.argv[7]):
    w("")
    w(open(sys.argv[7]).read().rstrip())
open(doc, "w").write("\n".join(lines) + "\n")
print(f"wrote {doc}")
PY
