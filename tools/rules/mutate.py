#!/usr/bin/env python3
"""Mutation check of the rule tests (rules/README.md, "Are the tests good enough?").

Applies deliberate bugs to the shipped rule sets (rules/*.dl) one at a time -
a changed comparison, a dropped negation, a dropped premise, swapped
arguments, a changed constant or declaration - runs `semloc rules test` on a
copy of rules/ with the bug in, and counts the mutants the tests catch (some
case fails, or the rule set no longer loads). Prints one line per mutant and
the score `caught/total`; exits 1 when a mutant survives.

  tools/rules/mutate.py [--semloc build/default/bin/semloc] [--jobs 2] [--only TEXT]

Each mutation names its file and an exact piece of text that must occur in
it exactly once (the script stops with an error otherwise, so the list stays
in step with the rule sets).
"""
import argparse
import concurrent.futures
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# (file, text, replacement, what the bug is)
MUTATIONS = [
    # ---- plausibility.dl
    ("plausibility.dl", "det(D, L, _, _, _), !known_class(L).", "det(D, L, _, _, _), known_class(L).",
     "unknown class: negation dropped"),
    ("plausibility.dl", "known_class(L), !is_moving(L), !is_landmark_class(L)",
     "known_class(L), !is_landmark_class(L)", "not a landmark: premise !is_moving dropped"),
    ("plausibility.dl", "is_landmark_class(L), !mapped_class(L)", "is_landmark_class(L), mapped_class(L)",
     "absent from map: negation dropped"),
    ("plausibility.dl", "(Z < Lo - M ; Z > Hi + M)", "(Z > Lo - M ; Z > Hi + M)",
     "floating: < became >"),
    ("plausibility.dl", "(Z < Lo - M ; Z > Hi + M)", "(Z < Lo - M ; Z > Hi - M)",
     "floating: + margin became - margin"),
    ("plausibility.dl", "(Bn > Fov / 2 + M ;", "(Bn < Fov / 2 + M ;", "field of view: > became <"),
    ("plausibility.dl", "Bn < -(Fov / 2) - M)", "Bn > -(Fov / 2) - M)", "field of view: < became >"),
    ("plausibility.dl", "R > Max + M0 + M1 * R", "R < Max + M0 + M1 * R", "maximum range: > became <"),
    ("plausibility.dl", "camera(_, _, Min, _), R < Min.", "camera(_, _, Min, _), R > Min.",
     "minimum range: < became >"),
    ("plausibility.dl", "(Phys > Size * K ;", "(Phys < Size * K ;", "size: > became <"),
    ("plausibility.dl", "Phys * K < Size)", "Phys * K > Size)", "size: < became >"),
    ("plausibility.dl", "@inside_wall(WX, WY, C) = 1", "@inside_wall(WX, WY, C) = 0",
     "inside a wall: = 1 became = 0"),
    ("plausibility.dl", "is_free_standing(L),\n  param(\"wall_clearance\"",
     "is_wall_mounted(L),\n  param(\"wall_clearance\"", "inside a wall: free-standing became wall-mounted"),
    ("plausibility.dl", "S > 0,", "S < 0,", "sight line: > became <"),
    ("plausibility.dl", "sight_blocked(D, 0.0), sight_blocked(D, MB), sight_blocked(D, -MB).",
     "sight_blocked(D, 0.0), sight_blocked(D, -MB).", "behind a wall: premise at +margin dropped"),
    ("plausibility.dl", "W > M0 + M1 * R", "W < M0 + M1 * R", "not on a wall: > became <"),
    ("plausibility.dl", "det_seq(D, N), !has_single_rejection(D).", "det_seq(D, N), has_single_rejection(D).",
     "candidate: negation dropped"),
    ("plausibility.dl", "(SA > SB ; SA = SB, NA < NB)", "(SA < SB ; SA = SB, NA < NB)", "outranks: > became <"),
    ("plausibility.dl", "(SA > SB ; SA = SB, NA < NB)", "(SA > SB ; SA = SB, NA > NB)",
     "outranks: tie break < became >"),
    ("plausibility.dl", "candidate(B, L, SB, _, _, NB), A != B,", "candidate(B, L, SB, _, _, NB), A = B,",
     "outranks: != became ="),
    ("plausibility.dl", "RA - RB <= M0 + M1 * RB", "RA - RB > M0 + M1 * RB", "duplicate: <= became >"),
    ("plausibility.dl", "Diff <= MB, Diff >= -MB", "Diff > MB, Diff >= -MB", "duplicate: bearing <= became >"),
    ("plausibility.dl", "count : { landmark(_, C, _, _, _) } = 1", "count : { landmark(_, C, _, _, _) } = 2",
     "identity class: = 1 became = 2"),
    ("plausibility.dl", "det(D, _, _, _, _), !has_rejection(D).", "det(D, _, _, _, _), has_rejection(D).",
     "accepted: negation dropped"),
    ("plausibility.dl", "param(N, V) :- plausibility_param(N, V).", "param(V, N) :- plausibility_param(N, V).",
     "param: arguments swapped"),
    # ---- context.dl
    ("context.dl", "(X - LX) * cos(F) + (Y - LY) * sin(F) > 0.", "(X - LX) * cos(F) + (Y - LY) * sin(F) < 0.",
     "faces_point: > became <"),
    ("context.dl", "!landmark_facing(L, _).", "landmark_facing(L, _).", "faces_point: negation dropped"),
    ("context.dl", "R >= Min,", "R < Min,", "in_sight: >= became <"),
    ("context.dl", "R <= Max,", "R > Max,", "in_sight: <= became >"),
    ("context.dl", "Elev <= VFov / 2,", "Elev > VFov / 2,", "in_sight: vertical <= became >"),
    ("context.dl", "LY - (LY - Y) * M / R) = 0.", "LY - (LY - Y) * M / R) = 1.", "in_sight: occlusion = 0 became = 1"),
    ("context.dl", "  faces_point(L, X, Y),\n", "", "in_sight: premise faces_point dropped"),
    ("context.dl", "B <= Fov / 2, B >= -(Fov / 2).", "B > Fov / 2, B >= -(Fov / 2).", "sees_metric: <= became >"),
    ("context.dl", "distance_symbol(_, J, Lo, _), J = I - 1.", "distance_symbol(_, J, Lo, _), J = I + 1.",
     "distance_interval: I - 1 became I + 1"),
    ("context.dl", "D < 3.141592653589793 / 8.0.", "D > 3.141592653589793 / 8.0.", "bearing_of: < became >"),
    ("context.dl", "R >= Lo,\n  R < Up,", "R >= Lo,\n  R > Up,", "sees: < became >"),
    ("context.dl", "I = J + 1, !relation_band(I, _).", "I = J + 1, relation_band(I, _).",
     "band_interval: negation dropped"),
    ("context.dl", "band_count(C + 1) :-", "band_count(C) :-", "band_count: + 1 dropped"),
    ("context.dl", "sees_metric(N, H, B, _, BB), A != B,", "sees_metric(N, H, B, _, BB), A = B,",
     "relation: != became ="),
    ("context.dl", "(BB > BA, I = K - 1 - Band", "(BB < BA, I = K - 1 - Band", "relation: side > became <"),
    ("context.dl", "I = K - 1 - Band ;", "I = K - Band ;", "relation: - 1 dropped"),
    # ---- ontology.dl
    ("ontology.dl", "sub_class(C, E) :- sub_class(C, D), direct_sub(D, E).",
     "sub_class(E, C) :- sub_class(C, D), direct_sub(D, E).", "sub_class: head arguments swapped"),
    ("ontology.dl", "class_value(D, P, V), !states_value(C, P).", "class_value(D, P, V), states_value(C, P).",
     "class_value: negation dropped"),
    ("ontology.dl", "class_flag(D, P, V), !states_flag(C, P).", "class_flag(D, P, V).",
     "class_flag: premise !states_flag dropped"),
    ("ontology.dl", "triple(C, \"rdfs:subClassOf\", D), C != D.", "triple(C, \"rdfs:subClassOf\", D), C = D.",
     "strict_sub: != became ="),
    ("ontology.dl", "triple(P, \"rdfs:range\", C), object_property(P).", "triple(P, \"rdfs:range\", C).",
     "rdf_type range: premise object_property dropped"),
    ("ontology.dl", "class_flag(C, \"semloc:isStatic\", \"false\")", "class_flag(C, \"semloc:isStatic\", \"true\")",
     "is_moving: false became true"),
    ("ontology.dl", "K != \"qualitative_symbol\"", "K = \"qualitative_symbol\"", "ontology_symbol: != became ="),
    ("ontology.dl", "sub_class(C2, C), sub_class(D2, D).", "sub_class(C, C2), sub_class(D2, D).",
     "disjoint_class: subclass arguments swapped"),
    ("ontology.dl", "holds(O, Q, S) :- holds(S, P, O), inverse(P, Q).",
     "holds(S, Q, O) :- holds(S, P, O), inverse(P, Q).", "holds inverse: direction kept"),
    ("ontology.dl", "holds(S, P, M), transitive(P), holds(M, P, O)", "holds(S, P, M), holds(M, P, O)",
     "holds transitive: premise transitive dropped"),
    ("ontology.dl", "rdf_type(X, C) :- landmark(X, L, _, _, _), class_label(C, L).",
     "rdf_type(X, C) :- landmark(X, L, _, _, _), class_label(L, C).", "rdf_type landmark: arguments swapped"),
    # ---- contextual_map.dl and geometry.dl: declarations against the host's facts
    ("contextual_map.dl", ".decl landmark_size(id: symbol, w: float, h: float)",
     ".decl landmark_size(id: symbol, w: float, h: number)", "landmark_size: float became number"),
    ("contextual_map.dl", ".decl relation_band(index: number, upper: float)",
     ".decl relation_band(upper: float, index: number)", "relation_band: attributes swapped"),
    ("geometry.dl", ".functor dist(x1: float, y1: float, x2: float, y2: float): float",
     ".functor dist(x1: float, y1: float, x2: float, y2: float): number", "@dist: result float became number"),
]


