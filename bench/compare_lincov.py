#!/usr/bin/env python3
"""Largest relative change between two lincov.json files (lincov-mc lincov --out DIR).

Compares every standard deviation the file holds: the `sigma` of every statistic entry (D_true,
D_nav, P_true, P_hat and report_*) and of its blocks at every key time, and of every maneuver's
commanded and applied Δv (docs/outputs.md, "Statistics"). Relative change |a - b| / max(|a|, |b|); pairs that are both zero are skipped.
Prints the worst change per kind and overall, with where it is.

Usage: bench/compare_lincov.py A/lincov.json B/lincov.json [--bound 1e-6]
Exit status 1 if the overall change exceeds --bound.
"""
import json
import sys


def sigmas(doc):
    """Yields (where, kind, value) for every sigma in a lincov.json document."""
    def walk(obj, path):
        if isinstance(obj, dict):
            for key, val in obj.items():
                if key == "sigma":
                    kind = path.rsplit("/", 1)[-1]  # the statistic, block or Δv it belongs to
                    for i, x in enumerate(val):
                        yield f"{path}/{key}[{i}]", kind, x
                else:
                    yield from walk(val, f"{path}/{key}")
        elif isinstance(obj, list) and obj and isinstance(obj[0], dict):
            for i, val in enumerate(obj):
                yield from walk(val, f"{path}[{val.get('name', i)}]")
    yield from walk(doc["key_times"], "key_times")
    yield from walk(doc["maneuvers"], "maneuvers")


def main(argv):
    bound = 1e-6
    args = list(argv[1:])
    if "--bound" in args:
        i = args.index("--bound")
        bound = float(args[i + 1])
        del args[i:i + 2]
    if len(args) != 2:
        sys.stderr.write(__doc__)
        return 2
    a, b = (json.load(open(p)) for p in args)
    sa, sb = list(sigmas(a)), list(sigmas(b))
    if [w for w, _, _ in sa] != [w for w, _, _ in sb]:
        sys.stderr.write("compare_lincov: the two files do not hold the same sigmas\n")
        return 2
    worst = {}
    for (where, kind, x), (_, _, y) in zip(sa, sb):
        scale = max(abs(x), abs(y))
        if scale == 0.0:
            continue
        rel = abs(x - y) / scale
        if rel >= worst.get(kind, (-1.0, ""))[0]:
            worst[kind] = (rel, where)
    overall = max(worst.values())
    for kind, (rel, where) in sorted(worst.items()):
        print(f"{kind:>22}: max relative change {rel:.3e} at {where}")
    print(f"{'overall':>22}: max relative change {overall[0]:.3e} over {len(sa)} sigmas "
          f"(bound {bound:g})")
    return 0 if overall[0] <= bound else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
