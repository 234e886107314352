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

# The supervisor makes settings from each new state, stamped with that
# state's stamp (the settings' received_ns - state_age_s); their horizon is
# the law at that state, rounded to whole steps (0.02 s): at most half a
# step off; and 1 ms for the tilt, which the supervisor measures from the
# estimator's equilibrium (a plant like the model: within 0.05 mrad of 0).
LAW_TOLERANCE_S = 0.011
# The MPC takes the newest settings before each solve (5 ms cycle): settings
# made from a state this much older than a solve's state must have reached
# that solve (one MPC cycle, the supervisor's 2 ms poll, DDS both ways).
DELIVERY_S = 0.010
# A state between two recorded ones at most this far apart is interpolated;
# how far off the law that can make the horizon right after a push (tilt
# accelerations of up to ~100 rad/s^2: a h^2 / 8 = 0.3 mrad, 20 s/rad).
INTERPOLATE_NS = 6_000_000
INTERPOLATION_S = 0.006
# What a busy machine may do to that: a share of the solves late, none by
# more than this (the RT loop's limit on a schedule's age).
DELIVERY_LATE_SHARE = 0.005
DELIVERY_WORST_S = 0.100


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
    """Two things, so that neither hides behind the other: every published
    horizon is the law at the state it was made from (exact, the law), and
    every solve used settings no older than DELIVERY_S before its state
    allows (timing, which a busy machine can break now and then). Right after
    a push the law moves ~30 ms of horizon per ms, so a solve's horizon
    against the law at the solve's own state mixes the two; it is printed."""
    law = horizon_law(task)
    states = sorted(load(f"{csv_dir}/state.csv"), key=lambda r: r["stamp_ns"])
    path = Path(states)
    stamps = [r["stamp_ns"] for r in states]
    settings = {int(r["version"]): r for r in load(f"{csv_dir}/mpc_settings.csv")}
    statuses = [r for r in load(f"{csv_dir}/mpc_status.csv") if r["success"] == 1.0]

    def state_at(t_ns):
        """(position, tilt) of the state of this stamp: the recorded one, or interpolated between two
        recorded within INTERPOLATE_NS (the true state is the measured one without sensor noise; the
        test's sim.toml publishes it at every step, the monitor records what it takes, about every 5 ms)."""
        i = bisect.bisect_left(stamps, t_ns - 1_000)
        if i < len(stamps) and abs(stamps[i] - t_ns) <= 1_000:
            return (states[i]["x_m"], states[i]["y_m"]), states[i]["tilt_rad"], True
        if 0 < i < len(stamps) and stamps[i] - stamps[i - 1] <= INTERPOLATE_NS:
            return path.at(t_ns), path.tilt_at(t_ns), False
        return None

    # The law: each published horizon against the law at its own state.
    law_errors, unmatched, made_ns = [], 0, {}
    for v, r in sorted(settings.items()):
        t_ns = r["received_ns"] - int(round(r["state_age_s"] * 1e9))
        made_ns[v] = t_ns
        x = state_at(t_ns)
        if x is None:
            unmatched += 1  # the first settings (no state yet), or none recorded near its state
            continue
        d = math.dist(x[0], (r["goal_x_m"], r["goal_y_m"]))
        law_errors.append((abs(r["horizon_s"] - law(d, x[1])), v, x[2]))
    if not law_errors:
        problems.append("horizon: no published settings could be matched to the state they were made from")
        return
    parts = []
    for exact, limit, what in ((True, LAW_TOLERANCE_S, "its recorded state"),
                               (False, LAW_TOLERANCE_S + INTERPOLATION_S, "its state interpolated")):
        errors = [(e, v) for e, v, x in law_errors if x == exact]
        if not errors:
            continue
        worst = max(errors)
        parts.append(f"{len(errors)} at {what}: at most {worst[0] * 1000:.1f} ms (version {worst[1]}; "
                     f"limit {limit * 1000:.0f} ms)")
        bad = sum(e > limit for e, _ in errors)
        if bad:
            problems.append(f"horizon: {bad} published horizons off the law at {what} by more than "
                            f"{limit * 1000:.0f} ms (worst {worst[0] * 1000:.1f} ms, version {worst[1]})")
    print(f"horizon: published settings against clamp(k_T d + k_tilt tilt, T_min, T_max) at the state each was "
          f"made from ({unmatched} without one): " + "; ".join(parts))

    # The timing: the settings a solve used against the newest it could have had.
    versions = sorted(made_ns)
    made = [made_ns[v] for v in versions]
    lateness, horizons, on_own_state, checked = [], [], [], 0
    for s in statuses:
        v = int(s["settings_version"])
        if v not in settings:
            continue
        checked += 1
        measured_ns = s["stamp_ns"] - int(round(s["measured_age_s"] * 1e9))
        horizons.append(s["horizon_s"])
        # The first version newer than the one used, as the monitor recorded them: how long before the
        # solve's state was its state?
        i = bisect.bisect_right(versions, v)
        late = (measured_ns - made[i]) * 1e-9 if i < len(versions) and made[i] < measured_ns else 0.0
        lateness.append(late)
        p = path.at(measured_ns)
        if p is not None:
            goal = (settings[v]["goal_x_m"], settings[v]["goal_y_m"])
            on_own_state.append(abs(s["horizon_s"] - law(math.dist(p, goal), path.tilt_at(measured_ns))))
    if not checked:
        problems.append("horizon: no solve could be checked")
        return
    lateness.sort()
    late = sum(x > DELIVERY_S for x in lateness)
    print(f"horizon: {checked} solves, horizon {min(horizons):.2f}..{max(horizons):.2f} s; settings newer than "
          f"the ones used, made from a state more than {DELIVERY_S * 1000:.0f} ms before the solve's: {late} solves "
          f"(worst {lateness[-1] * 1000:.1f} ms; allowed {DELIVERY_LATE_SHARE * 100:.1f} %, none beyond "
          f"{DELIVERY_WORST_S * 1000:.0f} ms)")
    if on_own_state:
        on_own_state.sort()
        print(f"horizon: against the law at each solve's own state: median {on_own_state[len(on_own_state) // 2] * 1000:.1f} ms, "
              f"{sum(e > 0.02 for e in on_own_state)} beyond 20 ms, worst {on_own_state[-1] * 1000:.1f} ms (not judged)")
    if checked < 0.5 * len(statuses):
        problems.append(f"horizon: only {checked} of {len(statuses)} solves could be checked")
    if late > DELIVERY_LATE_SHARE * checked or lateness[-1] > DELIVERY_WORST_S:
        problems.append(f"horizon: {late} solves used settings older than they could have ({DELIVERY_S * 1000:.0f} ms "
                        f"allowed; worst {lateness[-1] * 1000:.1f} ms)")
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
