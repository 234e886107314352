"""Checks the supervisor's adaptation from what amc-monitor recorded (--csv).

  check_adaptation.py horizon CSV_DIR TASK.toml   the MPC's horizon follows the task's law, and the
                                                   LQR (operator's or fallback) holds the goal in force
  check_adaptation.py profile CSV_DIR TASK.toml   ... and the goal follows the task's profile,
                                                   and the ball follows the goal

Prints what it measured; exits 1 with the reasons when a bound is missed.
The bounds are stated next to each check. Needs only the standard library.
"""
import bisect
import csv
import math
import sys
import tomllib

# The supervisor computes a horizon from each new state; the MPC takes the
# newest settings before each solve (5 ms cycle). The horizon a solve used
# must match the law at the state it started from, or at one up to this much
# older (one MPC cycle and the settings' way through DDS).
WINDOW_S = 0.010
# Whole steps (0.02 s; rounding: 0.01) and the supervisor publishing a new
# horizon only once it moved by half a step (0.01).
HORIZON_TOLERANCE_S = 0.02 + 1e-9


def load(path):
    with open(path, newline="") as f:
        return [{k: float(v) if k != "stamp_ns" and k != "received_ns" else int(v) for k, v in row.items()}
                for row in csv.DictReader(f)]


class Path:
    """The ball's position (and the body's tilt) over time, linearly
    interpolated between samples."""

    def __init__(self, states):
        states = sorted(states, key=lambda r: r["stamp_ns"])
        self.t = [r["stamp_ns"] for r in states]
        self.p = [(r["x_m"], r["y_m"]) for r in states]
        self.tilt = [r["tilt_rad"] for r in states]

    def _interval(self, t_ns):
        i = bisect.bisect_left(self.t, t_ns)
        if i == 0 or i == len(self.t):
            return None
        t0, t1 = self.t[i - 1], self.t[i]
        if t1 - t0 > 100_000_000:  # a gap in the recording: no position there
            return None
        return i, (t_ns - t0) / (t1 - t0)

    def at(self, t_ns):
        found = self._interval(t_ns)
        if found is None:
            return None
        i, a = found
        (x0, y0), (x1, y1) = self.p[i - 1], self.p[i]
        return (x0 + a * (x1 - x0), y0 + a * (y1 - y0))

    def tilt_at(self, t_ns):
        found = self._interval(t_ns)
        if found is None:
            return None
        i, a = found
        return self.tilt[i - 1] + a * (self.tilt[i] - self.tilt[i - 1])


def horizon_law(task):
    """T = clamp(k_T d + k_tilt |tilt|, T_min, T_max), as supervisor/task.hpp."""
    h = task["horizon"]
    k, k_tilt, lo, hi = h["gain_s_per_m"], h.get("tilt_gain_s_per_rad", 0.0), h.get("min_s", 0.5), h["max_s"]
    return lambda d, tilt: min(max(k * d + k_tilt * abs(tilt), lo), hi)


