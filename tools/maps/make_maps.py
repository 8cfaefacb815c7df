#!/usr/bin/env python3
"""Generates the shipped maps in data/maps/ (see data/maps/README.md).

    python3 tools/maps/make_maps.py [--mrclam DIR] [--out data/maps]

paper_corridor.json and office_t.json are built from the layouts below;
mrclam.json and mrclam_semantic.json read Landmark_Groundtruth.dat and the
robots' ground truth from the MRCLAM dataset directory (default ../shared/data/mrclam/
MRCLAM_Dataset6 relative to the repository root). The output is
deterministic: running the script again gives byte-identical files.
"""

import argparse
import glob
import itertools
import json
import math
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCHEMA = "../../schema/map.schema.json"


def r(v, nd=4):
    """Rounds for stable, readable output (-0.0 becomes 0.0)."""
    v = round(float(v), nd)
    return 0.0 if v == 0 else v


def pinhole(fov, width, height):
    """Camera intrinsics of an ideal pinhole with horizontal field of view fov."""
    fx = (width / 2) / math.tan(fov / 2)
    vfov = 2 * math.atan((height / 2) / fx)
    return {"fx": r(fx, 2), "fy": r(fx, 2), "cx": width / 2, "cy": height / 2}, r(vfov)


# --------------------------------------------------------------------------
# The paper's floor: 14 m x 26.5 m, a ring of 2 m corridors around two blocks
# of rooms, joined by a cross corridor in the middle (paper fig 4).
# --------------------------------------------------------------------------
W, H = 14.0, 26.5
CW = 2.0  # corridor width
CROSS_LO, CROSS_HI = 12.25, 14.25  # the middle cross corridor, y range


def add_landmark(landmarks, cls, x, y, z, facing, w, h):
    """Appends a landmark with the next id of its class (da1, da2, ..., fp1, ...)."""
    n = sum(1 for l in landmarks if l["class"] == cls) + 1
    prefix = {"doorplate_a": "da", "doorplate_b": "db", "fire_plug": "fp",
              "bulletin_board": "bb", "panel_board": "pb"}[cls]
    landmarks.append({"id": "%s%d" % (prefix, n), "class": cls, "x": r(x), "y": r(y),
                      "z": z, "facing": r(facing), "width": w, "height": h})


def webcam():
    """A consumer webcam on a ~1.1 m mast of a Pioneer 3-AT. The simulator is
    the only camera that sees the building maps: p_detect is its default, and
    false_positive_rate is what `semloc calibrate` measures on its filtered
    logs (docs/calibration.md; 0.0477 over 9,003 frames of paper_corridor,
    random policy, seeds 11-13)."""
    fov = math.radians(60)
    intrinsics, vfov = pinhole(fov, 640, 480)
    return {"fov": r(fov), "max_range": 8.0, "min_range": 0.3, "mount_height": 1.1,
            "vertical_fov": vfov, "intrinsics": intrinsics,
            "image_size": {"width": 640, "height": 480}, "p_detect_near": 0.95, "p_detect_far": 0.6,
            "false_positive_rate": 0.048}


def building(name, description, size, landmarks, walls, nodes, edges):
    """A building map seen by the webcam, with the paper's symbols, bounds from
    (0, 0) to `size` and 1 m steps."""
    return {
        "$schema": SCHEMA,
        "name": name,
        "description": description,
        "bounds": {"min": [0, 0], "max": size},
        "step_length": 1.0,
        "camera": webcam(),
        "symbols": default_symbols(),
        "landmarks": landmarks,
        "walls": [[[r(a) for a in p] for p in seg] for seg in walls],
        "nodes": nodes,
        "edges": edges,
    }


