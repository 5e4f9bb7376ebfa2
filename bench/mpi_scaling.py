#!/usr/bin/env python3
"""Monte Carlo across MPI ranks against one process: 1 -> 2 ranks scaling and MPI's overhead
against threads, medians of repeated runs (docs/campaigns.md, "Timing").

Runs, interleaved in every repeat (the order rotated each repeat, so all see the same load on a
shared machine), the same N samples of `montecarlo SCENARIO --seed 1`:
  threads_1   lincov-mc ... --threads 1                     (one process, one thread)
  threads_2   lincov-mc ... --threads 2                     (one process, two threads)
  mpi_1       mpirun -n 1 lincov-mc ... --threads 1
  mpi_2       mpirun -n 2 lincov-mc ... --threads 1         (two ranks, one thread each)
  shards_2    two processes at once, --samples 0:N/2 and N/2:N, --threads 1 (no MPI: what the
              machine gives two independent processes under its current load)
and prints each median wall time [range], then
  1 -> 2 ranks:   t(mpi_1) / (2 t(mpi_2))     fraction of ideal (1.0: twice as fast)
  1 -> 2 threads: t(threads_1) / (2 t(threads_2))
  MPI vs threads: t(mpi_2) / t(threads_2)     (> 1: MPI slower)
  MPI vs shards:  t(mpi_2) / t(shards_2)      (MPI's own cost against two plain processes)
  CPU:            CPU(mpi_2) / CPU(threads_1)  (user + system of all processes: MPI's extra work)
  mpirun launch:  t(mpi_1) - t(threads_1)     [s]
The wall time is the whole command (reference flight, sample store, outputs, mpirun's start).

Usage:
  bench/mpi_scaling.py [--bin build/app/lincov-mc] [--scenario scenarios/example_a.toml]
                       [--samples 24] [--repeats 5] [--mpirun mpirun] [--json out.json]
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
MPIRUN_FLAGS = ["--oversubscribe", "--allow-run-as-root", "--bind-to", "none"]


def configs(binary, mpirun, scenario, samples):
    run = ["montecarlo", scenario, "--samples", str(samples), "--seed", "1", "--quiet"]
    return [
        ("threads_1", [binary] + run + ["--threads", "1"]),
        ("threads_2", [binary] + run + ["--threads", "2"]),
        ("mpi_1", [mpirun, "-n", "1"] + MPIRUN_FLAGS + [binary] + run + ["--threads", "1"]),
        ("mpi_2", [mpirun, "-n", "2"] + MPIRUN_FLAGS + [binary] + run + ["--threads", "1"]),
        ("shards_2", [[binary, "montecarlo", scenario, "--samples", f"0:{samples // 2}", "--seed",
                       "1", "--quiet", "--threads", "1"],
                      [binary, "montecarlo", scenario, "--samples", f"{samples // 2}:{samples}",
                       "--seed", "1", "--quiet", "--threads", "1"]]),
    ]


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_once(command, out_dir):
    """(wall, CPU) seconds of one command, or of several started together (a list of commands);
    CPU is user + system of every process (the ranks included), less sensitive to the load."""
    commands = command if isinstance(command[0], list) else [command]
    cpu0 = children_cpu()
    start = time.perf_counter()
    procs = [subprocess.Popen(c + ["--out", f"{out_dir}_{k}"], cwd=REPO,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for k, c in enumerate(commands)]
    errors = [p.communicate()[1] for p in procs]
    wall = time.perf_counter() - start
    for c, p, e in zip(commands, procs, errors):
        if p.returncode != 0:
            sys.exit(f"{' '.join(c)}: exit status {p.returncode}\n{e}")
    return wall, children_cpu() - cpu0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default=os.path.join(REPO, "build/app/lincov-mc"))
    ap.add_argument("--scenario", default="scenarios/example_a.toml")
    ap.add_argument("--samples", type=int, default=24)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--mpirun", default="mpirun")
    ap.add_argument("--json", default="")
    a = ap.parse_args()
    if a.repeats < 1 or a.samples < 2:
        sys.exit("--repeats must be >= 1 and --samples >= 2")
    binary = os.path.abspath(a.bin)
    chosen = configs(binary, a.mpirun, a.scenario, a.samples)
    walls = {name: [] for name, _ in chosen}
    cpus = {name: [] for name, _ in chosen}
    load = []
    with tempfile.TemporaryDirectory(prefix="lincov_mc_mpi_bench_") as tmp:
        for rep in range(a.repeats):
            load.append(os.getloadavg()[0])
            k = rep % len(chosen)
            for name, command in chosen[k:] + chosen[:k]:
                out = os.path.join(tmp, f"{name}_{rep}")
                wall, cpu = run_once(command, out)
                walls[name].append(wall)
                cpus[name].append(cpu)
    med = {n: statistics.median(w) for n, w in walls.items()}
    print(f"{a.scenario}, N = {a.samples}, {a.repeats} repeats, load average (1 min) at the "
          f"repeats' starts: {min(load):.2f}-{max(load):.2f}")
    for name, command in chosen:
        w = walls[name]
        print(f"  {name:10s} median {med[name]:.3f} s [{min(w):.3f}-{max(w):.3f}], CPU "
              f"{statistics.median(cpus[name]):.3f} s")
    per_rep = lambda f: statistics.median(  # noqa: E731 (the median of per-repeat ratios)
        [f({n: walls[n][i] for n in walls}) for i in range(a.repeats)])
    results = {
        "ranks_1_to_2_fraction_of_ideal": med["mpi_1"] / (2 * med["mpi_2"]),
        "threads_1_to_2_fraction_of_ideal": med["threads_1"] / (2 * med["threads_2"]),
        "mpi_2_over_threads_2": med["mpi_2"] / med["threads_2"],
        "mpi_2_over_shards_2": med["mpi_2"] / med["shards_2"],
        "mpirun_launch_s": med["mpi_1"] - med["threads_1"],
        "cpu_mpi_2_over_threads_1": statistics.median(cpus["mpi_2"]) /
        statistics.median(cpus["threads_1"]),
        "per_repeat_ranks_fraction_of_ideal": per_rep(lambda t: t["mpi_1"] / (2 * t["mpi_2"])),
        "per_repeat_mpi_over_threads": per_rep(lambda t: t["mpi_2"] / t["threads_2"]),
    }
    print(f"1 -> 2 ranks:   {results['ranks_1_to_2_fraction_of_ideal']:.3f} of ideal "
          f"(median of per-repeat ratios {results['per_repeat_ranks_fraction_of_ideal']:.3f})")
    print(f"1 -> 2 threads: {results['threads_1_to_2_fraction_of_ideal']:.3f} of ideal")
    print(f"MPI vs threads: 2 ranks take {results['mpi_2_over_threads_2']:.3f}x the time of 2 "
          f"threads (median of per-repeat ratios {results['per_repeat_mpi_over_threads']:.3f})")
    print(f"MPI vs shards:  2 ranks take {results['mpi_2_over_shards_2']:.3f}x the time of two "
          f"plain processes")
    print(f"CPU:            2 ranks use {results['cpu_mpi_2_over_threads_1']:.3f}x the CPU time of "
          f"one thread (the work MPI adds, mpirun included)")
    print(f"mpirun launch:  {results['mpirun_launch_s']:+.3f} s (mpi_1 - threads_1)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"scenario": a.scenario, "samples": a.samples, "repeats": a.repeats,
                       "load": load, "walls": walls, "cpus": cpus, "results": results}, f,
                      indent=1)


if __name__ == "__main__":
    main()
