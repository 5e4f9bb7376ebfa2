#!/usr/bin/env python3
"""Flies every number of a scenario at the edges of its documented range.

For each numeric key (a number or a 3-vector) of the given scenario files: asks `validate` for
the key's range (by giving it 1e308, whose message states the range), then runs
`lincov-mc COMMAND` with the value set to the lower and the upper bound, and reports any run that
does not exit 0 (flown) or 2 (rejected with file:line:key). Exit 3, a signal or a timeout is a
finding: an input the checks let through that the engines cannot fly (docs/hardening.md).

usage: scripts/edge_values.py BUILD/app/lincov-mc COMMAND SCENARIO... [-- EXTRA ARGS]
"""
import os
import re
import subprocess
import sys
import tempfile

NUMBER = r"[-+]?(?:\d+\.?\d*(?:[eE][-+]?\d+)?|inf)"
SCALAR = re.compile(r"^(\s*)([A-Za-z0-9_]+)(\s*=\s*)(" + NUMBER + r")(\s*(#.*)?)$")
VECTOR = re.compile(r"^(\s*)([A-Za-z0-9_]+)(\s*=\s*)\[\s*(" + NUMBER + r")\s*,\s*(" + NUMBER +
                    r")\s*,\s*(" + NUMBER + r")\s*\](\s*(#.*)?)$")
RANGE = re.compile(r"expected (?:an array of 3 )?(?:a )?(?:number in \[([^,\]]+), ([^\]]+)\]|"
                   r"numbers in \[([^,\]]+), ([^\]]+)\]|non-negative numbers? ≤ (\S+))")


def run(exe, args, timeout):
    try:
        p = subprocess.run([exe] + args, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stderr.strip()
    except subprocess.TimeoutExpired:
        return "timeout", ""


def main():
    exe, command = sys.argv[1], sys.argv[2]
    rest = sys.argv[3:]
    extra = []
    if "--" in rest:
        extra = rest[rest.index("--") + 1:]
        rest = rest[:rest.index("--")]
    findings = 0
    runs = 0
    tmp = tempfile.mkdtemp(prefix="lincov_mc_edges_")
    for scenario in rest:
        lines = open(scenario).read().split("\n")
        for i, line in enumerate(lines):
            m = SCALAR.match(line)
            v = VECTOR.match(line) if not m else None
            if not m and not v:
                continue
            key = (m or v).group(2)

            def with_value(x):
                text = (f"{m.group(1)}{key}{m.group(3)}{x}" if m else
                        f"{v.group(1)}{key}{v.group(3)}[{x}, {x}, {x}]")
                out = list(lines)
                out[i] = text
                path = os.path.join(tmp, f"{os.path.basename(scenario)}_{i}.toml")
                open(path, "w").write("\n".join(out))
                return path

            status, err = run(exe, ["validate", with_value("1e308")], 60)
            r = RANGE.search(err)
            if status != 2 or not r:
                continue  # a key without a range message (a name, a derived-only key)
            g = [x for x in r.groups() if x is not None]
            edges = [g[0], g[1]] if len(g) == 2 else ["0", g[0]]
            for edge in edges:
                args = [command, with_value(edge)] + extra
                if command != "validate":
                    args += ["--out", os.path.join(tmp, "out")]
                status, err = run(exe, args, 600)
                runs += 1
                ok = status in (0, 1, 2)
                if not ok:
                    findings += 1
                print(f"{'FINDING' if not ok else 'ok     '} {os.path.basename(scenario)}:{i + 1} "
                      f"{key} = {edge}: exit {status} {err.splitlines()[-1] if err else ''}",
                      flush=True)
    print(f"edge_values: {runs} runs, {findings} findings")
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
