#!/usr/bin/python3
"""Plot one ballbot MPC experiment run (or a sweep of runs) written as CSV files.

A run folder (has state.csv) gives path.png, horizon.png, gains.png and
timeline.png (Figs. 3-5 of Neunert et al., plus a state/input timeline).
A sweep folder (has comparison.csv) gives comparison.png. --bench adds
runtime_shares.png (Fig. 6) from a runtime benchmark JSON file.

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
from matplotlib.collections import LineCollection
from matplotlib.colors import LinearSegmentedColormap
from matplotlib.lines import Line2D

FALL_TILT = 0.8  # rad, the simulator stops a run above this tilt
MODE_NAMES = ["MPC", "LQR", "hold"]
PUSH_NAMES = {0: "rate push", 1: "force push", 2: "place"}
CONTROLLERS = {  # sweep name -> (legend label, colour, marker)
    "plain_lqr": ("plain LQR", "tab:orange", "s"),
    "lqr": ("clipped LQR (RT-loop fallback)", "tab:blue", "^"),
    "mpc": ("MPC, adaptive horizon", "tab:green", "o"),
}
# Plain blue->red (through purple): a white midpoint (coolwarm) vanishes on white.
BLUE_RED = LinearSegmentedColormap.from_list("blue_red", ["#1f3cff", "#ff1f1f"])


def read_csv(path):
    """Columns of a CSV file as float arrays; header-only or missing files give 0 rows."""
    if not os.path.exists(path):
        return {}
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    header = [h.strip() for h in rows[0]]
    body = [r for r in rows[1:] if len(r) == len(header)]
    data = np.array([[float(v) for v in r] for r in body], dtype=float).reshape(-1, len(header))
    return {name: data[:, i] for i, name in enumerate(header)}


def nrows(table):
    return len(next(iter(table.values()))) if table else 0


def seconds(table, key="stamp_ns"):
    return table[key] * 1e-9


def goal_at(settings, t):
    """Goal (x, y) in force at times t: each settings row holds until the next one."""
    if nrows(settings) == 0:
        return np.zeros_like(t), np.zeros_like(t)
    ts = seconds(settings, "received_ns")
    i = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, len(ts) - 1)
    return settings["goal_x_m"][i], settings["goal_y_m"][i]


def mark_pushes(axes, pushes, window, label_axis=None):
    """Dotted vertical line at every push inside the window, named on label_axis."""
    if nrows(pushes) == 0:
        return
    for t, kind in zip(seconds(pushes), pushes["kind"]):
        if not window[0] <= t <= window[1]:
            continue
        for ax in axes:
            ax.axvline(t, color="0.4", linestyle=":", linewidth=1)
        if label_axis is not None:
            label_axis.annotate(PUSH_NAMES.get(int(kind), "push"), (t, 1), xycoords=("data", "axes fraction"),
                                xytext=(2, -2), textcoords="offset points", va="top", fontsize="x-small",
                                color="0.3")


def plot_path(run, window, title):
    state, paths, settings, pushes = run["state"], run["paths"], run["settings"], run["pushes"]
    fig, ax = plt.subplots()
    if nrows(paths):
        seq, k, t = paths["solve_seq"], paths["k"], seconds(paths)
        xy = np.column_stack([paths["x_m"], paths["y_m"]])
        starts = np.flatnonzero(np.r_[True, seq[1:] != seq[:-1]])  # first row of each solve
        steps = np.maximum.reduceat(k, starts)
        group = np.cumsum(np.r_[True, seq[1:] != seq[:-1]]) - 1
        t_solve = t[starts]  # stamp of k = 0, i.e. when that plan starts
        keep = (t_solve >= window[0]) & (t_solve <= window[1])
        same = (seq[1:] == seq[:-1]) & keep[group[:-1]]
        segs = np.stack([xy[:-1], xy[1:]], axis=1)[same]
        frac = (k[:-1] / np.maximum(steps[group[:-1]], 1))[same]
        # Plans often lie along the executed path: draw them wider than it so they stay visible,
        # and the oldest last (on top) so a return shows one blue->red sweep, not only the latest k = 0.
        segs, frac = segs[::-1], frac[::-1]
        lc = LineCollection(segs, cmap=BLUE_RED, norm=plt.Normalize(0, 1), linewidths=4, alpha=0.5)
        lc.set_array(frac)
        ax.add_collection(lc)
        ax.plot([], [], color=BLUE_RED(0.5), linewidth=4, alpha=0.5, label="predicted paths (every 10th solve)")
        fig.colorbar(plt.cm.ScalarMappable(lc.norm, BLUE_RED), ax=ax, shrink=0.85,
                     label="position along predicted horizon (k / steps)")
    t = seconds(state)
    m = (t >= window[0]) & (t <= window[1])
    x, y = state["x_m"][m], state["y_m"][m]
    if len(x):
        # Break the executed line where the robot was placed elsewhere (jump > 5 cm in one sample).
        jump = np.flatnonzero(np.hypot(np.diff(x), np.diff(y)) > 0.05) + 1
        ax.plot(np.insert(x, jump, np.nan), np.insert(y, jump, np.nan), color="limegreen", linewidth=1,
                label="executed ball path", zorder=3)
        sx, sy = [x[0]], [y[0]]
        if nrows(pushes):
            tp = seconds(pushes)
            place = (pushes["kind"] == 2) & (tp >= window[0]) & (tp <= window[1])
            if np.any(place & (tp - window[0] < 0.05)):
                sx, sy = [], []  # the window starts at a place: its position is the start
            sx += list(pushes["x"][place])
            sy += list(pushes["y"][place])
        ax.plot(sx, sy, "o", mfc="none", mec="k", mew=1.5, ms=9, label="start / set down", zorder=4)
        ax.plot(x[-1], y[-1], "o", color="k", ms=4, label="end", zorder=6)
    if nrows(settings):
        ts = seconds(settings, "received_ns")
        m = (ts >= window[0]) & (ts <= window[1])
        m[max(np.searchsorted(ts, window[0], side="right") - 1, 0)] = True  # goal already active at t0
        gx, gy = settings["goal_x_m"][m], settings["goal_y_m"][m]
        goals = np.unique(np.round(np.column_stack([gx, gy]), 3), axis=0)
        if len(goals) > 10:  # a moving goal: draw its trace, star only the last one
            ax.plot(gx, gy, "--", color="0.2", linewidth=0.8, label="goal trace", zorder=3)
            goals = np.array([[gx[-1], gy[-1]]])
        ax.plot(goals[:, 0], goals[:, 1], "*", color="gold", mec="k", ms=13, linestyle="none",
                label="goal", zorder=5)
    ax.autoscale_view()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small", loc="best")
    ax.set_title(title + ("predicted MPC paths and executed path" if nrows(paths) else "executed path (no MPC plans)"))
    return fig


def plot_horizon(run, window, title):
    state, status, settings, pushes = run["state"], run["status"], run["settings"], run["pushes"]
    fig, ax = plt.subplots()
    label = "MPC horizon"
    if nrows(status):
        t, h = seconds(status), status["horizon_s"]
    else:  # LQR run: no solves, show the requested horizon instead
        t, h = seconds(settings, "received_ns"), settings.get("horizon_s", np.array([]))
        label = "requested horizon (no MPC solves)"
    ts = seconds(state)
    if len(h) and len(ts):  # hold the last value to the end of the run
        t, h = np.r_[t, ts[-1]], np.r_[h, h[-1]]
    m = (t >= window[0]) & (t <= window[1])
    ax.step(t[m], h[m], where="post", color="tab:blue", label=label)
    ax.set_ylabel("horizon (s)", color="tab:blue")
    ax.set_xlabel("time (s)")
    ax.set_ylim(bottom=0)
    ax2 = ax.twinx()
    m = (ts >= window[0]) & (ts <= window[1])
    gx, gy = goal_at(settings, ts[m])
    ax2.plot(ts[m], np.hypot(state["x_m"][m] - gx, state["y_m"][m] - gy), color="tab:red",
             label="ball distance to goal")
    ax2.set_ylabel("distance to goal (m)", color="tab:red")
    ax2.set_ylim(bottom=0)
    mark_pushes([ax], pushes, window)
    ax.grid(alpha=0.3)
    lines = ax.get_lines()[:1] + ax2.get_lines()
    ax.legend(lines, [l.get_label() for l in lines], fontsize="small", loc="upper right")
    ax.set_title(title + "adaptive horizon and distance to goal")
    return fig


def plot_gains(run, window, title):
    gains = run["gains"]
    if nrows(gains) == 0:
        return None
    t = seconds(gains, "start_ns")
    m = (t >= window[0]) & (t <= window[1])
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True)
    colours = ["tab:blue", "tab:orange", "tab:green"]
    for ax, angle, name in [(top, "theta", "tilt angle"), (bottom, "phi", "ball angle")]:
        for i in range(3):
            for axis, style in [("x", "-"), ("y", "--")]:
                col = "tau_%d_%s_%s" % (i + 1, angle, axis)
                ax.plot(t[m], gains[col][m], style, color=colours[i], linewidth=1,
                        label="τ%d / %s_%s" % (i + 1, angle, axis))
        ax.set_ylabel("gain (N m / rad)")
        ax.set_title("%s feedback gains" % name, fontsize="medium")
        ax.grid(alpha=0.3)
        ax.legend(fontsize="x-small", loc="upper left", bbox_to_anchor=(1.01, 1))  # outside: lines fill the axes
    bottom.set_xlabel("time (s)")
    mark_pushes([top, bottom], run["pushes"], window)
    fig.suptitle(title + "first feedback gain matrix of each solve")
    return fig


def plot_timeline(run, window, title):
    state, inputs = run["state"], run["inputs"]
    fig, (a1, a2, a3) = plt.subplots(3, 1, sharex=True, gridspec_kw={"height_ratios": [2, 2, 1]})
    t = seconds(state)
    m = (t >= window[0]) & (t <= window[1])
    tilt = state["tilt_rad"][m]
    a1.plot(t[m], tilt, color="k", linewidth=1)
    if len(tilt) and np.nanmax(tilt) > 0.6 * FALL_TILT:  # only worth a line when it came close
        a1.axhline(FALL_TILT, color="tab:red", linestyle="--", linewidth=1, label="fall (0.8 rad)")
        a1.legend(fontsize="x-small", loc="upper left")
    a1.set_ylabel("tilt (rad)")
    if nrows(inputs):
        ti = seconds(inputs)
        m = (ti >= window[0]) & (ti <= window[1])
        for i in range(3):
            a2.plot(ti[m], inputs["tau_%d" % (i + 1)][m], linewidth=0.8, label="τ%d" % (i + 1))
        a2.legend(fontsize="x-small", ncol=3, loc="upper right")
        a3.step(ti[m], inputs["mode"][m], where="post", color="tab:purple")
    a2.set_ylabel("torque (N m)")
    a3.set_yticks(range(3), MODE_NAMES)
    a3.set_ylim(-0.5, 2.5)
    a3.set_xlabel("time (s)")
    for ax in (a1, a2, a3):
        ax.grid(alpha=0.3)
    mark_pushes([a1, a2, a3], run["pushes"], window, label_axis=a1)
    a1.set_title(title + "tilt, applied torques and control mode")
    return fig


def input_columns(inputs):
    """The robot's input columns of applied_input.csv: between "saturated" and "fallback"."""
    names = list(inputs.keys())
    if "saturated" not in names or "fallback" not in names:
        return []
    return names[names.index("saturated") + 1:names.index("fallback")]


