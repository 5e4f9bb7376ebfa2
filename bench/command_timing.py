#!/usr/bin/env python3
"""Wall time of lincov-mc commands as a user runs them, two binaries interleaved.

Runs each command once per repeat with every binary given, alternating the binaries (A B A B ...,
the order flipped on every other repeat), so that both see the same load on a shared machine;
prints for each command the median wall time, its range, the median CPU time (user + system,
gnuplot's included) and the median of the per-repeat ratios of wall times (first binary / each
other one). The figures of one invocation are comparable with each other;
figures of two invocations are not (the load changes). With lincov_a and budget_a both chosen
it also prints, per binary, the budget's wall time over the plain LinCov's (docs/budget.md "Cost").

Commands (run from the repository root, outputs into a temporary folder):
  plan_a     plan scenarios/example_a.toml
  lincov_a   lincov scenarios/example_a.toml
  lincov_b   lincov scenarios/example_b.toml          (the study of feature knowledge levels)
  budget_a   budget scenarios/example_a.toml          (the error budget; docs/budget.md)
  mc_a_1     montecarlo scenarios/example_a.toml --samples S --threads 1
  mc_a_2     montecarlo scenarios/example_a.toml --samples 2S --threads 2
For the Monte Carlo commands it also prints samples per second per core, taken from the
command's own wall time (so including its reference flight and writing), and the 1 → 2 thread
scaling (2S samples on 2 threads against S on 1, per core).

Usage:
  bench/command_timing.py --bin OLD/lincov-mc --bin NEW/lincov-mc [--repeats 5] [--samples 16]
                          [--only plan_a,lincov_a] [--json out.json]
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def commands(samples):
    """(name, arguments, samples per core or None)."""
    return [
        ("plan_a", ["plan", "scenarios/example_a.toml"], None),
        ("lincov_a", ["lincov", "scenarios/example_a.toml"], None),
        ("lincov_b", ["lincov", "scenarios/example_b.toml"], None),
        ("budget_a", ["budget", "scenarios/example_a.toml"], None),
        ("mc_a_1", ["montecarlo", "scenarios/example_a.toml", "--samples", str(samples),
                    "--threads", "1"], (samples, 1)),
        ("mc_a_2", ["montecarlo", "scenarios/example_a.toml", "--samples", str(2 * samples),
                    "--threads", "2"], (2 * samples, 2)),
    ]


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_once(binary, args, out_dir):
    """(wall, CPU) seconds of one run; CPU is user + system of the command and its children
    (gnuplot), less sensitive to the machine's load than the wall time."""
    cpu0 = children_cpu()
    start = time.perf_counter()
    proc = subprocess.run([binary] + args + ["--out", out_dir], cwd=REPO,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        sys.exit(f"{binary} {' '.join(args)}: exit status {proc.returncode}\n{proc.stderr}")
    return wall, children_cpu() - cpu0


def folder_bytes(path):
    total = 0
    for root, _, files in os.walk(path):
        total += sum(os.path.getsize(os.path.join(root, f)) for f in files)
    return total


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", action="append", required=True, help="a lincov-mc binary (repeat)")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--samples", type=int, default=16, help="Monte Carlo samples per thread")
    ap.add_argument("--only", default="", help="comma-separated command names")
    ap.add_argument("--json", default="", help="write every wall time to this file")
    a = ap.parse_args()
    if a.repeats < 1 or a.samples < 1:
        sys.exit("--repeats and --samples must be >= 1")
    bins = [os.path.abspath(b) for b in a.bin]
    for b in bins:
        if not os.access(b, os.X_OK):
            sys.exit(f"--bin {b}: not an executable file")
    chosen = [c for c in commands(a.samples) if not a.only or c[0] in a.only.split(",")]
    if not chosen:
        sys.exit(f"--only {a.only}: no such command")
    walls = {(c[0], b): [] for c in chosen for b in bins}
    cpus = {(c[0], b): [] for c in chosen for b in bins}
    sizes = {}
    load = []
    with tempfile.TemporaryDirectory(prefix="lincov_mc_timing_") as tmp:
        for rep in range(a.repeats):
            load.append(os.getloadavg()[0])
            for name, args, _ in chosen:
                order = bins if rep % 2 == 0 else list(reversed(bins))
                for b in order:
                    # A new folder per run: the commands refuse a folder holding a run.
                    out = os.path.join(tmp, f"{name}_{bins.index(b)}_{rep}")
                    wall, cpu = run_once(b, args, out)
                    walls[(name, b)].append(wall)
                    cpus[(name, b)].append(cpu)
                    sizes[(name, b)] = folder_bytes(out)
    print(f"{a.repeats} repeats, load average (1 min) at the repeats' starts: "
          f"{min(load):.2f}-{max(load):.2f}")
    for i, b in enumerate(bins):
        print(f"  bin {i}: {b}")
    for name, args, mc in chosen:
        print(f"{name}: lincov-mc {' '.join(args)}")
        for i, b in enumerate(bins):
            w = walls[(name, b)]
            line = (f"  bin {i}: median {statistics.median(w):.3f} s "
                    f"[{min(w):.3f}-{max(w):.3f}], CPU {statistics.median(cpus[(name, b)]):.3f} s, "
                    f"output {sizes[(name, b)] / 1e6:.3f} MB")
            if mc:
                line += f", {mc[0] / mc[1] / statistics.median(w):.2f} samples/s/core"
            if i > 0:
                ratios = [x / y for x, y in zip(walls[(name, bins[0])], w)]
                line += f"; bin 0 / bin {i}: median {statistics.median(ratios):.2f}x"
            print(line)
    if any(c[0] == "lincov_a" for c in chosen) and any(c[0] == "budget_a" for c in chosen):
        for i, b in enumerate(bins):
            ratios = [x / y for x, y in zip(walls[("budget_a", b)], walls[("lincov_a", b)])]
            print(f"budget_a / lincov_a, bin {i}: "
                  f"{statistics.median(walls[('budget_a', b)]) / statistics.median(walls[('lincov_a', b)]):.2f}x "
                  f"of the medians, median of the per-repeat ratios {statistics.median(ratios):.2f}x")
    if any(c[0] == "mc_a_1" for c in chosen) and any(c[0] == "mc_a_2" for c in chosen):
        for i, b in enumerate(bins):
            one = statistics.median(walls[("mc_a_1", b)])
            two = statistics.median(walls[("mc_a_2", b)])
            print(f"scaling 1 -> 2 threads, bin {i}: {2 * one / two:.2f}x "
                  f"(twice the samples on 2 threads)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"bins": bins, "repeats": a.repeats, "load": load,
                       "walls": {f"{n}|{bins.index(b)}": w for (n, b), w in walls.items()},
                       "cpus": {f"{n}|{bins.index(b)}": w for (n, b), w in cpus.items()},
                       "bytes": {f"{n}|{bins.index(b)}": s for (n, b), s in sizes.items()}},
                      f, indent=1)


if __name__ == "__main__":
    main()
