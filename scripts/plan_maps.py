#!/usr/bin/env python3
"""Heat maps of plan sweeps of Example A: the selected option, the T−5 arrival 3σ altitude and
the midcourse 3σ Δv of T−5 and T−2, per cell (docs/results.md, "Example A: the inputs the paper
leaves open").

  plan_maps.py SWEEP_DIR --out FIG.png [--x-label L] [--y-label L] [--title T] [--x-ticks A,B,…]
      a 2-D plan sweep (`lincov-mc sweep S --plan --set X=… --set Y=…`): first axis across
  plan_maps.py --stack Y_LABEL V1=DIR1 V2=DIR2 … --out FIG.png [--x-label L] [--title T]
      1-D plan sweeps of the same axis, one per value Vi of a second input that no single key
      holds (the tracking time: scripts/shift_tracking.py): Vi up

Each cell's figures come from the point's plan.json (sweep/<i>/plan.json): `selected`, and per
option `arrival_sigma3_m.altitude` and `midcourse_dv_sigma3_m_s`. The black line is where the
T−5 altitude equals the plan's requirement (linear between the cell centres). Also written:
FIG with .csv for .png, one row per cell. --x-ticks relabels the first axis's values (e.g. the
disturbance's m/rev as its PSD).
"""
import csv
import json
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SHORT = {"none": "none", "T-2 min": "T−2", "T-5 min": "T−5", "T-10 min": "T−10", None: "—"}


def cell(plan_path):
    p = json.loads(pathlib.Path(plan_path).read_text())
    opt = {o["name"]: o for o in p["options"]}
    return {
        "selected": SHORT.get(p["selected"], p["selected"]),
        "requirement_m": p["requirement"]["arrival_position_sigma3_m"],
        "t5_altitude_m": opt["T-5 min"]["arrival_sigma3_m"]["altitude"],
        "t5_max_axis_m": max(opt["T-5 min"]["arrival_sigma3_m"].values()),
        "t2_altitude_m": opt["T-2 min"]["arrival_sigma3_m"]["altitude"],
        "t10_altitude_m": opt["T-10 min"]["arrival_sigma3_m"]["altitude"],
        "t5_dv_cm_s": 100 * opt["T-5 min"]["midcourse_dv_sigma3_m_s"],
        "t2_dv_cm_s": 100 * opt["T-2 min"]["midcourse_dv_sigma3_m_s"],
        "t10_dv_cm_s": 100 * opt["T-10 min"]["midcourse_dv_sigma3_m_s"],
    }


def sweep_points(d):
    d = pathlib.Path(d)
    s = json.loads((d / "sweep.json").read_text())
    return s, [(pt["index"], cell(d / pt["dir"] / "plan.json")) for pt in s["points"]]


def axis_of(s, k):
    a = s["axes"][k]
    return a["key"], a["values"]


def main():
    args = sys.argv[1:]
    opts = {}
    for flag in ("--out", "--x-label", "--y-label", "--title", "--x-ticks"):
        if flag in args:
            i = args.index(flag)
            opts[flag] = args[i + 1]
            del args[i:i + 2]
    if "--out" not in opts or not args:
        sys.exit(__doc__)
    if args[0] == "--stack":
        ylabel, rows = args[1], args[2:]
        yv, grid = [], []
        for r in rows:
            v, d = r.split("=", 1)
            s, pts = sweep_points(d)
            xkey, xv = axis_of(s, 0)
            yv.append(float(v))
            grid.append([c for _, c in sorted(pts, key=lambda t: t[0][0])])
        cells = [[grid[j][i] for j in range(len(yv))] for i in range(len(xv))]
    else:
        s, pts = sweep_points(args[0])
        xkey, xv = axis_of(s, 0)
        ykey, yv = axis_of(s, 1)
        ylabel = opts.get("--y-label", ykey)
        cells = [[None] * len(yv) for _ in xv]
        for idx, c in pts:
            cells[idx[0]][idx[1]] = c
    xlabel = opts.get("--x-label", xkey)
    nx, ny = len(xv), len(yv)

    def field(name):
        return np.array([[cells[i][j][name] for i in range(nx)] for j in range(ny)])

    req = cells[0][0]["requirement_m"]
    panels = [("t5_altitude_m", "T−5 arrival altitude 3σ [m]; cell text: selected option", True),
              ("t5_dv_cm_s", "T−5 midcourse Δv 3σ [cm/s] (paper 6)", False),
              ("t2_dv_cm_s", "T−2 midcourse Δv 3σ [cm/s] (paper 15)", False)]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), constrained_layout=True)
    for ax, (name, title, sel) in zip(axes, panels):
        f = field(name)
        m = ax.pcolormesh(np.arange(nx + 1) - 0.5, np.arange(ny + 1) - 0.5, f, cmap="viridis",
                          shading="flat")
        fig.colorbar(m, ax=ax, shrink=0.9)
        for i in range(nx):
            for j in range(ny):
                c = cells[i][j]
                txt = f"{c['selected']}\n{f[j, i]:.2f}" if sel else f"{f[j, i]:.1f}"
                lum = (f[j, i] - np.nanmin(f)) / max(np.nanmax(f) - np.nanmin(f), 1e-30)
                ax.text(i, j, txt, ha="center", va="center", fontsize=8,
                        color="black" if lum > 0.55 else "white")
        if sel and nx > 1 and ny > 1:
            ax.contour(np.arange(nx), np.arange(ny), field("t5_altitude_m"), levels=[req],
                       colors="black", linewidths=2.5)
        xt = opts["--x-ticks"].split(",") if "--x-ticks" in opts else [f"{v:g}" for v in xv]
        ax.set_xticks(range(nx), xt, rotation=30)
        ax.set_yticks(range(ny), [f"{v:g}" for v in yv])
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=10)
    if "--title" in opts:
        fig.suptitle(opts["--title"] + f" (black: T−5 altitude = {req:g} m)", fontsize=11)
    out = pathlib.Path(opts["--out"])
    fig.savefig(out, dpi=72)
    with open(out.with_suffix(".csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        keys = list(cells[0][0].keys())
        w.writerow(["x", "y", *keys])
        for i in range(nx):
            for j in range(ny):
                w.writerow([xv[i], yv[j], *[cells[i][j][k] for k in keys]])
    print(f"wrote {out} and {out.with_suffix('.csv')}")


if __name__ == "__main__":
    main()
