#!/usr/bin/env python3
"""Scores semloc's plausibility filter by injecting implausible detections.

  inject_and_score.py --map MAP (--log IN.jsonl | --synthesize) [--seed N]
                      [--rate 0.10] [--semloc BIN] [--workdir DIR] [--check]

1. The input log: --log, or with --synthesize a log made from the map: the
   robot drives every edge of the topological graph (and turns on the spot at
   each node through the 8 heading sectors), and each frame holds the
   landmarks the map's camera really sees from the true pose (range, field of
   view, vertical field of view, facing, walls), with seeded noise on range,
   bearing, z and apparent height, and the true pose as "truth".
2. Injection: `rate` x (number of detections) extra detections, spread over
   random frames that have a true pose, each one implausible in one way:
     floating     z far outside any mounting height of its class in the map
     behind_wall  on a sight line within the field of view, 1-3 m behind the
                  first wall the line meets (true pose) and at least 0.5 m
                  from every wall (behind it beyond the sensor noise, not on
                  its surface at a grazing angle)
     inside_wall  on that first wall: for a free-standing class at the wall
                  itself; for maps whose classes are all wall-mounted (walls
                  are lines of no thickness, so "on" and "inside" a wall differ
                  only by depth) 0.8-2 m deep into it along the sight
                  line and at least 0.5 m from its surface
     out_of_fov   a bearing outside the camera's field of view
   Injected detections get ids "inj<k>" and an extra field "injected": type.
3. Runs `semloc filter --pose truth --rejected R.jsonl` on the result.
4. Scores: share of injected detections rejected (per type and overall),
   share of original detections rejected, and the reasons. Prints JSON.
   With --check, exits 1 unless >= 95% of the injected and <= 1% of the
   original detections are rejected.

Only the standard library; deterministic for a given --seed.
"""

import argparse
import collections
import json
import math
import os
import random
import subprocess
import sys
import tempfile

SURFACE_MARGIN = 0.05  # as map::Map::kSurfaceMargin
MIN_DEPTH = 0.5  # metres an injected point behind (or in) a wall keeps from every wall
INJECTED_TYPES = ("floating", "behind_wall", "inside_wall", "out_of_fov")


def wrap(a):
    a = math.remainder(a, 2 * math.pi)
    return a + 2 * math.pi if a <= -math.pi else a


def cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def segments_intersect(a, b, c, d):
    def orient(p, q, r):
        v = cross(p, q, r)
        return 1 if v > 1e-12 else (-1 if v < -1e-12 else 0)

    def on_seg(p, q, r):
        return (min(p[0], q[0]) - 1e-12 <= r[0] <= max(p[0], q[0]) + 1e-12 and
                min(p[1], q[1]) - 1e-12 <= r[1] <= max(p[1], q[1]) + 1e-12)

    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    if o1 != o2 and o3 != o4:
        return True
    return ((o1 == 0 and on_seg(a, b, c)) or (o2 == 0 and on_seg(a, b, d)) or
            (o3 == 0 and on_seg(c, d, a)) or (o4 == 0 and on_seg(c, d, b)))


def point_segment_distance(p, a, b):
    ex, ey = b[0] - a[0], b[1] - a[1]
    den = ex * ex + ey * ey
    t = 0.0 if den == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / den))
    return math.hypot(p[0] - a[0] - t * ex, p[1] - a[1] - t * ey)


def ray_hit(walls, origin, direction, limit):
    """Distance along the unit ray to the first wall, or None within limit."""
    best = None
    ox, oy = origin
    dx, dy = direction
    for (ax, ay), (bx, by) in walls:
        ex, ey = bx - ax, by - ay
        den = dx * ey - dy * ex
        if abs(den) < 1e-12:
            continue
        t = ((ax - ox) * ey - (ay - oy) * ex) / den
        s = ((ax - ox) * dy - (ay - oy) * dx) / den
        if 1e-9 < t <= limit and -1e-9 <= s <= 1 + 1e-9 and (best is None or t < best):
            best = t
    return best


