#!/usr/bin/env python3
"""Fig. 7 of Geller 2006 (chaser attitude uncertainty over Example A, the jump at the end) from
LinCov, on key times dense near the arrival (docs/results.md, "Fig. 7").

  PYTHONPATH=build/python /usr/bin/python3 scripts/fig7_attitude.py SCENARIO.toml --out FIG.png

The chaser's attitude is a block of the navigation layout (`chaser.q`), not of the report layout
that the output grid (`timeline.output_interval_s`) carries, so its history is read at key
times: the scenario is copied with extra `[[timeline.key_times]]` every 50 s up to 300 s before
the arrival, every 2 s to 40 s before it, every 0.5 s to 20 s after it and every 5 s to the end.
Three LinCovs of that copy: as written; gyro scale factor and misalignment 0; and those two
×3. Plotted: P_true and P̂ of chaser.q, 3σ per axis and RSS [mrad], and the nominal angular rate
of a camera kept on the object, |r × v| / |r|² in LVLH plus the orbit rate (CW transfer from
the reference burn point; 5.2 deg/s at the 10-m arrival): the whole run, the last 200 s and
the minute around the arrival. Also written: FIG with .csv for .png.
"""
import csv
import math
import pathlib
import sys
import tempfile
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import lincov_mc  # noqa: E402


def dense_key_times(t_end, t_arr):
    ts = set()
    ts.update(np.arange(0.0, t_arr - 300.0, 50.0))
    ts.update(np.arange(t_arr - 300.0, t_arr - 40.0, 2.0))
    ts.update(np.arange(t_arr - 40.0, t_arr + 20.0, 0.5))
    ts.update(np.arange(t_arr + 20.0, t_end + 1e-9, 5.0))
    return sorted(t for t in ts if 0.0 < t <= t_end)


def with_key_times(src, dst):
    text = pathlib.Path(src).read_text()
    s = tomllib.loads(text)
    man = {m["name"]: m for m in s["maneuvers"]}
    t_arr = man["transfer"]["arrival_t_s"]
    t_end = s["timeline"]["duration_s"]
    extra = "".join(f'\n[[timeline.key_times]]\nname = "k{t:.1f}"\nt_s = {t!r}\n'
                    for t in dense_key_times(t_end, t_arr))
    # Insert after the last [[timeline.key_times]] entry (before [simulation]).
    i = text.index("\n[simulation]")
    pathlib.Path(dst).write_text(text[:i] + extra + text[i:])
    return s, t_arr


def cw_los_rate(s, t_burn, t_arr, ts):
    """Angular rate of a line of sight kept on the object along the nominal CW transfer."""
    n = math.sqrt(s["environment"]["mu_m3_per_s2"] /
                  (s["environment"]["earth_radius_m"] + 1e3 * s["orbit"]["altitude_km"])**3)

    def stm(t):
        c, si = math.cos(n * t), math.sin(n * t)
        # state (x, y, z, vx, vy, vz), x downrange, z altitude: ẍ = −2n ż, z̈ = 2n ẋ + 3n² z
        # (the Hill form with x_H = z, y_H = x).
        return np.array([
            [1, 0, 6 * (si - n * t), (4 * si - 3 * n * t) / n, 0, 2 * (c - 1) / n],
            [0, c, 0, 0, si / n, 0],
            [0, 0, 4 - 3 * c, 2 * (1 - c) / n, 0, si / n],
            [0, 0, -6 * n * (1 - c), 4 * c - 3, 0, -2 * si],
            [0, -n * si, 0, 0, c, 0],
            [0, 0, 3 * n * si, 2 * si, 0, c]])
    r0 = np.array([-1300.0, 0.0, -1000.0])
    aim = np.array(next(m for m in s["maneuvers"] if m["name"] == "transfer")["aim_lvlh_m"])
    P = stm(t_arr - t_burn)
    v0 = np.linalg.solve(P[:3, 3:], aim - P[:3, :3] @ r0)
    out = []
    for t in ts:
        if t < t_burn or t > t_arr:
            out.append(n)
            continue
        x = stm(t - t_burn) @ np.concatenate([r0, v0])
        r, v = x[:3], x[3:]
        out.append(np.linalg.norm(np.cross(r, v)) / (r @ r) + n)
    return np.array(out)