def paper_corridor():
    walls = [
        # building shell
        [[0, 0], [W, 0]], [[W, 0], [W, H]], [[W, H], [0, H]], [[0, H], [0, 0]],
        # south block of rooms
        [[CW, CW], [W - CW, CW]], [[W - CW, CW], [W - CW, CROSS_LO]],
        [[W - CW, CROSS_LO], [CW, CROSS_LO]], [[CW, CROSS_LO], [CW, CW]],
        # north block of rooms
        [[CW, CROSS_HI], [W - CW, CROSS_HI]], [[W - CW, CROSS_HI], [W - CW, H - CW]],
        [[W - CW, H - CW], [CW, H - CW]], [[CW, H - CW], [CW, CROSS_HI]],
    ]
    # Nodes on the corridor centre lines, ~1.5 m apart. The long corridors
    # have 17 nodes from y=1 to y=25.5, so that node 8 sits on the cross
    # corridor's centre line (y = 13.25).
    west_x, east_x, south_y, north_y = CW / 2, W - CW / 2, CW / 2, H - CW / 2
    cross_y = (CROSS_LO + CROSS_HI) / 2
    long_ys = [south_y + k * (north_y - south_y) / 16 for k in range(17)]
    short_xs = [west_x + k * (east_x - west_x) / 8 for k in range(1, 8)]
    nodes, edges = [], []

    def add_node(x, y):
        nodes.append({"id": "n%d" % (len(nodes) + 1), "x": r(x), "y": r(y)})
        return nodes[-1]["id"]

    def chain(ids):
        for a, b in zip(ids, ids[1:]):
            edges.append({"from": a, "to": b, "width": CW})

    west = [add_node(west_x, y) for y in long_ys]
    east = [add_node(east_x, y) for y in long_ys]
    south = [add_node(x, south_y) for x in short_xs]
    north = [add_node(x, north_y) for x in short_xs]
    cross = [add_node(x, cross_y) for x in short_xs]
    chain(west)
    chain(east)
    chain([west[0]] + south + [east[0]])
    chain([west[-1]] + north + [east[-1]])
    chain([west[8]] + cross + [east[8]])

    def node_xy(node_id):
        n = next(n for n in nodes if n["id"] == node_id)
        return n["x"], n["y"]

    landmarks = []

    def add(cls, x, y, z, facing, w, h):
        add_landmark(landmarks, cls, x, y, z, facing, w, h)

    # Type A doorplates: each one 0.5 m along the corridor from a node, on the
    # room wall 1 m away, so that from that node facing it every one of them
    # is "nearby, front" with nothing else in view (paper fig 5: six places
    # that look alike). The door frame is on the plate's left as seen from
    # the corridor (the plate is mounted right of the frame).
    plate = dict(z=1.5, w=0.3, h=0.15)
    pi = math.pi
    for node_id, wall_side in [(west[2], "west"), (west[12], "west"), (east[4], "east"),
                               (east[14], "east"), (cross[2], "cross_south"),
                               (south[4], "south")]:
        x, y = node_xy(node_id)
        if wall_side == "west":  # inner wall x = CW, plate faces west
            add("doorplate_a", CW, y + 0.5, plate["z"], pi, plate["w"], plate["h"])
        elif wall_side == "east":  # inner wall x = W - CW, faces east
            add("doorplate_a", W - CW, y + 0.5, plate["z"], 0.0, plate["w"], plate["h"])
        elif wall_side == "cross_south":  # south block's north wall, faces north
            add("doorplate_a", x + 0.5, CROSS_LO, plate["z"], pi / 2, plate["w"], plate["h"])
        else:  # south block's south wall, faces south
            add("doorplate_a", x + 0.5, CW, plate["z"], -pi / 2, plate["w"], plate["h"])
    # Type B doorplates (left of their door frames), away from the views above.
    add("doorplate_b", CW, 9.5, 1.5, pi, 0.3, 0.15)
    add("doorplate_b", 7.0, H - CW, 1.5, pi / 2, 0.3, 0.15)
    add("doorplate_b", W - CW, 17.0, 1.5, 0.0, 0.3, 0.15)
    add("doorplate_b", 9.5, CROSS_HI, 1.5, -pi / 2, 0.3, 0.15)
    # Fire plugs (hose cabinets) low on the shell walls. The first one is what
    # the robot at the first Type A place sees after turning left (fig 6).
    add("fire_plug", 0.0, 7.0, 0.8, 0.0, 0.6, 0.8)
    add("fire_plug", W, 19.0, 0.8, pi, 0.6, 0.8)
    add("bulletin_board", 5.0, 0.0, 1.6, pi / 2, 1.2, 0.9)
    add("bulletin_board", 4.0, H, 1.6, -pi / 2, 1.2, 0.9)
    add("panel_board", 10.5, CROSS_LO, 1.4, pi / 2, 0.5, 0.7)
    add("panel_board", W, 3.5, 1.4, pi, 0.5, 0.7)

    return building(
        "paper_corridor",
        "The experiment floor of the paper (14 m x 26.5 m, fig 4): a ring of 2 m "
        "corridors around two blocks of rooms and a middle cross corridor; 16 "
        "landmarks; the six Type A doorplates look alike from their nodes "
        "(fig 5) and a fire plug tells the first apart after a left turn (fig 6).",
        [W, H], landmarks, walls, nodes, edges)