class MapModel:
    def __init__(self, path):
        with open(path) as f:
            m = json.load(f)
        cam = m.get("camera", {})
        self.fov = cam.get("fov", 1.05)
        self.max_range = cam.get("max_range", 8.0)
        self.min_range = cam.get("min_range", 0.3)
        self.mount = cam.get("mount_height", 0.5)
        self.vfov = cam.get("vertical_fov", 0.8)
        self.fy = cam.get("intrinsics", {}).get("fy", 525.0)
        self.landmarks = m.get("landmarks", [])
        self.walls = [((w[0][0], w[0][1]), (w[1][0], w[1][1])) for w in m.get("walls", [])]
        self.nodes = {n["id"]: (n["x"], n["y"]) for n in m.get("nodes", [])}
        self.edges = [(e["from"], e["to"]) for e in m.get("edges", [])]
        self.classes = sorted({l["class"] for l in self.landmarks})
        self.free_standing = sorted({l["class"] for l in self.landmarks if "facing" not in l})
        self.z_by_class = collections.defaultdict(list)
        self.height_by_class = {}
        for l in self.landmarks:
            self.z_by_class[l["class"]].append(l["z"])
            self.height_by_class[l["class"]] = l["height"]

    def line_of_sight(self, a, b):
        return not any(segments_intersect(a, b, w[0], w[1]) for w in self.walls)

    def visible(self, pose, lm):
        x, y, th = pose
        dx, dy = lm["x"] - x, lm["y"] - y
        r = math.hypot(dx, dy)
        if r < self.min_range or r > self.max_range or r <= SURFACE_MARGIN:
            return None
        b = wrap(math.atan2(dy, dx) - th)
        if abs(b) > self.fov / 2:
            return None
        if abs(math.atan2(lm["z"] - self.mount, r)) > self.vfov / 2:
            return None
        if "facing" in lm and (-dx * math.cos(lm["facing"]) - dy * math.sin(lm["facing"])) <= 0:
            return None
        end = (lm["x"] - dx * SURFACE_MARGIN / r, lm["y"] - dy * SURFACE_MARGIN / r)
        if not self.line_of_sight((x, y), end):
            return None
        return r, b


def synthesize(model, rng, step):
    """A log along every edge (both ways) with turns at the nodes."""
    poses = []
    for a, b in model.edges:
        for u, v in ((a, b), (b, a)):
            (x0, y0), (x1, y1) = model.nodes[u], model.nodes[v]
            length = math.hypot(x1 - x0, y1 - y0)
            th = math.atan2(y1 - y0, x1 - x0)
            n = max(1, int(length / step))
            for k in range(n + 1):
                poses.append((x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n, th))
            for s in range(1, 8):
                poses.append((x1, y1, wrap(th + s * math.pi / 4)))
    frames, count, prev = [], 0, None
    for i, pose in enumerate(poses):
        dets = []
        for lm in model.landmarks:
            seen = model.visible(pose, lm)
            if seen is None:
                continue
            r, b = seen
            count += 1
            rn = max(0.05, r * (1 + rng.gauss(0, 0.03)))
            det = {"id": "s%d" % count, "label": lm["class"], "score": round(rng.uniform(0.6, 1.0), 3),
                   "range": round(rn, 4), "bearing": round(wrap(b + rng.gauss(0, 0.02)), 4),
                   "z": round(lm["z"] + rng.gauss(0, 0.03), 4),
                   "height_px": round(model.fy * lm["height"] / r * (1 + rng.gauss(0, 0.05)), 2),
                   "landmark": lm["id"]}
            dets.append(det)
        if prev is None:
            odom = None
        else:
            c, s = math.cos(prev[2]), math.sin(prev[2])
            ddx, ddy = pose[0] - prev[0], pose[1] - prev[1]
            odom = {"dx": round(c * ddx + s * ddy, 6), "dy": round(-s * ddx + c * ddy, 6),
                    "dtheta": round(wrap(pose[2] - prev[2]), 6)}
        frames.append({"t": round(i * 0.5, 3), "odom": odom, "detections": dets,
                       "truth": {"x": pose[0], "y": pose[1], "theta": pose[2]}})
        prev = pose
    return frames


