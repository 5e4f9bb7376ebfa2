#!/usr/bin/python3
"""Hits and misses of LinCov's validity prediction against a Monte Carlo comparison
(docs/validity.md, docs/validation.md).

Usage: /usr/bin/python3 scripts/validity_table.py LABEL=DIR [LABEL=DIR ...]
Each DIR is a `compare --validity` output folder. Two rules are scored, row by row, against the
rows the Monte Carlo puts outside the family-wise band (comparison.json rows[].inside):

- the predicted σ ratio (rows[].predicted_outside): √((C + ΔC)_ii / C_ii) outside the row's
  family-wise interval, ΔC the covariance the second-order terms add as noises of their own
  variance at their events (LinCovResults::second_order);
- the cumulative index rule: the largest validity index at or before the row's time
  (rows[].validity_index) at or above the threshold lincov.json states.

Prints one Markdown row per folder: rows outside, then for each rule the hits (outside and
flagged), misses (outside, not flagged) and false alarms (inside but flagged), the largest
predicted ratio, the largest index of the run, and the error scale K at which every predicted
ratio would be inside the band (the second-order variance ratio scales as K², so
K_ok = K·√(((1 + h)² − 1) / ((r_max)² − 1)) with h the band's upper half-width; "—" when none
is outside).
"""
import json
import math
import sys


def main(args):
    print("| run | verdict | rows outside | predicted: hits / misses / false alarms | "
          "cumulative index ≥ threshold: hits / misses / false alarms | largest predicted ratio "
          "(row) | largest index (event) | K at which the prediction agrees |")
    print("|---|---|---|---|---|---|---|---|")
    for arg in args:
        label, folder = arg.rsplit("=", 1)
        c = json.load(open(folder + "/comparison.json"))
        lc = json.load(open(folder + "/lincov.json"))
        thr = lc["validity"]["threshold"]
        rows = [r for r in c["rows"] if r["excluded"] is None]
        outside = [r for r in rows if not r["inside"]]
        inside = [r for r in rows if r["inside"]]
        pred = lambda r: bool(r.get("predicted_outside"))
        cum = lambda r: (r.get("validity_index") or 0.0) >= thr
        worst = max(lc["validity"]["events"], key=lambda e: e["max_index"])
        top = max(rows, key=lambda r: r.get("predicted_ratio") or 0.0)
        hi = c["family_wise"]["interval"][1]
        k_ok = "—"
        r_max = top.get("predicted_ratio") or 1.0
        K = float(lc["provenance"]["settings"]["error_scale"])
        if r_max > hi:
            k_ok = f"{K * math.sqrt((hi * hi - 1.0) / (r_max * r_max - 1.0)):.3g}"
        verdict = "agree" if not outside else "disagree"
        print(f"| {label} | {verdict} | {len(outside)} of {len(rows)} | "
              f"{sum(map(pred, outside))} / {sum(not pred(r) for r in outside)} / "
              f"{sum(map(pred, inside))} | "
              f"{sum(map(cum, outside))} / {sum(not cum(r) for r in outside)} / "
              f"{sum(map(cum, inside))} | "
              f"{r_max:.4g} ({top['matrix']} {top['block']}[{top['component']}] at "
              f"{top['key_time']}) | "
              f"{worst['max_index']:.3g} ({worst['name']} at {worst['t_s']:g} s) | {k_ok} |")


if __name__ == "__main__":
    main(sys.argv[1:])