# --------------------------------------------------------------------------
# A second building, not the paper's and never tuned on: a T-shaped office
# floor, a 30 m main corridor with an 18 m branch from its middle.
# --------------------------------------------------------------------------
OFFICE_L, OFFICE_BRANCH = 30.0, 18.0  # main corridor length, branch length
OFFICE_BX = 14.5  # the branch's west wall (its centre line meets a main-corridor node)


def office_t():
    bx0, bx1, top = OFFICE_BX, OFFICE_BX + CW, CW + OFFICE_BRANCH
    walls = [
        [[0, 0], [OFFICE_L, 0]], [[OFFICE_L, 0], [OFFICE_L, CW]], [[OFFICE_L, CW], [bx1, CW]],
        [[bx1, CW], [bx1, top]], [[bx1, top], [bx0, top]], [[bx0, top], [bx0, CW]],
        [[bx0, CW], [0, CW]], [[0, CW], [0, 0]],
    ]
    nodes, edges = [], []
    main = []
    for i in range(int(OFFICE_L)):
        nodes.append({"id": "m%d" % (i + 1), "x": r(i + 0.5), "y": r(CW / 2)})
        main.append(nodes[-1]["id"])
    branch_x = (bx0 + bx1) / 2
    junction = main[int(branch_x)]  # the main corridor's node at x = branch_x
    assert nodes[int(branch_x)]["x"] == branch_x
    branch = [junction]
    for j in range(1, int(OFFICE_BRANCH) + 1):
        nodes.append({"id": "b%d" % j, "x": r(branch_x), "y": r(CW / 2 + j)})
        branch.append(nodes[-1]["id"])
    for ids in (main, branch):
        for a, b in zip(ids, ids[1:]):
            edges.append({"from": a, "to": b, "width": CW})
    pi = math.pi
    landmarks = []
    # Type A doorplates on both corridors' walls, alike from their nodes.
    for x in (3.0, 8.0, 21.0, 26.0):
        add_landmark(landmarks, "doorplate_a", x, CW, 1.5, -pi / 2, 0.3, 0.15)
    for y in (6.0, 13.0):
        add_landmark(landmarks, "doorplate_a", bx0, y, 1.5, 0.0, 0.3, 0.15)
    add_landmark(landmarks, "doorplate_b", 5.5, 0.0, 1.5, pi / 2, 0.3, 0.15)
    add_landmark(landmarks, "doorplate_b", 24.0, 0.0, 1.5, pi / 2, 0.3, 0.15)
    add_landmark(landmarks, "fire_plug", 11.0, 0.0, 0.8, pi / 2, 0.6, 0.8)
    add_landmark(landmarks, "bulletin_board", bx1, 10.0, 1.6, pi, 1.2, 0.9)
    add_landmark(landmarks, "panel_board", bx0, 16.0, 1.4, 0.0, 0.5, 0.7)
    return building(
        "office_t",
        "A T-shaped office floor (not the paper's; for checking that nothing is "
        "tuned to paper_corridor): a 30 m x 2 m main corridor and an 18 m branch "
        "from its middle; 11 landmarks, six Type A doorplates that look alike.",
        [OFFICE_L, top], landmarks, walls, nodes, edges)


def default_symbols():
    """The qualitative symbols of paper II.A with their metric meaning."""
    return {
        "distance": [{"name": "nearby", "upper": 1.5, "reference": 1.0},
                     {"name": "near", "upper": 4.0, "reference": 2.5},
                     {"name": "far", "reference": 6.0}],
        "bearing": ["front", "left_front", "left", "left_rear", "rear", "right_rear", "right",
                    "right_front"],
        "relation": ["left_far", "left_near", "left_nearby", "right_nearby", "right_near",
                     "right_far"],
        "relation_upper": [1.5, 4.0],
        "noise": {"sigma_r0": 0.3, "sigma_r_per_m": 0.1, "sigma_omega": 0.15,
                  "sigma_zeta": 0.2},
    }


