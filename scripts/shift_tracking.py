#!/usr/bin/env python3
"""Example A with another tracking time on the coelliptic before the transfer burn.

  shift_tracking.py SRC.toml T OUT.toml [--name NAME]

SRC is example_a.toml or a file of the same timeline (transfer burn at t_b, arrival t_b + 1200 s,
midcourse t_b + 900 s, end t_b + 1300 s). OUT has the transfer burn at t = T s after the start:
every time after the start moves by T − t_b (duration, the `end` key time, the transfer's burn
and arrival, the midcourse), and the initial downrange position moves back along the 1-km
coelliptic so that the chaser is still at x = −1300 m at the burn, x0 = −1300 − 1.5 n Δh T
(docs/defaults.md, "Example A geometry"). Nothing else changes. Printed: the moved values.
"""
import math
import re
import sys
import tomllib

MU = 3.986004418e14
A = 6378137.0 + 400e3


def main():
    args = sys.argv[1:]
    name = None
    if "--name" in args:
        i = args.index("--name")
        name = args[i + 1]
        del args[i:i + 2]
    if len(args) != 3:
        sys.exit(__doc__)
    src, T, out = args[0], float(args[1]), args[2]
    text = open(src).read()
    s = tomllib.loads(text)
    man = {m["name"]: m for m in s["maneuvers"]}
    tb = man["transfer"]["t_s"]
    if s["orbit"]["altitude_km"] != 400.0 or s["initial"]["position_lvlh_m"][2] != -1000.0:
        sys.exit("expected Example A's 400-km orbit and 1-km coelliptic")
    shift = T - tb
    n = math.sqrt(MU / A**3)
    xdot = 1.5 * n * 1000.0
    x0 = -1300.0 - xdot * T

    def sub(pattern, value, count=1):
        nonlocal text
        new, k = re.subn(pattern, lambda m: m.group(1) + (value if isinstance(value, str) else repr(value)), text, count=count,
                         flags=re.M)
        if k != count:
            sys.exit(f"{src}: pattern {pattern!r} found {k} times, expected {count}")
        text = new

    dur = s["timeline"]["duration_s"]
    sub(r"^(duration_s = )[-0-9.e+]+", dur + shift)
    # The `end` key time (t_s = duration), then the maneuvers' times, in file order.
    sub(r"(name = \"end\"\nt_s = )[-0-9.e+]+", dur + shift)
    sub(r"(name = \"transfer\"\nkind = \"cw_target\"\nt_s = )[-0-9.e+]+", T)
    sub(r"^(arrival_t_s = )[-0-9.e+]+", man["transfer"]["arrival_t_s"] + shift)
    sub(r"(name = \"midcourse\"\nkind = \"cw_midcourse\"\nt_s = )[-0-9.e+]+",
        man["midcourse"]["t_s"] + shift)
    sub(r"^(position_lvlh_m = \[)[-0-9.e+]+", x0)
    if name:
        sub(r"^(name = )\"[^\"]*\"", '"' + name + '"')
    check = tomllib.loads(text)
    assert check["timeline"]["duration_s"] == dur + shift
    open(out, "w").write(text)
    print(f"{out}: transfer at {T:g} s, arrival {T + 1200:g} s, duration {dur + shift:g} s, "
          f"x0 = {x0!r} m")


if __name__ == "__main__":
    main()
