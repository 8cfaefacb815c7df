"""Medians, the table and the checks of tools/bench/lib/interleaved.sh's runs."""
import json
import statistics
import sys


def medians(d, prefix, runs):
    """Per benchmark: the median CPU and wall times in ms over RUNS runs."""
    cpu, wall = {}, {}
    for i in range(runs):
        for b in json.load(open(f"{d}/{prefix}_{i}.json"))["benchmarks"]:
            if b.get("error_occurred"):
                sys.exit(f"{prefix} binary: {b['name']}: {b.get('error_message')}")
            name = b["name"].removesuffix("/iterations:1/process_time")
            scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
            cpu.setdefault(name, []).append(b["cpu_time"] * scale)
            wall.setdefault(name, []).append(b["real_time"] * scale)
    return ({k: statistics.median(v) for k, v in cpu.items()},
            {k: statistics.median(v) for k, v in wall.items()})


def print_table(ms, wall, base, runs, name_width, col_width, decimals, speedup_decimals,
                sort=False):
    """One line per benchmark; with a baseline (base not empty) its CPU time and the speedup."""
    head = f"{'benchmark (medians of %d runs)' % runs:{name_width}s} " \
           f"{'cpu ms':>{col_width}s} {'wall ms':>{col_width}s}"
    if base: head += f" {'base cpu':>{col_width}s} {'speedup':>8s}"
    print(head)
    for k in sorted(ms) if sort else ms:
        v = ms[k]
        line = f"{k:{name_width}s} {v:{col_width}.{decimals}f} {wall[k]:{col_width}.{decimals}f}"
        if base and k in base:
            line += f" {base[k]:{col_width}.{decimals}f} {base[k] / v:7.{speedup_decimals}f}x"
        print(line)


class Checks:
    """PASS/FAIL lines; ok is False once a value is over its limit."""

    def __init__(self, limit_text, value_format):
        self.ok = True
        self.limit_text = limit_text  # e.g. "limit {limit:g}" or "target <= {limit}"
        self.value_format = value_format  # e.g. ".1f"

    def check(self, text, value, limit):
        good = value <= limit
        self.ok &= good
        print(f"{'PASS' if good else 'FAIL'}  {text}: {value:{self.value_format}} "
              f"({self.limit_text.format(limit=limit)})")