def plot_task_timeline(run, window, title):
    """Any robot, over time: its tilt from upright, its task position against the
    goal, its inputs and the MPC's horizon (the swing-up figure of the cart-pole)."""
    state, inputs, settings, status, pushes = (run[k] for k in ("state", "inputs", "settings", "status", "pushes"))
    if not nrows(state):
        return None
    axes_names = [c[:-2] for c in state if c.endswith("_m")]
    fig, (a_tilt, a_pos, a_u, a_h) = plt.subplots(4, 1, sharex=True, figsize=(10, 8))
    ts = seconds(state)
    m = (ts >= window[0]) & (ts <= window[1])
    a_tilt.plot(ts[m], state["tilt_rad"][m], color="tab:purple", linewidth=0.9)
    a_tilt.axhline(0.1, color="grey", linestyle=":", linewidth=0.8)
    a_tilt.set_ylabel("tilt from\nupright (rad)")
    for axis in axes_names:
        a_pos.plot(ts[m], state[axis + "_m"][m], linewidth=0.9, label=axis)
        if nrows(settings) and "goal_%s_m" % axis in settings:
            tg = seconds(settings, "received_ns")
            a_pos.step(np.append(tg, ts[-1]), np.append(settings["goal_%s_m" % axis], settings["goal_%s_m" % axis][-1]),
                       where="post", linestyle="--", linewidth=0.9, label="goal " + axis)
    a_pos.set_ylabel("position (m)")
    a_pos.legend(loc="best", fontsize="small")
    if nrows(inputs):
        ti = seconds(inputs)
        mi = (ti >= window[0]) & (ti <= window[1])
        for name in input_columns(inputs):
            a_u.plot(ti[mi], inputs[name][mi], linewidth=0.7, label=name)
        a_u.legend(loc="best", fontsize="small")
    a_u.set_ylabel("input")
    if nrows(status):
        th = seconds(status)
        mh = (th >= window[0]) & (th <= window[1])
        a_h.plot(th[mh], status["horizon_s"][mh], color="tab:green", linewidth=0.9)
    a_h.set_ylabel("horizon (s)")
    a_h.set_xlabel("time (s)")
    mark_pushes((a_tilt, a_pos, a_u, a_h), pushes, window, label_axis=a_tilt)
    a_tilt.set_title(title + "tilt, position, input, horizon")
    return fig


