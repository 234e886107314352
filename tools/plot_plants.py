#!/usr/bin/python3
"""The same scenarios on two plants, side by side: for each pair of
amc-experiment run folders (the robot's model as the plant, then MuJoCo), the
body tilt and the distance from the goal over time on both, and what MuJoCo's
run differs by. One figure, a row per scenario.

  /usr/bin/python3 tools/plot_plants.py --out docs/mujoco_vs_model.png \\
      experiment1 build/experiments/experiment1 build/experiments/experiment1_mujoco \\
      push_recovery build/experiments/push_recovery build/experiments/push_recovery_mujoco

Needs matplotlib: run with /usr/bin/python3 (Debian's python3-matplotlib).
"""
import argparse
import csv
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def series(run):
    """Time (s from the first sample), tilt (rad) and distance from the goal (m) of a run folder."""
    with open(os.path.join(run, "state.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    goals = {}
    settings = os.path.join(run, "mpc_settings.csv")
    if os.path.exists(settings):
        with open(settings, newline="") as f:
            goals = [(int(r["received_ns"]), float(r["goal_x_m"]), float(r.get("goal_y_m", 0.0) or 0.0))
                     for r in csv.DictReader(f)]
    t0 = int(rows[0]["stamp_ns"])
    t, tilt, dist = [], [], []
    g, gx, gy = 0, 0.0, 0.0
    for r in rows:
        stamp = int(r["stamp_ns"])
        while goals and g < len(goals) and goals[g][0] <= stamp:
            gx, gy = goals[g][1], goals[g][2]
            g += 1
        t.append((stamp - t0) * 1e-9)
        tilt.append(float(r["tilt_rad"]))
        dist.append(math.hypot(float(r["x_m"]) - gx, float(r.get("y_m", 0.0) or 0.0) - gy))
    return t, tilt, dist


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True, help="the figure (PNG)")
    p.add_argument("runs", nargs="+", help="NAME MODEL_RUN MUJOCO_RUN, repeated")
    a = p.parse_args()
    if len(a.runs) % 3:
        sys.exit("plot_plants: give NAME MODEL_RUN MUJOCO_RUN triples")
    triples = [a.runs[i:i + 3] for i in range(0, len(a.runs), 3)]
    fig, axes = plt.subplots(len(triples), 3, figsize=(13, 2.8 * len(triples)), squeeze=False)
    for row, (name, model_run, mujoco_run) in zip(axes, triples):
        tm, tilt_m, dist_m = series(model_run)
        tj, tilt_j, dist_j = series(mujoco_run)
        n = min(len(tm), len(tj))
        row[0].plot(tm, tilt_m, color="tab:blue", lw=1.2, label="AMC's model")
        row[0].plot(tj, tilt_j, color="tab:red", lw=0.8, ls="--", label="MuJoCo")
        row[0].set_ylabel("tilt (rad)")
        row[0].set_title(name + ": body tilt", fontsize=10)
        row[1].plot(tm, dist_m, color="tab:blue", lw=1.2, label="AMC's model")
        row[1].plot(tj, dist_j, color="tab:red", lw=0.8, ls="--", label="MuJoCo")
        row[1].set_ylabel("from the goal (m)")
        row[1].set_title(name + ": distance from the goal", fontsize=10)
        row[2].plot(tm[:n], [1e3 * (tilt_j[i] - tilt_m[i]) for i in range(n)], color="k", lw=0.8)
        row[2].set_ylabel("MuJoCo - model (mrad)")
        row[2].set_title(name + ": tilt difference", fontsize=10)
        for ax in row:
            ax.grid(alpha=0.3)
            ax.set_xlabel("time (s)")
        row[0].legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