def run_mutant(semloc, index, mutation):
    file, text, replacement, what = mutation
    work = tempfile.mkdtemp(prefix="semloc-mutant-")
    try:
        shutil.copytree(os.path.join(ROOT, "rules"), os.path.join(work, "rules"))
        os.symlink(os.path.join(ROOT, "ontology"), os.path.join(work, "ontology"))
        path = os.path.join(work, "rules", file)
        with open(path, encoding="utf-8") as f:
            source = f.read()
        with open(path, "w", encoding="utf-8") as f:
            f.write(source.replace(text, replacement, 1))
        result = subprocess.run([semloc, "rules", "test", "rules/"], cwd=work,
                                capture_output=True, text=True, timeout=300)
        summary = (result.stdout.strip().splitlines() or ["(no output)"])[-1]
        if result.returncode == 2:
            summary = "rule set does not load"
        return index, result.returncode != 0, summary
    finally:
        shutil.rmtree(work, ignore_errors=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--semloc", default=os.path.join(ROOT, "build", "default", "bin", "semloc"))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--only", default="", help="run only the mutations whose description contains this")
    args = parser.parse_args()
    args.semloc = os.path.abspath(args.semloc)

    for file, text, _, what in MUTATIONS:
        with open(os.path.join(ROOT, "rules", file), encoding="utf-8") as f:
            n = f.read().count(text)
        if n != 1:
            sys.exit(f"mutate.py: {file}: the text of mutation '{what}' occurs {n} times, not once")

    baseline = subprocess.run([args.semloc, "rules", "test", "rules/"], cwd=ROOT,
                              capture_output=True, text=True)
    if baseline.returncode != 0:
        sys.exit("mutate.py: the unmutated rule tests fail; fix them first:\n" + baseline.stdout[-2000:])

    selected = [(i, m) for i, m in enumerate(MUTATIONS) if args.only in m[3]]
    results = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for index, caught, summary in pool.map(lambda im: run_mutant(args.semloc, *im), selected):
            results[index] = (caught, summary)
    caught_count = 0
    for index, mutation in selected:
        caught, summary = results[index]
        caught_count += caught
        print(f"{'caught  ' if caught else 'SURVIVED'}  {mutation[0]:18} {mutation[3]:50} {summary}")
    print(f"{caught_count}/{len(selected)} mutants caught")
    return 0 if caught_count == len(selected) else 1


if __name__ == "__main__":
    sys.exit(main())
