#!/usr/bin/env python3
"""Regenerates facts/edge.facts, path.csv and scc.csv for this case.

The expected closure is computed here by breadth-first search from every
node, independently of any Datalog engine. Seeded, so reruns are identical.
"""
import os
import random
from collections import deque

here = os.path.dirname(os.path.abspath(__file__))
rng = random.Random(20261214)
nodes = 40
edges = set()
while len(edges) < 70:
    a, b = rng.randrange(nodes), rng.randrange(nodes)
    edges.add((a, b))
succ = {n: [] for n in range(nodes)}
for a, b in sorted(edges):
    succ[a].append(b)

reach = {}
for s in range(nodes):
    seen, todo = set(), deque(succ[s])
    while todo:
        n = todo.popleft()
        if n in seen:
            continue
        seen.add(n)
        todo.extend(succ[n])
    reach[s] = seen

os.makedirs(os.path.join(here, "facts"), exist_ok=True)
with open(os.path.join(here, "facts", "edge.facts"), "w") as f:
    for a, b in sorted(edges):
        f.write(f"{a}\t{b}\n")
with open(os.path.join(here, "path.csv"), "w") as f:
    for a in range(nodes):
        for b in sorted(reach[a]):
            f.write(f"{a}\t{b}\n")
with open(os.path.join(here, "scc.csv"), "w") as f:
    for a in range(nodes):
        for b in sorted(reach[a]):
            if a < b and a in reach[b]:
                f.write(f"{a}\t{b}\n")
