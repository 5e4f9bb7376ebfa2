#!/usr/bin/env python3
"""Digests of every shipped scenario's LinCov and Monte Carlo statistics, as a user makes them.

For each scenarios/*.toml: `lincov-mc lincov S` and `lincov-mc montecarlo S --samples 4 --seed 1`
into a scratch folder; the digest is the SHA-256 of lincov.json / montecarlo.json with what
legitimately differs between runs left out (provenance, timing_s, threads), serialized with
sorted keys. JSON numbers round-trip (the writer prints the shortest repr that reads back to
the same double), so equal digests mean bit-identical statistics.

  statistics_digest.py EXE ROOT --check   compare with ROOT/tests/golden/statistics.json
  statistics_digest.py EXE ROOT --record  write it (after a change meant to move the numbers;
                                          say so, and why, in the commit)

Bit-identity holds between machines with the same libm and the same CPU features that libm
dispatches on (glibc picks FMA variants of exp, log, sin, cos at run time): the file records that
platform, and --check on another one skips (exit 77) instead of comparing.
"""
import hashlib
import json
import pathlib
import platform
import subprocess
import sys
import tempfile

VOLATILE = ("provenance", "timing_s", "threads")
MC_ARGS = ["--samples", "4", "--seed", "1", "--threads", "2"]


def platform_signature():
    flags = set()
    for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("flags"):
            flags = set(line.split(":", 1)[1].split())
            break
    return {"machine": platform.machine(), "libc": "-".join(platform.libc_ver()),
            "cpu_features": sorted(flags & {"fma", "avx2", "avx512f", "sse4_2"})}


def digest(path):
    data = json.loads(path.read_text())
    for key in VOLATILE:
        data.pop(key, None)
    text = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def run(exe, args):
    done = subprocess.run([exe, *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                          text=True)
    if done.returncode != 0:
        sys.exit(f"{' '.join(args)}: exit {done.returncode}: {done.stderr.strip()}")


def digests(exe, root):
    out = {}
    with tempfile.TemporaryDirectory() as scratch:
        for scenario in sorted((root / "scenarios").glob("*.toml")):
            name = scenario.name
            lc = pathlib.Path(scratch) / (scenario.stem + "_lc")
            mc = pathlib.Path(scratch) / (scenario.stem + "_mc")
            run(exe, ["lincov", str(scenario), "--out", str(lc)])
            run(exe, ["montecarlo", str(scenario), *MC_ARGS, "--out", str(mc)])
            out[name] = {"lincov.json": digest(lc / "lincov.json"),
                         "montecarlo.json": digest(mc / "montecarlo.json")}
    return out


def main():
    if len(sys.argv) != 4 or sys.argv[3] not in ("--check", "--record"):
        sys.exit(__doc__)
    exe, root = sys.argv[1], pathlib.Path(sys.argv[2])
    golden = root / "tests" / "golden" / "statistics.json"
    here = platform_signature()
    if sys.argv[3] == "--check":
        recorded_platform = json.loads(golden.read_text()).get("platform")
        if recorded_platform != here:
            print(f"statistics_digest: recorded on {recorded_platform}, this is {here}: skipped")
            return 77
    now = digests(exe, root)
    if sys.argv[3] == "--record":
        golden.write_text(json.dumps({"platform": here, "scenarios": now}, indent=2,
                                     sort_keys=True) + "\n")
        print(f"recorded {golden}")
        return 0
    recorded = json.loads(golden.read_text())["scenarios"]
    differ = [f"{s} {f}" for s in sorted(set(now) | set(recorded))
              for f in ("lincov.json", "montecarlo.json")
              if now.get(s, {}).get(f) != recorded.get(s, {}).get(f)]
    for d in differ:
        print(f"statistics changed: {d} (recorded in {golden})")
    print(f"statistics_digest: {len(now)} scenarios, {len(differ)} output(s) changed")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
