#!/usr/bin/env python3
"""Driver of the rule-engine benchmarks; run it through run.sh.

Every measurement is a whole process (start-up and loading included), timed
by wall clock; its peak resident set size comes from GNU time (%M), or the
kernel's rusage of that child (os.wait4) where GNU time is missing. Each figure is the median of --runs runs, all in
this one invocation on this one machine, so the ratios compare like with like.

Exit status: 0 all outputs agree and all targets are met; 1 some outputs
disagree (or a tool failed); 3 outputs agree but a speed or memory target
was missed.
"""
import argparse
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))


class ToolFailed(Exception):
    pass


GNU_TIME = "/usr/bin/time"


def run_once(cmd, cwd, stdin_path=None):
    """Runs cmd; returns (seconds, cpu_seconds, peak_rss_bytes, stdout, stderr, exit_code).

    CPU seconds are the child's user + system time. Peak RSS comes from GNU
    time (%M) when installed: a child forked from this
    Python process would otherwise inherit Python's resident size as its
    high-water mark until exec. Without GNU time, os.wait4's rusage is used
    (so small figures then have Python's RSS as a floor).
    """
    use_time = os.access(GNU_TIME, os.X_OK)
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err, \
            tempfile.NamedTemporaryFile(mode="r") as rss_file:
        full = ([GNU_TIME, "-f", "%M %U %S", "-o", rss_file.name] if use_time else []) + cmd
        stdin = open(stdin_path, "rb") if stdin_path else subprocess.DEVNULL
        try:
            start = time.perf_counter()
            proc = subprocess.Popen(full, cwd=cwd, stdin=stdin, stdout=out, stderr=err)
            _, status, usage = os.wait4(proc.pid, 0)
            seconds = time.perf_counter() - start
        finally:
            if stdin_path:
                stdin.close()
        proc.returncode = os.waitstatus_to_exitcode(status)
        peak = usage.ru_maxrss * 1024  # Linux reports KiB
        cpu = usage.ru_utime + usage.ru_stime
        if use_time:
            lines = [l.split() for l in rss_file.read().splitlines()]
            lines = [l for l in lines if len(l) == 3 and l[0].isdigit()]
            if lines:
                peak = int(lines[-1][0]) * 1024
                cpu = float(lines[-1][1]) + float(lines[-1][2])
        out.seek(0)
        err.seek(0)
        return (seconds, cpu, peak, out.read().decode(errors="replace"),
                err.read().decode(errors="replace"), proc.returncode)


def measure(label, cmd, cwd, runs, stdin_path=None):
    """Median seconds and median peak RSS over `runs` runs; stdout of the last."""
    times, cpus, rss = [], [], []
    stdout = ""
    for _ in range(runs):
        seconds, cpu, peak, stdout, stderr, code = run_once(cmd, cwd, stdin_path)
        if code != 0:
            raise ToolFailed(f"{label}: `{' '.join(cmd)}` exited {code}\n{stderr[-2000:]}")
        times.append(seconds)
        cpus.append(cpu)
        rss.append(peak)
    return {"label": label, "command": " ".join(cmd), "seconds": statistics.median(times),
            "all_seconds": times, "cpu_seconds": statistics.median(cpus),
            "peak_rss_bytes": int(statistics.median(rss)), "stdout": stdout}


def printsize(stdout, relation):
    """Tuple count of `relation` from .printsize output ("path\t955505")."""
    for line in stdout.splitlines():
        m = re.match(r"^\s*" + re.escape(relation) + r"\b\D*(\d+)\s*$", line)
        if m:
            return int(m.group(1))
    return None


def last_int(stdout):
    nums = re.findall(r"-?\d+", stdout)
    return int(nums[-1]) if nums else None


def provenance_flags(semloc):
    """(flags for provenance off, flags for on, note) from `rules run --help`."""
    env_off, env_on = os.environ.get("SEMLOC_PROV_OFF"), os.environ.get("SEMLOC_PROV_ON")
    if env_off is not None and env_on is not None:
        return env_off.split(), env_on.split(), "from SEMLOC_PROV_OFF/SEMLOC_PROV_ON"
    try:
        help_text = subprocess.run([semloc, "rules", "run", "--help"], capture_output=True,
                                   text=True, timeout=30).stdout
    except (OSError, subprocess.TimeoutExpired):
        help_text = ""
    has_on = re.search(r"(^|\s)--provenance\b", help_text) is not None
    has_off = "--no-provenance" in help_text
    if has_on:
        line = next((l for l in help_text.splitlines() if re.search(r"(^|\s)--provenance\b", l)), "")
        if re.search(r"on\|off|off\|on|BOOL", line, re.I):
            return ["--provenance=off"], ["--provenance=on"], "--provenance=on|off"
        return (["--no-provenance"] if has_off else []), ["--provenance"], (
            "--provenance / --no-provenance" if has_off else "--provenance")
    if has_off:
        return ["--no-provenance"], [], "default on, --no-provenance"
    return [], None, "no provenance flag in `semloc rules run --help`"


