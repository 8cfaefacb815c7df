#!/usr/bin/env python3
"""Input generators for the rule-engine benchmarks (tools/bench/rules/run.sh).

  gen.py graph OUT_DIR --nodes N --edges M --seed S
      A random directed graph with M distinct edges (no self-loops) over N
      nodes, written as edge.facts (tab-separated, for semloc), edges.pl
      (Prolog facts) and edges.tsv (for the sqlite3 shell's .import).
      Also writes expected_paths.txt: the number of pairs (x, y) with a path
      of length >= 1, counted by breadth-first search from every node.

  gen.py join OUT_DIR --tuples T --seed S
      Input of the join benchmark: about T tuples over emp, dept, site,
      closed and contractor, written as <rel>.facts, plus the expected
      headcount.csv / payroll.csv computed here in plain Python.

Seeded: the same arguments always give the same files.
"""
import argparse
import os
import random
from collections import deque


def write_rows(path, rows):
    with open(path, "w") as f:
        for r in rows:
            f.write("\t".join(str(c) for c in r) + "\n")


def graph(args):
    rng = random.Random(args.seed)
    edges = set()
    while len(edges) < args.edges:
        a, b = rng.randrange(args.nodes), rng.randrange(args.nodes)
        if a != b:
            edges.add((a, b))
    edges = sorted(edges)
    os.makedirs(args.out, exist_ok=True)
    write_rows(os.path.join(args.out, "edge.facts"), edges)
    write_rows(os.path.join(args.out, "edges.tsv"), edges)
    with open(os.path.join(args.out, "edges.pl"), "w") as f:
        f.write(":- dynamic edge/2.\n")
        for a, b in edges:
            f.write(f"edge({a},{b}).\n")
    succ = [[] for _ in range(args.nodes)]
    for a, b in edges:
        succ[a].append(b)
    total = 0
    for s in range(args.nodes):
        seen = bytearray(args.nodes)
        todo = deque(succ[s])
        count = 0
        while todo:
            n = todo.popleft()
            if seen[n]:
                continue
            seen[n] = 1
            count += 1
            todo.extend(succ[n])
        total += count
    with open(os.path.join(args.out, "expected_paths.txt"), "w") as f:
        f.write(f"{total}\n")


def join(args):
    rng = random.Random(args.seed)
    n_site, n_dept = 100, 1000
    n_contractor = int(args.tuples * 0.1)
    n_closed = 10
    # Employees make up the rest, so the input has exactly T tuples.
    n_emp = args.tuples - n_contractor - n_dept - n_site - n_closed
    site = [(s, s % 7) for s in range(n_site)]
    dept = [(d, rng.randrange(n_site)) for d in range(n_dept)]
    emp = [(e, rng.randrange(n_dept), 1000 + rng.randrange(9000)) for e in range(n_emp)]
    contractor = sorted(rng.sample(range(n_emp), n_contractor))
    closed = sorted(rng.sample(range(n_site), n_closed))
    os.makedirs(args.out, exist_ok=True)
    write_rows(os.path.join(args.out, "site.facts"), site)
    write_rows(os.path.join(args.out, "dept.facts"), dept)
    write_rows(os.path.join(args.out, "emp.facts"), emp)
    write_rows(os.path.join(args.out, "contractor.facts"), [(c,) for c in contractor])
    write_rows(os.path.join(args.out, "closed.facts"), [(c,) for c in closed])

    # Expected results, computed directly (see join.dl for the rules).
    region_of_site = dict(site)
    site_of_dept = dict(dept)
    closed_set, contractor_set = set(closed), set(contractor)
    staff = set()
    for e, d, _ in emp:
        s = site_of_dept[d]
        if s not in closed_set:
            staff.add((e, d, s, region_of_site[s]))
    regions = sorted(set(region_of_site.values()))
    headcount = {r: 0 for r in regions}
    for _, _, _, r in staff:
        headcount[r] += 1
    payroll = {d: 0 for d, _ in dept}
    for e, d, sal in emp:
        if e not in contractor_set:
            payroll[d] += sal
    write_rows(os.path.join(args.out, "headcount.csv"), sorted(headcount.items()))
    write_rows(os.path.join(args.out, "payroll.csv"), sorted(payroll.items()))
    with open(os.path.join(args.out, "expected_staff.txt"), "w") as f:
        f.write(f"{len(staff)}\n")
    with open(os.path.join(args.out, "input_tuples.txt"), "w") as f:
        f.write(f"{len(site) + len(dept) + len(emp) + len(contractor) + len(closed)}\n")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sub = p.add_subparsers(dest="what", required=True)
    g = sub.add_parser("graph")
    g.add_argument("out")
    g.add_argument("--nodes", type=int, default=1000)
    g.add_argument("--edges", type=int, default=4000)
    g.add_argument("--seed", type=int, default=1)
    j = sub.add_parser("join")
    j.add_argument("out")
    j.add_argument("--tuples", type=int, default=100000)
    j.add_argument("--seed", type=int, default=1)
    args = p.parse_args()
    graph(args) if args.what == "graph" else join(args)


if __name__ == "__main__":
    main()