def check_horizon(csv_dir, task, problems, require_range):
    law = horizon_law(task)
    path = Path(load(f"{csv_dir}/state.csv"))
    settings = {int(r["version"]): r for r in load(f"{csv_dir}/mpc_settings.csv")}
    statuses = [r for r in load(f"{csv_dir}/mpc_status.csv") if r["success"] == 1.0]
    errors, horizons, skipped = [], [], 0
    for s in statuses:
        v = int(s["settings_version"])
        if v not in settings:
            skipped += 1  # settings the monitor did not see (the topic keeps the newest only)
            continue
        goal = (settings[v]["goal_x_m"], settings[v]["goal_y_m"])
        measured_ns = s["stamp_ns"] - int(round(s["measured_age_s"] * 1e9))
        best = None
        # 0.1 ms apart: right after a push the tilt term moves the law by ~30 ms per ms.
        for k in range(0, int(WINDOW_S * 10000) + 1):
            t = measured_ns - k * 100_000
            p = path.at(t)
            if p is None:
                continue
            err = abs(s["horizon_s"] - law(math.dist(p, goal), path.tilt_at(t)))
            best = err if best is None else min(best, err)
        if best is None:
            skipped += 1
            continue
        errors.append(best)
        horizons.append(s["horizon_s"])
    if not errors:
        problems.append("horizon: no solve could be checked")
        return
    errors.sort()
    bad = sum(e > HORIZON_TOLERANCE_S for e in errors)
    print(f"horizon: {len(errors)} solves checked ({skipped} without recorded settings or state), "
          f"horizon {min(horizons):.2f}..{max(horizons):.2f} s; |T - clamp(k_T d + k_tilt tilt, T_min, T_max)| "
          f"median {errors[len(errors) // 2] * 1000:.1f} ms, max {errors[-1] * 1000:.1f} ms; "
          f"{bad} beyond {HORIZON_TOLERANCE_S * 1000:.0f} ms")
    if len(errors) < 0.5 * len(statuses):
        problems.append(f"horizon: only {len(errors)} of {len(statuses)} solves could be checked")
    # A machine hiccup (an RT period 12 ms late was seen in CI) delays one
    # solve's settings past the window: one in a thousand may miss the law by
    # up to twice the tolerance. A wrong law misses it at every solve.
    allowed = len(errors) // 1000
    if bad > allowed or errors[-1] > 2 * HORIZON_TOLERANCE_S:
        problems.append(f"horizon: {bad} solves off the law by more than {HORIZON_TOLERANCE_S * 1000:.0f} ms "
                        f"(worst {errors[-1] * 1000:.1f} ms; {allowed} allowed, none beyond "
                        f"{2 * HORIZON_TOLERANCE_S * 1000:.0f} ms)")
    if max(horizons) < require_range:
        problems.append(f"horizon: never above {max(horizons):.2f} s; the run did not exercise the law "
                        f"(needs > {require_range} s)")


def check_lqr_holds_goal(csv_dir, problems):
    """Every stretch of LQR of at least 1 s ends within 5 cm of the goal then in force:
    the RT loop's LQR is re-targeted to the supervisor's goal (a plain LQR about
    the start would have leaned back towards it, 0.5 m of clipped error)."""
    path = Path(load(f"{csv_dir}/state.csv"))
    goals = sorted((r["received_ns"], (r["goal_x_m"], r["goal_y_m"])) for r in load(f"{csv_dir}/mpc_settings.csv"))
    inputs = sorted(load(f"{csv_dir}/applied_input.csv"), key=lambda r: r["stamp_ns"])
    stretches, begin = [], None
    for a, b in zip(inputs, inputs[1:] + [None]):
        if a["mode"] == 1.0 and begin is None:
            begin = a["stamp_ns"]
        if begin is not None and (b is None or b["mode"] != 1.0):
            stretches.append((begin, a["stamp_ns"]))
            begin = None
    checked = 0
    for t0, t1 in stretches:
        if t1 - t0 < 1_000_000_000:
            continue
        i = bisect.bisect_right([t for t, _ in goals], t1) - 1
        p = path.at(t1 - 20_000_000)
        if i < 0 or p is None:
            continue
        d = math.dist(p, goals[i][1])
        checked += 1
        print(f"lqr: {(t1 - t0) * 1e-9:.1f} s of LQR ended {d:.3f} m from the goal in force "
              f"({goals[i][1][0]:.2f}, {goals[i][1][1]:.2f}) m")
        if d > 0.05:
            problems.append(f"lqr: {d:.3f} m from the goal in force after {(t1 - t0) * 1e-9:.1f} s of LQR (limit 0.05 m)")
    return checked


class Profile:
    """The task's goal over task time, as the supervisor's GoalTracker defines it."""

    def __init__(self, task):
        g = task["goal"]
        self.start = tuple(g["start_m"])
        self.segments = g["segment"]

    def at(self, t):
        p = self.start
        for s in self.segments:
            if t < s["at_s"]:
                break
            to = tuple(s["to_m"])
            if s["kind"] == "step" or t >= s["at_s"] + s["duration_s"]:
                p = to
            else:
                a = (t - s["at_s"]) / s["duration_s"]
                p = (p[0] + a * (to[0] - p[0]), p[1] + a * (to[1] - p[1]))
        return p

    def end_s(self):
        return max(s["at_s"] + (s["duration_s"] if s["kind"] == "ramp" else 0.0) for s in self.segments)

    def steps_s(self):
        return [s["at_s"] for s in self.segments if s["kind"] == "step"]