def fmt_bytes(n):
    return f"{n / (1 << 20):.1f} MiB"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--semloc", required=True, help="path of the semloc binary")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--nodes", type=int, default=1000)
    ap.add_argument("--edges", type=int, default=4000)
    ap.add_argument("--join-tuples", type=int, default=100000)
    ap.add_argument("--work", help="directory for inputs and outputs (default: a temp dir)")
    ap.add_argument("--json", help="also write the figures here as JSON")
    args = ap.parse_args()

    semloc = os.path.abspath(args.semloc)
    work = args.work or tempfile.mkdtemp(prefix="semloc-bench-rules.")
    os.makedirs(work, exist_ok=True)
    graph_dir, join_dir = os.path.join(work, "graph"), os.path.join(work, "join")
    gen = [sys.executable, os.path.join(HERE, "gen.py")]
    subprocess.run(gen + ["graph", graph_dir, "--nodes", str(args.nodes), "--edges",
                          str(args.edges), "--seed", str(args.seed)], check=True)
    subprocess.run(gen + ["join", join_dir, "--tuples", str(args.join_tuples), "--seed",
                          str(args.seed)], check=True)
    expected_paths = int(open(os.path.join(graph_dir, "expected_paths.txt")).read())

    rows, problems, misses = [], [], []
    results = {"machine": machine(), "runs": args.runs, "seed": args.seed,
               "graph": {"nodes": args.nodes, "edges": args.edges,
                         "expected_paths_bfs": expected_paths}}

    def check_count(name, got):
        if got != expected_paths:
            problems.append(f"{name} counted {got} paths, breadth-first search counts "
                            f"{expected_paths}")

    # (a) transitive closure ------------------------------------------------
    off, on, prov_note = provenance_flags(semloc)
    results["provenance_flags"] = prov_note
    tc = {}
    try:
        tc["semloc"] = measure("semloc rules run (provenance off)",
                               [semloc, "rules", "run", os.path.join(HERE, "tc.dl"), "-F", ".",
                                "-D", "-"] + off, graph_dir, args.runs)
        tc["semloc"]["result"] = printsize(tc["semloc"]["stdout"], "path")
        check_count("semloc", tc["semloc"]["result"])
        if on is not None:
            tc["semloc_prov"] = measure("semloc rules run (provenance on)",
                                        [semloc, "rules", "run", os.path.join(HERE, "tc.dl"),
                                         "-F", ".", "-D", "-"] + on, graph_dir, args.runs)
            tc["semloc_prov"]["result"] = printsize(tc["semloc_prov"]["stdout"], "path")
            check_count("semloc with provenance", tc["semloc_prov"]["result"])
        tc["baseline"] = measure("semloc memory baseline (load edges only)",
                                 [semloc, "rules", "run", os.path.join(HERE, "baseline.dl"), "-F",
                                  ".", "-D", "-"] + off, graph_dir, args.runs)
        tc["baseline"]["result"] = printsize(tc["baseline"]["stdout"], "deg")
    except ToolFailed as e:
        problems.append(str(e))
    for name, cmd, stdin in (
            ("swipl", ["swipl", os.path.join(HERE, "tc.pl"), "--", "edges.pl"], None),
            ("sqlite3", ["sqlite3", ":memory:"], os.path.join(HERE, "tc.sql"))):
        label = {"swipl": "swipl, :- table path/2", "sqlite3": "sqlite3 shell, WITH RECURSIVE UNION"}
        try:
            tc[name] = measure(label[name], cmd, graph_dir, args.runs, stdin)
            tc[name]["result"] = last_int(tc[name]["stdout"])
            check_count(name, tc[name]["result"])
        except (ToolFailed, FileNotFoundError) as e:
            problems.append(f"{name}: {e}")

    targets = {"swipl": 5.0, "sqlite3": 10.0}
    if "semloc" in tc:
        base = tc["semloc"]["seconds"]
        for peer, target in targets.items():
            if peer in tc:
                ratio = tc[peer]["seconds"] / base
                tc[peer]["speedup_of_semloc"] = ratio
                if tc["semloc"]["cpu_seconds"] > 0:
                    tc[peer]["cpu_speedup_of_semloc"] = (tc[peer]["cpu_seconds"] /
                                                         tc["semloc"]["cpu_seconds"])
                tc[peer]["target"] = target
                if ratio < target:
                    misses.append(f"semloc is {ratio:.1f}x faster than {peer}; target >= {target}x")
                if "semloc_prov" in tc:
                    tc[peer]["speedup_of_semloc_prov"] = tc[peer]["seconds"] / tc["semloc_prov"]["seconds"]
        tuples = tc["semloc"].get("result") or 0
        if tuples:
            gross = tc["semloc"]["peak_rss_bytes"] / tuples
            net = (tc["semloc"]["peak_rss_bytes"] - tc.get("baseline", {}).get("peak_rss_bytes", 0)) / tuples
            results["bytes_per_tuple_gross"] = gross
            results["bytes_per_tuple_net"] = net
            if net > 64:
                misses.append(f"{net:.1f} bytes per derived tuple (net of baseline); target <= 64")
            if "semloc_prov" in tc:
                results["bytes_per_tuple_net_prov"] = (
                    tc["semloc_prov"]["peak_rss_bytes"] - tc.get("baseline", {}).get("peak_rss_bytes", 0)) / tuples
    results["tc"] = {k: {kk: vv for kk, vv in v.items() if kk != "stdout"} for k, v in tc.items()}

    # (b) join-heavy program -----------------------------------------------
    join = None
    out_dir = os.path.join(join_dir, "out")
    os.makedirs(out_dir, exist_ok=True)
    try:
        join = measure("semloc rules run join.dl",
                       [semloc, "rules", "run", os.path.join(HERE, "join.dl"), "-F", ".", "-D",
                        out_dir] + off, join_dir, args.runs)
        staff = printsize(join["stdout"], "staff")
        want_staff = int(open(os.path.join(join_dir, "expected_staff.txt")).read())
        if staff != want_staff:
            problems.append(f"join: staff has {staff} tuples, expected {want_staff}")
        for rel in ("headcount", "payroll"):
            want = sorted(open(os.path.join(join_dir, rel + ".csv")).read().splitlines())
            path = os.path.join(out_dir, rel + ".csv")
            got = sorted(open(path).read().splitlines()) if os.path.exists(path) else None
            if got != want:
                problems.append(f"join: {rel}.csv differs from the Python computation")
        n_in = int(open(os.path.join(join_dir, "input_tuples.txt")).read())
        join["input_tuples"] = n_in
        join["derived_tuples"] = (staff or 0) + 7 + 1000 + 7  # staff, region, payroll, headcount
        join["input_tuples_per_s"] = n_in / join["seconds"]
        join["all_tuples_per_s"] = (n_in + join["derived_tuples"]) / join["seconds"]
        results["join"] = {k: v for k, v in join.items() if k != "stdout"}
    except ToolFailed as e:
        problems.append(str(e))

    # (c) frame-scoped evaluation: a Google Benchmark binary, when built.
    frame_bench = os.environ.get("SEMLOC_FRAME_BENCH")
    if frame_bench and os.path.exists(frame_bench):
        r = subprocess.run([frame_bench, "--benchmark_format=json"], capture_output=True, text=True)
        if r.returncode != 0:
            problems.append(f"frame bench failed: {r.stderr[-2000:]}")
            results["frame"] = f"failed (exit {r.returncode}; see DISAGREE/FAIL below)"
        else:
            results["frame"] = frame_summary(json.loads(r.stdout))
            for entry in results["frame"]:
                # BM_FrameScopedCold evicts the caches before every frame on
                # purpose (the cost of a frame after a context switch): reported,
                # not judged.
                if entry.get("static_facts") != 10000 or "Cold" in entry.get("name", ""):
                    continue
                # The target is judged on this thread's CPU time per frame: on a
                # shared machine the wall clock adds other processes' time slices.
                if entry.get("cpu_p99_us", 0) > 200:
                    misses.append(f"frame p99 {entry['cpu_p99_us']:.1f} us CPU "
                                  f"({entry.get('p99_us', 0):.1f} us wall); target <= 200 us")
    else:
        results["frame"] = "not run (set SEMLOC_FRAME_BENCH to the frame benchmark binary)"

    print_table(results, tc, join)
    results["problems"], results["target_misses"] = problems, misses
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)
    for p in problems:
        print("DISAGREE/FAIL:", p)
    for m in misses:
        print("TARGET MISSED:", m)
    if not args.work:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if problems else (3 if misses else 0)


