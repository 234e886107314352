#!/usr/bin/python3
"""The systemd test's figures: systemd beside amc-launch for the same faults
(OUT/systemd.figures, OUT/launch.figures, written by faults.sh), the robot
under LQR after the MPC's start limit (OUT/monitor/*.json, amc-monitor), and an
excerpt of the container's journal (OUT/journal.json) around the MPC's
SIGKILL. Checks the monitor's windows: after the start, the MPC in charge
(under 0.5 s of LQR, over 100 Hz); the start limit, in LQR from the MPC's kill
through 30 s after the limit, the RT loop's inputs at 200 Hz throughout;
in both no fall and a tilt below 0.1 rad. Usage: report.py OUT
"""
import json
import os
import sys

out = sys.argv[1]
names = {
    "start_to_ready": "start to every component ready",
    "start_to_mpc": "start to MPC mode",
    "kill_to_lqr": "MPC SIGKILL to LQR",
    "kill_to_ready": "MPC SIGKILL to restarted and ready",
    "kill_to_mpc": "MPC SIGKILL to MPC mode",
    "pause_to_lqr": "MPC SIGSTOP (3 s) to LQR",
    "cont_to_mpc": "SIGCONT to MPC mode (no restart)",
    "stop_to_watchdog": "MPC SIGSTOP to the watchdog (WatchdogSec 10 s)",
    "watchdog_to_ready": "watchdog to restarted and ready",
    "watchdog_to_mpc": "watchdog to MPC mode",
    "kill_to_start_limit": "MPC SIGKILL, failing starts, to the start limit",
    "limit_starts": "starts before the start limit",
    "limit_hold_ms": "start limit to the end of the hold (LQR)",
    "stop_all": "stop to every component stopped",
}


def figures(backend):
    values = {}
    for line in open(os.path.join(out, backend + ".figures")):
        key, value = line.split()
        values[key] = float(value)
    return values


systemd, launch = figures("systemd"), figures("launch")
backend_figures = {"systemd": systemd, "launch": launch}
print(f"{'':52} {'systemd':>10} {'amc-launch':>10}")
for key, label in names.items():
    unit = "" if key == "limit_starts" else " ms"
    print(f"{label:52} {systemd.get(key, float('nan')):>7.0f}{unit:3} {launch.get(key, float('nan')):>7.0f}{unit:3}")

problems = []
for backend in ("systemd", "launch"):
    for part in ("start", "limit"):
        s = json.load(open(os.path.join(out, "monitor", f"{backend}_{part}.json")))
        print(f"{backend} {part}: {s['duration_s']:.1f} s, falls {s['falls']}, max tilt {s['max_tilt_rad']:.4f} rad, "
              f"MPC solves {s['mpc_solves']}, inputs applied {s['applied_inputs']}, LQR after MPC {s['fallback_s']:.1f} s, "
              f"non-finite torques {s['nonfinite_torques']}")
        if s["falls"] != 0 or not s["max_tilt_rad"] < 0.1 or s["nonfinite_torques"] != 0:
            problems.append(f"{backend} {part}: falls {s['falls']}, max tilt {s['max_tilt_rad']}, "
                            f"non-finite torques {s['nonfinite_torques']}")
        if part == "start" and not (s["fallback_s"] < 0.5 and s["mpc_rate_hz_median"] > 100):
            problems.append(f"{backend} start: {s['fallback_s']} s in LQR, MPC at {s['mpc_rate_hz_median']} Hz")
        # Watched from 2 s before the MPC's kill: LQR from the kill through the failing starts and the 30 s
        # after the start limit, the RT loop's inputs at 200 Hz all along.
        if part == "limit":
            under_lqr = (backend_figures[backend]["limit_watched_after_kill_ms"] - 500) / 1000
            if not (backend_figures[backend]["limit_hold_ms"] >= 30000 and s["fallback_s"] >= under_lqr and
                    s["applied_inputs"] >= 0.8 * 200 * s["duration_s"]):
                problems.append(f"{backend} limit: {s['duration_s']} s watched, {s['fallback_s']} s in LQR "
                                f"(at least {under_lqr:.1f} s due), {s['applied_inputs']} inputs applied")

# The journal around the MPC's first SIGKILL: systemd's lines and the RT loop's modes.
entries = [json.loads(line) for line in open(os.path.join(out, "journal.json"))]
kill = next((i for i, e in enumerate(entries)
             if e.get("_PID") == "1" and "amc-mpc@" in str(e.get("UNIT", "")) and "status=9/KILL" in str(e.get("MESSAGE"))),
            None)
if kill is None:
    problems.append("the container's journal has no SIGKILL of the MPC")
else:
    print("journal (journalctl -o json, systemd's lines and the RT loop's modes) after the MPC's SIGKILL:")
    shown = 0
    for e in entries[kill:]:
        message = str(e.get("MESSAGE", ""))
        mode_line = e.get("SYSLOG_IDENTIFIER") == "amc-rt-loop" and " mode " in message
        if (e.get("_PID") == "1" and "amc-mpc@" in str(e.get("UNIT", ""))) or mode_line:
            at = int(e["__REALTIME_TIMESTAMP"])
            stamp = f"{at // 1000000 % 86400 // 3600:02d}:{at // 1000000 % 3600 // 60:02d}:{at // 1000000 % 60:02d}.{at % 1000000 // 1000:03d}"
            who = "systemd[1]" if e.get("_PID") == "1" else f"{e.get('SYSLOG_IDENTIFIER')}[{e.get('_PID')}]"
            text = message.split("  ", 2)[-1].strip() if mode_line else message
            print(f"  {stamp} {who}: {text}")
            shown += 1
            if shown >= 10:
                break
for p in problems:
    print("FAIL:", p, file=sys.stderr)
sys.exit(1 if problems else 0)
