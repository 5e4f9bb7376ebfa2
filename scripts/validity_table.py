#!/usr/bin/python3
"""Hits and misses of LinCov's validity index against a Monte Carlo comparison (docs/validity.md).

Usage: /usr/bin/python3 scripts/validity_table.py LABEL=DIR [LABEL=DIR ...]
Each DIR is a `compare --validity` output folder. A compared row is *flagged* when the largest
validity index at or before its time (comparison.json rows[].validity_index) is at or above the
threshold lincov.json states. Prints one Markdown row per folder: rows outside the family-wise
band, how many of those were flagged (hits) and not (misses), rows inside that were flagged, and
the largest index of the run.
"""
import json
import sys


def main(args):
    print("| run | verdict | rows outside | flagged (hits) | not flagged (misses) | "
          "rows inside | inside but flagged | largest index (event) |")
    print("|---|---|---|---|---|---|---|---|")
    for arg in args:
        label, folder = arg.rsplit("=", 1)
        c = json.load(open(folder + "/comparison.json"))
        lc = json.load(open(folder + "/lincov.json"))
        thr = lc["validity"]["threshold"]
        rows = [r for r in c["rows"] if r["excluded"] is None]
        outside = [r for r in rows if not r["inside"]]
        inside = [r for r in rows if r["inside"]]
        flagged = lambda r: (r.get("validity_index") or 0.0) >= thr
        worst = max(lc["validity"]["events"], key=lambda e: e["max_index"])
        verdict = "agree" if not outside else "disagree"
        print(f"| {label} | {verdict} | {len(outside)} of {len(rows)} | "
              f"{sum(map(flagged, outside))} | {sum(not flagged(r) for r in outside)} | "
              f"{len(inside)} | {sum(map(flagged, inside))} | "
              f"{worst['max_index']:.3g} ({worst['name']} at {worst['t_s']:g} s) |")


if __name__ == "__main__":
    main(sys.argv[1:])