def frame_summary(doc):
    """Per static-database size: wall and thread-CPU p50/p99 per frame (us)."""
    out = []
    for b in doc.get("benchmarks", []):
        entry = {"name": b.get("name")}
        for key in ("static_facts", "frames", "p50_us", "p99_us", "cpu_p50_us", "cpu_p99_us",
                    "max_us", "accepted_per_frame", "static_index_mib"):
            if key in b:
                entry[key] = b[key]
        out.append(entry)
    return out


def machine():
    cpu = "unknown"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    tools = {}
    for cmd in (["swipl", "--version"], ["sqlite3", "--version"]):
        try:
            tools[cmd[0]] = subprocess.run(cmd, capture_output=True, text=True).stdout.strip()
        except OSError:
            tools[cmd[0]] = "not installed"
    return {"nproc": os.cpu_count(), "cpu": cpu, "kernel": platform.release(), "tools": tools,
            "load_average_at_start": os.getloadavg()}


def print_table(results, tc, join):
    m = results["machine"]
    load = ", ".join(f"{x:.1f}" for x in m["load_average_at_start"])
    print(f"machine: {m['nproc']} cpus, {m['cpu']}; load average at start {load}; "
          f"runs per figure: {results['runs']} (median)")
    g = results["graph"]
    print(f"\n(a) transitive closure, {g['nodes']} nodes, {g['edges']} edges, seed "
          f"{results['seed']}: {g['expected_paths_bfs']} paths by BFS")
    print(f"{'system':44} {'wall s':>7} {'CPU s':>6} {'peak RSS':>11} {'paths':>9}  "
          "semloc speed-up (wall; CPU)")
    for key in ("semloc", "semloc_prov", "baseline", "swipl", "sqlite3"):
        if key not in tc:
            continue
        r = tc[key]
        extra = ""
        if "speedup_of_semloc" in r:
            extra = f"{r['speedup_of_semloc']:.1f}x; {r.get('cpu_speedup_of_semloc', 0):.1f}x CPU (target >= {r['target']:.0f}x)"
            if "speedup_of_semloc_prov" in r:
                extra += f", {r['speedup_of_semloc_prov']:.1f}x with provenance"
        print(f"{r['label']:44} {r['seconds']:7.3f} {r['cpu_seconds']:6.2f} "
              f"{fmt_bytes(r['peak_rss_bytes']):>11} "
              f"{str(r.get('result')):>9}  {extra}")
    print(f"provenance flags: {results['provenance_flags']}")
    if "bytes_per_tuple_net" in results:
        line = (f"memory: {results['bytes_per_tuple_net']:.1f} bytes per derived tuple net of the "
                f"baseline ({results['bytes_per_tuple_gross']:.1f} gross); target <= 64")
        if "bytes_per_tuple_net_prov" in results:
            line += f"; {results['bytes_per_tuple_net_prov']:.1f} with provenance"
        print(line)
    if join:
        print(f"\n(b) join + negation + aggregates: {join['input_tuples']} input tuples, "
              f"{join['derived_tuples']} derived: {join['seconds']:.3f} s wall, "
              f"{join['cpu_seconds']:.2f} s CPU, "
              f"{join['input_tuples_per_s']:.0f} input tuples/s, "
              f"peak RSS {fmt_bytes(join['peak_rss_bytes'])}")
    frame = results["frame"]
    if isinstance(frame, str):
        print(f"\n(c) frame-scoped evaluation: {frame}")
    else:
        print("\n(c) frame-scoped evaluation, 50 rules, 20 detections a frame (target p99 <= 200 us)")
        print(f"{'static facts':>12} {'frames':>7} {'p50 wall':>9} {'p99 wall':>9} "
              f"{'p50 CPU':>9} {'p99 CPU':>9}  (microseconds)  static index MiB")
        for e in frame:
            mib = e.get("static_index_mib")
            name = e.get("name", "")
            cold = (" (cold caches)" if "Cold" in name else
                    " (control: fixed work, no engine)" if "Control" in name else "")
            print(f"{e.get('static_facts', 0):12.0f} {e.get('frames', 0):7.0f} "
                  f"{e.get('p50_us', 0):9.1f} {e.get('p99_us', 0):9.1f} "
                  f"{e.get('cpu_p50_us', 0):9.1f} {e.get('cpu_p99_us', 0):9.1f}  "
                  f"{'' if mib is None else f'{mib:.2f}'}{cold}")

if __name__ == "__main__":
    sys.exit(main())