# --------------------------------------------------------------------------
# MRCLAM (UTIAS dataset 6): 15 barcode tubes in a ~15 m x 8 m room.
# --------------------------------------------------------------------------
TUBE_Z = 0.3          # assumed height of the barcode's centre above the floor
TUBE_DIAMETER = 0.1   # assumed; the dataset page says only "same dimensions"
TUBE_BARCODE_H = 0.3  # assumed visible barcode height
MRCLAM_CAMERA_Z = 0.3  # assumed: camera on the robot's laptop, at tube height
NODE_SPACING = 1.5
MARGIN = 0.5


def read_table(path):
    rows = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if line and not line.startswith("#"):
                rows.append([float(v) for v in line.split()])
    return rows


def mrclam_extent(dataset):
    landmarks = {int(row[0]): (row[1], row[2])
                 for row in read_table(os.path.join(dataset, "Landmark_Groundtruth.dat"))}
    xs, ys = [p[0] for p in landmarks.values()], [p[1] for p in landmarks.values()]
    # Every robot of the run (MRCLAM has 5), whatever their numbers.
    for path in sorted(glob.glob(os.path.join(dataset, "Robot*_Groundtruth.dat"))):
        with open(path) as f:
            for line in f:
                if line.startswith("#"):
                    continue
                parts = line.split()
                if len(parts) >= 3:
                    xs.append(float(parts[1]))
                    ys.append(float(parts[2]))
    lo = (math.floor((min(xs) - MARGIN) * 2) / 2, math.floor((min(ys) - MARGIN) * 2) / 2)
    hi = (math.ceil((max(xs) + MARGIN) * 2) / 2, math.ceil((max(ys) + MARGIN) * 2) / 2)
    return landmarks, lo, hi


def mrclam_base(name, description, landmarks, lo, hi, classes):
    walls = [[[lo[0], lo[1]], [hi[0], lo[1]]], [[hi[0], lo[1]], [hi[0], hi[1]]],
             [[hi[0], hi[1]], [lo[0], hi[1]]], [[lo[0], hi[1]], [lo[0], lo[1]]]]
    # A grid of nodes about NODE_SPACING apart, inset half a spacing from the
    # walls, 4-connected; each edge's corridor is one spacing wide, so the
    # corridors tile the arena.
    cols = max(2, int(round((hi[0] - lo[0]) / NODE_SPACING)))
    rows = max(2, int(round((hi[1] - lo[1]) / NODE_SPACING)))
    dx, dy = (hi[0] - lo[0]) / cols, (hi[1] - lo[1]) / rows
    nodes, edges, ids = [], [], {}
    for j in range(rows):
        for i in range(cols):
            ids[i, j] = "n%d" % (len(nodes) + 1)
            nodes.append({"id": ids[i, j], "x": r(lo[0] + (i + 0.5) * dx),
                          "y": r(lo[1] + (j + 0.5) * dy)})
    for j in range(rows):
        for i in range(cols):
            if i + 1 < cols:
                edges.append({"from": ids[i, j], "to": ids[i + 1, j], "width": r(dy)})
            if j + 1 < rows:
                edges.append({"from": ids[i, j], "to": ids[i, j + 1], "width": r(dx)})
    fov = math.radians(60)
    intrinsics, vfov = pinhole(fov, 960, 720)
    return {
        "$schema": SCHEMA,
        "name": name,
        "description": description,
        "bounds": {"min": list(lo), "max": list(hi)},
        "step_length": 1.0,
        "camera": {"fov": r(fov), "max_range": 10.0, "min_range": 0.3,
                   "mount_height": MRCLAM_CAMERA_Z, "vertical_fov": vfov,
                   "intrinsics": intrinsics, "image_size": {"width": 960, "height": 720}},
        "symbols": default_symbols(),
        # Tubes are cylinders: no "facing", they look alike from every side.
        "landmarks": [{"id": "L%d" % s, "class": classes[s], "x": r(x, 6), "y": r(y, 6),
                       "z": TUBE_Z, "width": TUBE_DIAMETER, "height": TUBE_BARCODE_H}
                      for s, (x, y) in sorted(landmarks.items())],
        "walls": walls,
        "nodes": nodes,
        "edges": edges,
    }


SEMANTIC_CLASSES = ["tube_red", "tube_green", "tube_blue", "tube_yellow", "tube_white"]


