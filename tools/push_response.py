#!/usr/bin/python3
"""How a run answered each push: one line per push with the largest tilt until
the next push, how long the ball took to come back within 5 cm of the goal
for good (until the next push), and the largest distance from the goal from
3 s after that on (how well it holds the goal once back).

Reads a folder of CSV files, either amc-experiment's (state.csv, pushes.csv,
mpc_settings.csv) or `amc-monitor summary --csv`'s (state.csv,
mpc_settings.csv). Without pushes.csv the pushes are found as jumps of the
ball position (--jump, for the 'place' pushes of experiment1.toml), or
given as scenario times with --at (the first sample is scenario time 0).

  /usr/bin/python3 tools/push_response.py build/experiments/experiment1
  /usr/bin/python3 tools/push_response.py /tmp/demo_csv --jump 0.2
"""
import argparse
import csv
import math
import os
import sys


def read(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("dir", help="folder with state.csv (and pushes.csv, mpc_settings.csv)")
    p.add_argument("--jump", type=float, default=0.2,
                   help="without pushes.csv: a ball move larger than this (m) between samples is a push")
    p.add_argument("--at", type=float, nargs="*", help="push times (s of scenario time) instead")
    p.add_argument("--within", type=float, default=0.05, help="settled: this close to the goal (m)")
    p.add_argument("--then", type=float, default=3.0,
                   help="held_m: the largest distance from this long after settling to the next push (s)")
    a = p.parse_args()

    state = read(os.path.join(a.dir, "state.csv"))
    if not state:
        sys.exit(f"{a.dir}: no state.csv rows")
    t0 = state[0]["stamp_ns"]
    t = [(r["stamp_ns"] - t0) * 1e-9 for r in state]
    settings = read(os.path.join(a.dir, "mpc_settings.csv"))
    time_key = "received_ns"

    def goal(ts):  # the newest goal published by ts (the start one before any)
        g = (settings[0]["goal_x_m"], settings[0]["goal_y_m"]) if settings else (0.0, 0.0)
        for s in settings:
            if (s[time_key] - t0) * 1e-9 > ts:
                break
            g = (s["goal_x_m"], s["goal_y_m"])
        return g

    if a.at:
        pushes = list(a.at)
    elif os.path.exists(os.path.join(a.dir, "pushes.csv")):
        pushes = [(r["stamp_ns"] - t0) * 1e-9 for r in read(os.path.join(a.dir, "pushes.csv"))]
    else:
        pushes = [t[i] for i in range(1, len(state))
                  if math.hypot(state[i]["x_m"] - state[i - 1]["x_m"],
                                state[i]["y_m"] - state[i - 1]["y_m"]) > a.jump]
    if not pushes:
        sys.exit(f"{a.dir}: no pushes found")

    print("push_s  distance_m  max_tilt_rad  settled_after_s  held_m")
    ends = pushes[1:] + [t[-1] + 1e-9]
    for start, end in zip(pushes, ends):
        idx = [i for i in range(len(t)) if start <= t[i] < end]
        if not idx:
            continue
        gx, gy = goal(t[idx[-1]])
        dist = [math.hypot(state[i]["x_m"] - gx, state[i]["y_m"] - gy) for i in idx]
        tilt = max(state[i]["tilt_rad"] for i in idx)
        far = [k for k, d in enumerate(dist) if d > a.within]
        held = "-"
        if far and far[-1] == len(idx) - 1:
            settled = "never"
        else:
            settled_at = start if not far else t[idx[far[-1] + 1]]
            settled = f"{settled_at - start:.2f}"
            after = [d for k, d in enumerate(dist) if t[idx[k]] >= settled_at + a.then]
            if after:
                held = f"{max(after):.4f}"
        print(f"{start:6.2f}  {max(dist):10.3f}  {tilt:12.3f}  {settled:>15}  {held:>6}")


if __name__ == "__main__":
    main()