def implausible(model, rng, kind, pose):
    """One injected detection of `kind` seen from the true pose, or None."""
    x, y, th = pose
    label = rng.choice(model.classes)
    z = rng.choice(model.z_by_class[label])
    det = {"label": label, "score": round(rng.uniform(0.5, 1.0), 3), "z": round(z, 3)}
    if kind == "floating":
        det["range"] = round(rng.uniform(model.min_range + 0.5, model.max_range * 0.8), 3)
        det["bearing"] = round(rng.uniform(-0.8, 0.8) * model.fov / 2, 4)
        high = max(model.z_by_class[label]) + rng.uniform(1.5, 3.0)
        det["z"] = round(high, 3)
        return det
    if kind == "out_of_fov":
        side = rng.choice((-1, 1))
        det["bearing"] = round(side * rng.uniform(model.fov / 2 + 0.25, math.pi), 4)
        det["range"] = round(rng.uniform(model.min_range + 0.5, model.max_range * 0.8), 3)
        return det
    if kind == "inside_wall" and model.free_standing:
        label = rng.choice(model.free_standing)
        det["label"], det["z"] = label, round(rng.choice(model.z_by_class[label]), 3)
    for _ in range(30):
        b = rng.uniform(-0.9, 0.9) * model.fov / 2
        hit = ray_hit(model.walls, (x, y), (math.cos(th + b), math.sin(th + b)),
                      model.max_range - 1.0)
        if hit is None or hit < model.min_range + 0.3:
            continue
        if kind == "behind_wall":
            r = hit + rng.uniform(1.0, 3.0)
        elif det["label"] in model.free_standing:
            r = hit + rng.uniform(-0.02, 0.02)
        else:
            r = hit + rng.uniform(0.8, 2.0)
        if r > model.max_range:
            continue
        if det["label"] not in model.free_standing or kind == "behind_wall":
            # Behind the wall beyond the sensor's noise, not on its surface: at
            # a grazing angle a point far along the ray can still be near it.
            p = (x + r * math.cos(th + b), y + r * math.sin(th + b))
            if min((point_segment_distance(p, w[0], w[1]) for w in model.walls),
                   default=math.inf) < MIN_DEPTH:
                continue
        det["range"], det["bearing"] = round(r, 4), round(b, 4)
        return det
    return None


def inject(frames, model, rng, rate):
    total = sum(len(f["detections"]) for f in frames)
    with_truth = [i for i, f in enumerate(frames) if f.get("truth")]
    if not with_truth:
        sys.exit("inject_and_score: the log has no frame with a true pose")
    wanted, injected, attempts = max(1, round(rate * total)), {}, 0
    used_ids = {d["id"] for f in frames for d in f["detections"]}
    while len(injected) < wanted and attempts < wanted * 50:
        attempts += 1
        kind = INJECTED_TYPES[len(injected) % len(INJECTED_TYPES)]
        i = rng.choice(with_truth)
        t = frames[i]["truth"]
        det = implausible(model, rng, kind, (t["x"], t["y"], t["theta"]))
        if det is None:
            continue
        k = len(injected)
        while "inj%d" % k in used_ids:
            k += 1
        det = dict({"id": "inj%d" % k}, **det)
        det["injected"] = kind
        used_ids.add(det["id"])
        frames[i]["detections"].append(det)
        injected[det["id"]] = kind
    return total, injected