def plot_comparison(folder, window):
    comp = []
    with open(os.path.join(folder, "comparison.csv"), newline="") as f:
        for row in csv.DictReader(f):
            comp.append(row)
    fig = plt.figure()
    grid = fig.add_gridspec(2, 2, width_ratios=[1, 1.4], height_ratios=[2, 1])
    left = fig.add_subplot(grid[:, 0])
    xpos = fig.add_subplot(grid[0, 1])
    tilt = fig.add_subplot(grid[1, 1], sharex=xpos)
    names = list(dict.fromkeys(r["controller"] for r in comp))  # keep file order
    dists = sorted({float(r["distance_m"]) for r in comp})
    for name in names:
        label, colour, marker = CONTROLLERS.get(name, (name, None, "o"))
        rows = sorted((r for r in comp if r["controller"] == name), key=lambda r: float(r["distance_m"]))
        d = np.array([float(r["distance_m"]) for r in rows])
        mt = np.array([float(r["max_tilt_rad"]) for r in rows])
        fell = np.array([r["fell"].strip() not in ("0", "false", "") for r in rows])
        line, = left.plot(d, mt, "-", color=colour, linewidth=1, alpha=0.6)
        colour = line.get_color()
        left.plot(d[~fell], mt[~fell], marker, color=colour, linestyle="none")
        left.plot(d[fell], mt[fell], "x", color="red", ms=10, mew=2, linestyle="none")
        for di, ti in zip(d[fell], mt[fell]):
            left.annotate("fell", (di, ti), xytext=(-6, 6), textcoords="offset points", color="red",
                          fontsize="small", ha="right")
        for r in rows:
            dist = float(r["distance_m"])
            st = read_csv(os.path.join(folder, "%s_%gm" % (name, dist), "state.csv"))
            if nrows(st) == 0:
                continue
            ts = seconds(st)
            m = (ts >= window[0]) & (ts <= window[1])
            # Farther setpoints drawn darker so the distances stay apart.
            alpha = 0.3 + 0.7 * dists.index(dist) / max(len(dists) - 1, 1)
            xpos.plot(ts[m], st["x_m"][m], color=colour, alpha=alpha, linewidth=1)
            tilt.plot(ts[m], st["tilt_rad"][m], color=colour, alpha=alpha, linewidth=0.8)
            if r["fell"].strip() not in ("0", "false", "") and np.any(m):
                tilt.plot(ts[m][-1], st["tilt_rad"][m][-1], "x", color="red", ms=7, mew=1.5)
                xpos.plot(ts[m][-1], st["x_m"][m][-1], "x", color="red", ms=7, mew=1.5)
    left.axhline(FALL_TILT, color="k", linestyle="--", linewidth=1)
    left.annotate("fall threshold", (left.get_xlim()[0], FALL_TILT), xytext=(4, -10),
                  textcoords="offset points", fontsize="x-small")
    for dist in dists:
        xpos.axhline(dist, color="0.8", linewidth=0.6, linestyle=":", zorder=0)
    handles = [Line2D([], [], color=CONTROLLERS.get(n, (n, "0.5", "o"))[1], marker=CONTROLLERS.get(n, (n, 0, "o"))[2],
                      label=CONTROLLERS.get(n, (n,))[0]) for n in names]
    handles.append(Line2D([], [], color="red", marker="x", linestyle="none", mew=2, label="fell"))
    left.legend(handles=handles, fontsize="x-small", loc="upper left")
    left.set_xlabel("setpoint distance (m)")
    left.set_ylabel("max tilt (rad)")
    left.set_ylim(0, max(1.0, left.get_ylim()[1]))
    left.set_title("max tilt vs distance", fontsize="medium")
    xpos.set_ylabel("ball x (m)")
    xpos.set_title("ball x over time (darker = farther goal)", fontsize="medium")
    tilt.set_ylabel("tilt (rad)")
    tilt.set_xlabel("time (s)")
    plt.setp(xpos.get_xticklabels(), visible=False)
    for ax in (left, xpos, tilt):
        ax.grid(alpha=0.3)
    fig.suptitle("Far setpoint sweep: controllers compared")
    return fig


