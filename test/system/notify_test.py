#!/usr/bin/python3
"""The components' sd_notify protocol, seen from a service manager's socket.

Binds one datagram socket per component, starts amc-sim, amc-rt-loop,
amc-mpc and amc-estimator by hand with NOTIFY_SOCKET pointing at theirs and
WATCHDOG_USEC = 1 s, and an injected 3 s stall of the MPC's loop (--inject
stall@3:3). Checks:
- each sends READY=1 once, before any WATCHDOG=1, the next started after it;
- WATCHDOG=1 every 0.5 s (half the interval) from each healthy loop (the
  estimator's too, which a fit holds up to 0.1 s once a second);
- none from the MPC while its loop is stalled, then again every 0.5 s;
- STOPPING=1 on SIGTERM.
Usage: notify_test.py SOURCE_DIR BIN_DIR
"""
import glob
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time

root, bindir = sys.argv[1], sys.argv[2]
tmp = tempfile.mkdtemp(prefix="amc_notify_test.")
robot = f"notify_{os.getpid()}"
problems = []


def fail(message):
    print("FAIL:", message, file=sys.stderr)
    for name in ("sim", "rt_loop", "mpc", "estimator"):
        path = os.path.join(tmp, name + ".log")
        if os.path.exists(path):
            print(f"--- {name} log (last 15 lines) ---", file=sys.stderr)
            print("".join(open(path).readlines()[-15:]), file=sys.stderr)
    sys.exit(1)


system = open(os.path.join(root, "config/system.toml")).read()
system = re.sub(r'(?m)^robot = .*$', f'robot = "{robot}"', system)
system = re.sub(r'(?m)^domain_id = .*$', "domain_id = 170", system)
system = re.sub(r'(?m)^profiles_file = .*$', f'profiles_file = "{root}/config/dds/profiles.xml"', system)
system = re.sub(r'(?m)^robot_file = .*$', f'robot_file = "{root}/config/robots/rezero.toml"', system)
system_file = os.path.join(tmp, "system.toml")
open(system_file, "w").write(system)
config = os.path.join(root, "config")
common = ["--system", system_file, "--robot", f"{config}/robots/rezero.toml"]
commands = {
    "sim": [f"{bindir}/amc-sim", *common, "--config", f"{config}/sim.toml"],
    "rt_loop": [f"{bindir}/amc-rt-loop", *common, "--config", f"{config}/rt_loop.toml",
                "--mpc-config", f"{config}/mpc.toml"],
    "mpc": [f"{bindir}/amc-mpc", *common, "--config", f"{config}/mpc.toml", "--inject", "stall@3:3"],
    "estimator": [f"{bindir}/amc-estimator", *common, "--config", f"{config}/estimator.toml"],
}

sockets, messages, processes = {}, {name: [] for name in commands}, {}


def pump(seconds):
    """Collects every message for this long; returns when it is over."""
    end = time.monotonic() + seconds
    while True:
        left = end - time.monotonic()
        if left <= 0:
            return
        for name, s in sockets.items():
            s.settimeout(0)
            try:
                while True:
                    data = s.recv(4096)
                    messages[name].append((time.monotonic(), data.decode()))
            except BlockingIOError:
                pass
        time.sleep(min(left, 0.005))


def ready(name):
    return any(m.startswith("READY=1") for _, m in messages[name])


try:
    for name, command in commands.items():
        s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
        path = os.path.join(tmp, name + ".notify")
        s.bind(path)
        sockets[name] = s
        env = dict(os.environ, NOTIFY_SOCKET=path, WATCHDOG_USEC="1000000")
        env.pop("WATCHDOG_PID", None)
        log = open(os.path.join(tmp, name + ".log"), "w")
        processes[name] = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT)
        started = time.monotonic()
        while not ready(name):
            if processes[name].poll() is not None:
                fail(f"{name} exited with {processes[name].returncode} before READY=1")
            if time.monotonic() - started > 10:
                fail(f"{name}: no READY=1 within 10 s")
            pump(0.01)
        print(f"{name}: READY=1 after {time.monotonic() - started:.3f} s")
    pump(9.0)  # the MPC's loop started < 1 s ago: its stall runs from 3 to 6 s
finally:
    # A peer that stops can hold the others' DDS writes (and so their loops)
    # for a moment: what comes after the first SIGTERM is not judged.
    t_end = time.monotonic()
    for name in reversed(list(processes)):
        processes[name].send_signal(signal.SIGTERM)
        try:
            processes[name].wait(5)
        except subprocess.TimeoutExpired:
            processes[name].kill()
    pump(0.2)
    # What a killed component could not remove itself.
    for leftover in glob.glob(f"/dev/shm/amc_{robot}_*"):
        os.unlink(leftover)

for name, received in messages.items():
    texts = [m for _, m in received]
    if sum(t.startswith("READY=1") for t in texts) != 1:
        problems.append(f"{name}: {sum(t.startswith('READY=1') for t in texts)} READY=1, not 1")
    if not texts or not texts[0].startswith("READY=1"):
        problems.append(f"{name}: the first message is {texts[:1]}, not READY=1")
    if "STOPPING=1" not in texts:
        problems.append(f"{name}: no STOPPING=1 on SIGTERM")
    beats = [t for t, m in received if m == "WATCHDOG=1" and t < t_end]
    gaps = [b - a for a, b in zip(beats, beats[1:])]
    if len(beats) < 8:
        problems.append(f"{name}: only {len(beats)} WATCHDOG=1")
        continue
    long_gaps = [g for g in gaps if g > 0.7]
    regular = sorted(g for g in gaps if g <= 0.7)
    median = regular[len(regular) // 2]
    print(f"{name}: {len(beats)} WATCHDOG=1, median interval {median:.3f} s, "
          f"min {regular[0]:.3f} s, gaps > 0.7 s: {[round(g, 2) for g in long_gaps]}")
    if not 0.45 <= median <= 0.56:
        problems.append(f"{name}: median WATCHDOG=1 interval {median:.3f} s, not 0.5 s (half of WATCHDOG_USEC)")
    if regular[0] < 0.45:
        problems.append(f"{name}: WATCHDOG=1 only {regular[0]:.3f} s after the last (at most every 0.5 s)")
    if name == "mpc":
        # The stall: one silence of ~3 s, healthy beats before and after it.
        if len(long_gaps) != 1 or not 2.6 <= long_gaps[0] <= 3.7:
            problems.append(f"mpc: expected one silence of ~3 s while its loop stalled, got {long_gaps}")
        else:
            at = gaps.index(long_gaps[0])
            if at < 3 or len(gaps) - at - 1 < 3:
                problems.append(f"mpc: the silence is not between healthy stretches ({at} beats before, "
                                f"{len(gaps) - at - 1} after)")
    elif long_gaps:
        problems.append(f"{name}: its loop never stalled, yet WATCHDOG=1 paused for {long_gaps} s")

if "stall over" not in open(os.path.join(tmp, "mpc.log")).read():
    problems.append("mpc: the injected stall did not happen (no 'stall over' in its log)")
if problems:
    fail("; ".join(problems))
subprocess.run(["rm", "-rf", tmp])
print("PASS")