def spread_classes(landmarks):
    """Partitions the 15 tubes into 5 classes of 3 whose members lie far apart.

    Maximises (smallest distance between two tubes of one class, then the sum
    of those distances) by pairwise swaps from a round-robin start; fully
    deterministic.
    """
    subjects = sorted(landmarks)
    group = {s: k % 5 for k, s in enumerate(subjects)}

    def dist(a, b):
        return math.dist(landmarks[a], landmarks[b])

    def score():
        pairs = [dist(a, b) for a, b in itertools.combinations(subjects, 2)
                 if group[a] == group[b]]
        # Five tubes or fewer: every class has one member, none is shared.
        return (min(pairs), sum(pairs)) if pairs else (math.inf, 0.0)

    best = score()
    improved = True
    while improved:
        improved = False
        for a, b in itertools.combinations(subjects, 2):
            if group[a] == group[b]:
                continue
            group[a], group[b] = group[b], group[a]
            s = score()
            if s > best:
                best, improved = s, True
            else:
                group[a], group[b] = group[b], group[a]
    return {s: SEMANTIC_CLASSES[group[s]] for s in subjects}, best[0]


def compact(value, indent):
    """JSON text of value: on one line when it fits in 100 columns, else
    one member a line (lists of objects: one object a line)."""
    flat = json.dumps(value, separators=(", ", ": "))
    if len(flat) + indent <= 100 or not isinstance(value, (dict, list)) or not value:
        return flat
    pad = " " * (indent + 2)
    if isinstance(value, dict):
        items = ["%s%s: %s" % (pad, json.dumps(k), compact(v, indent + 2))
                 for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + " " * indent + "}"
    items = [pad + json.dumps(v, separators=(", ", ": ")) for v in value]
    return "[\n" + ",\n".join(items) + "\n" + " " * indent + "]"


def dump(doc, path):
    """Readable, diff-friendly JSON: one landmark / node / edge / wall a line."""
    with open(path, "w") as f:
        f.write(compact(doc, 0) + "\n")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mrclam", default=os.path.join(
        ROOT, "..", "shared", "data", "mrclam", "MRCLAM_Dataset6"))
    parser.add_argument("--out", default=os.path.join(ROOT, "data", "maps"))
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    dump(paper_corridor(), os.path.join(args.out, "paper_corridor.json"))
    dump(office_t(), os.path.join(args.out, "office_t.json"))

    if not os.path.isdir(args.mrclam):
        print("make_maps: %s not found; MRCLAM maps not written" % args.mrclam, file=sys.stderr)
        return 1
    landmarks, lo, hi = mrclam_extent(args.mrclam)
    if not landmarks:
        print("make_maps: %s lists no landmark; MRCLAM maps not written"
              % os.path.join(args.mrclam, "Landmark_Groundtruth.dat"), file=sys.stderr)
        return 1
    number = re.search(r"Dataset(\d+)$", os.path.basename(os.path.normpath(args.mrclam)))
    run = "dataset %s" % number.group(1) if number else os.path.basename(
        os.path.normpath(args.mrclam))
    identity = {s: "tube_%d" % s for s in landmarks}
    semantic, spread = spread_classes(landmarks)
    sizes = sorted({list(semantic.values()).count(c) for c in set(semantic.values())})
    members = "%d" % sizes[0] if len(sizes) == 1 else "%d-%d" % (sizes[0], sizes[-1])
    apart = ("members at least %.2f m apart" % spread if math.isfinite(spread)
             else "no class shared")
    # Both maps are made before either is written: a failure leaves neither.
    maps = [
        (mrclam_base("mrclam",
                     "UTIAS MRCLAM %s arena: the %d barcode tubes at their surveyed "
                     "positions (Landmark_Groundtruth.dat), each its own class, so a "
                     "detection identifies one tube; walls at the robots' ground-truth extent "
                     "plus %.1f m." % (run, len(landmarks), MARGIN), landmarks, lo, hi,
                     identity), "mrclam.json"),
        (mrclam_base("mrclam_semantic",
                     "UTIAS MRCLAM %s arena with the tubes in %d classes of %s (%s): a "
                     "detection names a class, not a tube." % (
                         run, len(set(semantic.values())), members, apart),
                     landmarks, lo, hi, semantic), "mrclam_semantic.json"),
    ]
    for doc, name in maps:
        dump(doc, os.path.join(args.out, name))
    return 0


if __name__ == "__main__":
    sys.exit(main())