def check_profile(csv_dir, task, problems):
    profile = Profile(task)
    rows = sorted(load(f"{csv_dir}/mpc_settings.csv"), key=lambda r: r["received_ns"])
    published = [(r["received_ns"], (r["goal_x_m"], r["goal_y_m"])) for r in rows]
    steps = profile.steps_s()

    # The task's clock starts at the supervisor's first state; find that start
    # (t0, monotonic ns) as the offset that best explains the published goals,
    # coarse then fine. Goals published within 20 ms of a step are left out of
    # the fit and the check (the monitor receives them a few ms late).
    def error(t0, worst=False):
        e = []
        for t, g in published:
            tau = (t - t0) * 1e-9
            if any(abs(tau - s) < 0.02 for s in steps):
                continue
            e.append(math.dist(g, profile.at(tau)))
        return max(e) if worst else sum(e) / max(len(e), 1)

    first = published[0][0]
    best = min(range(first - 3_000_000_000, first + 500_000_000, 10_000_000), key=error)
    best = min(range(best - 10_000_000, best + 10_000_000, 100_000), key=error)
    worst_goal = error(best, worst=True)
    # The goal resolution (1 mm) plus the ramp's motion over the monitor's
    # receive latency (0.25 m/s x 5 ms poll, and this VM's stalls of up to
    # 25 ms): 10 mm. A segment 40 ms early or late would exceed it.
    print(f"profile: {len(published)} published goals; off the task's profile by at most {worst_goal * 1000:.1f} mm")
    if worst_goal > 0.010:
        problems.append(f"profile: a published goal {worst_goal * 1000:.1f} mm off the task's profile (limit 10 mm)")

    path = Path(load(f"{csv_dir}/state.csv"))
    # Tracking: the ball's distance to the goal in force. While the goal moves
    # (ramps of 0.25 and 0.19 m/s) the ball lags behind it: each solve sees
    # the goal where it is now, in the terminal cost, not where the ramp takes
    # it, so the ball trails by about a second of the ramp (0.30 m measured):
    # at most LAG_M. A step moves the goal 0.5 m at once: 2 s later the ball is
    # within SETTLE_M of it; so it is 3 s after the profile's end.
    LAG_M, SETTLE_M, SETTLE_S, END_S = 0.40, 0.05, 2.0, 3.0
    t_end = profile.end_s()
    lag, settle, final = 0.0, [], None
    for t, p in zip(path.t, path.p):
        tau = (t - best) * 1e-9
        if tau < 0 or tau > t_end + END_S:
            continue
        d = math.dist(p, profile.at(tau))
        after_step = [tau - s for s in steps if tau >= s]
        if not (after_step and min(after_step) < SETTLE_S):
            lag = max(lag, d)
    for s in steps + [t_end]:
        when = s + (SETTLE_S if s in steps else END_S)
        p = path.at(best + int(when * 1e9))
        if p is None:
            problems.append(f"profile: no state recorded at task time {when:.1f} s")
            continue
        settle.append((when, math.dist(p, profile.at(when))))
    print(f"profile: ball behind the goal by at most {lag:.3f} m outside the {SETTLE_S} s after a step; "
          + ", ".join(f"{d:.3f} m at {w:.1f} s" for w, d in settle))
    if lag > LAG_M:
        problems.append(f"profile: the ball lagged {lag:.3f} m behind the goal (limit {LAG_M} m)")
    for w, d in settle:
        if d > SETTLE_M:
            problems.append(f"profile: {d:.3f} m from the goal at task time {w:.1f} s (limit {SETTLE_M} m)")


def main():
    if len(sys.argv) != 4 or sys.argv[1] not in ("horizon", "profile"):
        print(__doc__, file=sys.stderr)
        return 2
    mode, csv_dir = sys.argv[1], sys.argv[2]
    with open(sys.argv[3], "rb") as f:
        task = tomllib.load(f)
    problems = []
    check_horizon(csv_dir, task, problems, require_range=1.2 if mode == "horizon" else 0.0)
    if mode == "horizon":
        # The run asks for LQR away from the start (amc-ctl mode lqr at the live goal).
        away = [g for g in load(f"{csv_dir}/mpc_settings.csv") if math.hypot(g["goal_x_m"], g["goal_y_m"]) > 0.5]
        if check_lqr_holds_goal(csv_dir, problems) == 0 or not away:
            problems.append("lqr: no stretch of LQR of 1 s or more away from the start to check")
    if mode == "profile":
        check_profile(csv_dir, task, problems)
    for p in problems:
        print("out of bounds:", p, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