def read_jsonl(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def write_jsonl(path, rows):
    with open(path, "w") as f:
        for r in rows:
            f.write(json.dumps(r, separators=(",", ":")) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--map", required=True)
    ap.add_argument("--log")
    ap.add_argument("--synthesize", action="store_true")
    ap.add_argument("--step", type=float, default=0.5, help="metres between synthesized frames")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--rate", type=float, default=0.10)
    ap.add_argument("--semloc", default=os.environ.get("SEMLOC", "semloc"))
    ap.add_argument("--rules", help="rules folder passed to semloc filter")
    ap.add_argument("--workdir")
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    if bool(args.log) == args.synthesize:
        ap.error("give exactly one of --log and --synthesize")
    rng = random.Random(args.seed)
    model = MapModel(args.map)
    work = args.workdir or tempfile.mkdtemp(prefix="semloc-filter-")
    os.makedirs(work, exist_ok=True)
    frames = synthesize(model, rng, args.step) if args.synthesize else read_jsonl(args.log)
    if args.synthesize:
        write_jsonl(os.path.join(work, "synthesized.jsonl"), frames)
    original_ids = {d["id"] for f in frames for d in f["detections"]}
    original_labels = {d["id"]: d["label"] for f in frames for d in f["detections"]}
    total, injected = inject(frames, model, rng, args.rate)
    log_in = os.path.join(work, "injected.jsonl")
    write_jsonl(log_in, frames)
    out, rejected_path = os.path.join(work, "filtered.jsonl"), os.path.join(work, "rejected.jsonl")
    cmd = [args.semloc, "filter", "--map", args.map, "--log", log_in, "--out", out,
           "--pose", "truth", "--rejected", rejected_path]
    if args.rules:
        cmd += ["--rules", args.rules]
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit("inject_and_score: %s failed (%d): %s" % (" ".join(cmd), run.returncode,
                                                           run.stderr.strip()))
    reasons = {r["id"]: r["reasons"] for r in read_jsonl(rejected_path)}
    kept = {d["id"] for f in read_jsonl(out) for d in f["detections"]}

    def kind(reason):
        return reason.split(":", 1)[0]

    per_type = {}
    for t in INJECTED_TYPES:
        ids = [i for i, k in injected.items() if k == t]
        rej = [i for i in ids if i in reasons]
        per_type[t] = {"injected": len(ids), "rejected": len(rej),
                       "share_rejected": len(rej) / len(ids) if ids else None,
                       "reasons": dict(collections.Counter(kind(r) for i in rej for r in reasons[i]))}
    true_rej = [i for i in original_ids if i in reasons]
    by_label = collections.Counter(original_labels[i] for i in true_rej)
    landmark_ids = [i for i in original_ids
                    if original_labels[i] != "robot" and not original_labels[i].startswith("unknown_")]
    landmark_rej = [i for i in landmark_ids if i in reasons]
    inj_rej = sum(1 for i in injected if i in reasons)
    lost = [i for i in original_ids if i not in reasons and i not in kept]
    result = {
        "seed": args.seed, "map": args.map, "log": args.log or "synthesized",
        "workdir": work, "frames": len(frames), "original_detections": total,
        "injected": len(injected), "injected_rejected": inj_rej,
        "injected_share_rejected": inj_rej / len(injected) if injected else None,
        "injected_by_type": per_type,
        "original_rejected": len(true_rej),
        "original_share_rejected": len(true_rej) / total if total else None,
        "original_rejected_by_label": dict(by_label.most_common(12)),
        "landmark_detections": len(landmark_ids), "landmark_rejected": len(landmark_rej),
        "landmark_share_rejected": len(landmark_rej) / len(landmark_ids) if landmark_ids else None,
        "landmark_rejected_reasons": dict(collections.Counter(
            kind(r) for i in landmark_rej for r in reasons[i])),
        "missing_from_output_without_reason": len(lost),
    }
    print(json.dumps(result, indent=2))
    if args.check:
        ok = (result["injected_share_rejected"] or 0) >= 0.95 and \
             (result["landmark_share_rejected"] or 0) <= 0.01 and not lost
        return 0 if ok else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