def plot_bench(path):
    with open(path) as f:
        rows = json.load(f)["rows"]
    parts = [("dynamics_derivatives", "dynamics & derivatives"), ("backward_pass", "backward pass"),
             ("forward_pass", "forward pass + line search"), ("cost", "cost"), ("rest", "rest")]
    fig, ax = plt.subplots()
    y = np.arange(len(rows))
    left = np.zeros(len(rows))
    for (key, label), colour in zip(parts, ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:gray"]):
        share = np.array([r["fractions"].get(key, 0.0) for r in rows])
        ax.barh(y, share, left=left, color=colour, label=label, height=0.6)
        left += share
    for yi, r in zip(y, rows):  # inside the first bar segment, so no extra room is needed
        ax.annotate("median %.2f ms (%.0f Hz)" % (r["solve_ms_median"], r["rate_hz"]), (0, yi),
                    xytext=(4, 0), textcoords="offset points", va="center", fontsize="small", color="white")
    ax.set_yticks(y, ["%g s (%d steps)" % (r["horizon_s"], r["steps"]) for r in rows])
    ax.set_ylabel("MPC horizon")
    ax.set_xlabel("share of solve time")
    ax.set_xlim(0, 1)
    ax.invert_yaxis()
    ax.legend(fontsize="x-small", loc="upper left", bbox_to_anchor=(1.01, 1))
    ax.set_title("Runtime shares of one MPC solve per horizon")
    return fig


def main():
    parser = argparse.ArgumentParser(
        description="Plot an MPC experiment run folder (state.csv, ...) or a sweep folder "
                    "(comparison.csv) as PNG figures: for every robot task_timeline.png (tilt, position "
                    "and goal, inputs, horizon); for the ballbot also path, horizon, gains and timeline. "
                    "Prints every file written.")
    parser.add_argument("dir", metavar="DIR", help="run folder (has state.csv) or sweep folder (has comparison.csv)")
    parser.add_argument("--out", metavar="PNG_DIR", help="where to write the PNGs (default: DIR)")
    parser.add_argument("--bench", metavar="BENCH_JSON", help="runtime benchmark JSON: also write runtime_shares.png")
    parser.add_argument("--window", nargs=2, type=float, metavar=("T0", "T1"),
                        help="only plot this time span in seconds since the scenario start")
    parser.add_argument("--small", action="store_true", help="small figures for a README (6.4x3.6 in, 100 dpi)")
    parser.add_argument("--prefix", metavar="NAME", help='prefix output names with "NAME_"')
    args = parser.parse_args()

    is_run = os.path.isfile(os.path.join(args.dir, "state.csv"))
    is_sweep = os.path.isfile(os.path.join(args.dir, "comparison.csv"))
    if not (is_run or is_sweep):
        print("error: %s has neither state.csv (a run) nor comparison.csv (a sweep)" % args.dir, file=sys.stderr)
        sys.exit(2)
    out = args.out or args.dir
    os.makedirs(out, exist_ok=True)
    size, dpi = ((6.4, 3.6), 100) if args.small else ((10, 6), 120)
    plt.rcParams.update({"figure.figsize": size, "figure.dpi": dpi, "font.size": 8 if args.small else 10,
                         "figure.constrained_layout.use": True})
    window = tuple(args.window) if args.window else (-np.inf, np.inf)

    def save(fig, name):
        if fig is None:
            return
        path = os.path.join(out, (args.prefix + "_" if args.prefix else "") + name)
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        print(path)

    if is_run:
        files = {"state": "state.csv", "inputs": "applied_input.csv", "settings": "mpc_settings.csv",
                 "status": "mpc_status.csv", "gains": "gains.csv", "paths": "predicted_paths.csv",
                 "pushes": "pushes.csv"}
        run = {key: read_csv(os.path.join(args.dir, name)) for key, name in files.items()}
        title = ""
        try:
            with open(os.path.join(args.dir, "summary.json")) as f:
                title = json.load(f).get("run", "") + ": "
        except (OSError, ValueError):
            pass
        if args.window:
            title += "%g-%g s, " % window
        if "y_m" in run["state"] and "tau_1" in run["inputs"]:
            # The ballbot: its path in the plane, the horizon law, its gains, its timeline.
            save(plot_path(run, window, title), "path.png")
            save(plot_horizon(run, window, title), "horizon.png")
            save(plot_gains(run, window, title), "gains.png")
            save(plot_timeline(run, window, title), "timeline.png")
        save(plot_task_timeline(run, window, title), "task_timeline.png")
    if is_sweep:
        save(plot_comparison(args.dir, window), "comparison.png")
    if args.bench:
        save(plot_bench(args.bench), "runtime_shares.png")


if __name__ == "__main__":
    main()
