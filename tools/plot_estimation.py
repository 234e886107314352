#!/usr/bin/python3
"""Plot a plant-mismatch run with and without parameter estimation.

    tools/plot_estimation.py WITH_DIR WITHOUT_DIR --out DIR [--prefix NAME]

WITH_DIR and WITHOUT_DIR are amc-experiment output folders of the same
scenario (config/scenarios/model_mismatch.toml), the second run with
--no-estimation. Writes NAME_estimation.png (default NAME: model_mismatch):
the ball's distance to the goal and the body's tilt in both runs, the
estimator's fits and the values in force against the plant's truth
(summary.json's estimation.parameters.*.plant).

Needs matplotlib: run with /usr/bin/python3 (Debian's python3-matplotlib).
"""
import argparse
import csv
import json
import os
import sys

import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2:
        return {name: np.array([]) for name in rows[0]} if rows else {}
    data = np.array([[float(v) for v in r] for r in rows[1:]])
    return {name: data[:, i] for i, name in enumerate(rows[0])}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("with_dir")
    ap.add_argument("without_dir")
    ap.add_argument("--out", required=True)
    ap.add_argument("--prefix", default="model_mismatch")
    a = ap.parse_args()
    for d in (a.with_dir, a.without_dir):
        if not os.path.exists(os.path.join(d, "state.csv")):
            sys.exit(f"plot_estimation: {d} has no state.csv (an amc-experiment output folder?)")
    summary = json.load(open(os.path.join(a.with_dir, "summary.json")))
    est = summary.get("estimation")
    if not est or not est.get("enabled"):
        sys.exit(f"plot_estimation: {a.with_dir}/summary.json has no estimation that ran")
    goal = summary["final_goal_m"]
    estimates = read_csv(os.path.join(a.with_dir, "estimates.csv"))

    fig, ax = plt.subplots(4, 1, figsize=(7.5, 8.5), sharex=True, constrained_layout=True)
    for d, label, colour in ((a.without_dir, "without estimation", "tab:orange"),
                             (a.with_dir, "with estimation", "tab:green")):
        s = read_csv(os.path.join(d, "state.csv"))
        t = s["stamp_ns"] * 1e-9
        dist = np.hypot(s["x_m"] - goal[0], s["y_m"] - goal[1])
        ax[0].plot(t, dist * 100, color=colour, label=label, lw=1)
        ax[1].plot(t, s["tilt_rad"], color=colour, label=label, lw=0.8)
    ax[0].set_ylabel("distance to goal (cm)")
    ax[0].legend(loc="upper left", fontsize=8)
    ax[0].set_yscale("symlog", linthresh=1)
    ax[1].set_ylabel("tilt (rad)")
    pushes = read_csv(os.path.join(a.with_dir, "pushes.csv"))
    for t_push in pushes.get("stamp_ns", np.array([])) * 1e-9:
        for x in ax:
            x.axvline(t_push, color="0.85", lw=0.6, zorder=0)

    t = estimates["stamp_ns"] * 1e-9
    p = est["parameters"]
    for name, colour in (("body_com_offset_x", "tab:blue"), ("body_com_offset_y", "tab:red")):
        ax[2].plot(t, estimates[name] * 1e3, ".", color=colour, ms=3, label=f"{name[-8:]} fit")
        ax[2].step(t, estimates[name + "_in_force"] * 1e3, where="post", color=colour, lw=1.2,
                   label=f"{name[-8:]} in force")
        ax[2].axhline(p[name]["plant"] * 1e3, color=colour, ls=":", lw=1)
    ax[2].set_ylabel("body CoM offset (mm)")
    ax[2].legend(loc="center right", fontsize=7, ncol=2)
    m = p["body_mass"]
    ax[3].errorbar(t, estimates["body_mass"], yerr=estimates["body_mass_std"], fmt=".", ms=3, color="tab:purple",
                   elinewidth=0.6, label="fit ± σ")
    ax[3].step(t, estimates["body_mass_in_force"], where="post", color="tab:purple", lw=1.2, label="in force")
    ax[3].axhline(m["plant"], color="tab:purple", ls=":", lw=1, label="plant")
    ax[3].set_ylim(m["plant"] * 0.8, m["plant"] * 1.2)
    ax[3].set_ylabel("body mass (kg)")
    ax[3].set_xlabel("time (s)")
    ax[3].legend(loc="upper right", fontsize=7, ncol=3)
    fig.suptitle(f"{summary['scenario']}: plant {os.path.basename(summary['plant_robot_file'])}, "
                 f"model {os.path.basename(summary['robot_file'])}", fontsize=10)
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, f"{a.prefix}_estimation.png")
    fig.savefig(path, dpi=110)
    print(path)


if __name__ == "__main__":
    main()