def main():
    args = sys.argv[1:]
    if len(args) != 3 or args[1] != "--out":
        sys.exit(__doc__)
    src, out = args[0], pathlib.Path(args[2])
    with tempfile.TemporaryDirectory() as tmp:
        dense = pathlib.Path(tmp) / "dense.toml"
        s, t_arr = with_key_times(src, dense)
        t_burn = next(m for m in s["maneuvers"] if m["name"] == "transfer")["t_s"]
        g = s["sensors"]["gyro"]
        cases = [("as written", {}),
                 ("gyro scale factor and misalignment 0",
                  {"sensors.gyro.scale_factor_sigma3_ppm": 0.0,
                   "sensors.gyro.misalignment_sigma3_mrad": 0.0}),
                 ("gyro scale factor and misalignment ×3",
                  {"sensors.gyro.scale_factor_sigma3_ppm": 3 * g["scale_factor_sigma3_ppm"],
                   "sensors.gyro.misalignment_sigma3_mrad": 3 * g["misalignment_sigma3_mrad"]})]
        runs = []
        for label, ov in cases:
            lc = lincov_mc.lincov(lincov_mc.load(str(dense), overrides=ov or None))
            ts = np.array(lc.key_time_t_s)
            pt = np.array([3e3 * lc.sigma("P_true", k, "chaser.q") for k in lc.key_times])
            ph = np.array([3e3 * lc.sigma("P_hat", k, "chaser.q") for k in lc.key_times])
            runs.append((label, ts, pt, ph))
            print(f"{label}: LinCov {lc.timing_s:.1f} s, {len(ts)} key times")
    ts = runs[0][1]
    rate = cw_los_rate(s, t_burn, t_arr, ts)
    fig, axes = plt.subplots(1, 3, figsize=(18, 5), constrained_layout=True)
    windows = [(0.0, ts[-1]), (t_arr - 200.0, ts[-1]), (t_arr - 30.0, t_arr + 30.0)]
    for ax, window in zip(axes, windows):
        sel = (ts >= window[0]) & (ts <= window[1])
        label, _, pt, ph = runs[0]
        for a, c in zip(range(3), ["C0", "C1", "C2"]):
            ax.plot(ts[sel], pt[sel, a], c, lw=1.2, label=f"P_true chaser.q[{a}]")
        ax.plot(ts[sel], np.linalg.norm(pt[sel], axis=1), "k", lw=1.8, label="P_true RSS")
        ax.plot(ts[sel], np.linalg.norm(ph[sel], axis=1), "k:", lw=1.5, label="P̂ RSS")
        for (lab, _, p2, _), st in zip(runs[1:], ["--", "-."]):
            ax.plot(ts[sel], np.linalg.norm(p2[sel], axis=1), color="gray", ls=st, lw=1.5,
                    label=f"P_true RSS, {lab}")
        ax.axvline(t_arr, color="k", lw=0.6)
        ax.set_xlabel("t [s]  (transfer burn %g s, arrival %g s)" % (t_burn, t_arr))
        ax.set_ylabel("chaser attitude 3σ [mrad]")
        if window[0] == 0.0:
            ax.set_yscale("log")
            ax.set_title("Chaser attitude navigation error, whole run")
            ax.legend(fontsize=7, loc="upper right")
        else:
            ax.set_title("From %g s before the arrival to %g s after it"
                         % (t_arr - window[0], window[1] - t_arr))
            ax2 = ax.twinx()
            ax2.plot(ts[sel], np.degrees(rate[sel]), "r", lw=1, alpha=0.6)
            ax2.set_ylabel("nominal pointing rate [deg/s] (red)", color="r")
        if window == windows[1]:
            ax.legend(fontsize=7, loc="lower left")
    fig.savefig(out, dpi=72)
    with open(out.with_suffix(".csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t_s", "rate_deg_s"] + [f"{lab}: {m} {c}" for lab, *_ in runs
                                            for m in ("P_true", "P_hat")
                                            for c in ("x", "y", "z", "rss")])
        for i, t in enumerate(ts):
            row = [t, math.degrees(rate[i])]
            for _, _, pt, ph in runs:
                for p in (pt, ph):
                    row += list(p[i]) + [float(np.linalg.norm(p[i]))]
            w.writerow([f"{v:.5g}" for v in row])
    print(f"wrote {out} and {out.with_suffix('.csv')}")


if __name__ == "__main__":
    main()
