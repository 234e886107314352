#!/usr/bin/python3
"""The chaos soak: the whole system under amc-launch for a long time, with
random pushes and a random fault every 15-45 s, measured from the system's
own log, the monitor's summary and CSV, and /proc.

  soak.py run --root ROOT --bin BIN --out DIR [--minutes M] [--seed S]
      Runs it. M minutes mean round(2 M) faults (a mean gap of 30 s; --gaps
      MIN,MAX changes the 15-45 s), drawn
      from a shuffled deck of every kind, so each kind comes as often as the
      others; S makes the run repeatable (the same faults, gaps and pushes).
      Writes DIR/soak.json (every fault with its figures, the resource
      samples, the verdict), DIR/matrix.md (the fault matrix), the launch log
      and the monitor's summary and CSV; prints the matrix and the verdict.
      Exit 0 when the run meets its limits, 1 when it does not, 2 for bad use.
      --two-hosts runs the system split over two hosts as deploy/amc demo
      --two-hosts does (network namespaces amcsoak-robot and amcsoak-planner, a
      veth pair; needs root, removes them afterwards), with two more kinds
      of fault: link_cut and link_loss. The monitor watches from the
      robot's side, amc-ctl (the operator) runs on the planner's.
  soak.py analyse DIR
      Measures and judges a finished run's files again (soak.json, matrix.md).
  soak.py matrix DIR/soak.json
      Prints the matrix of a finished run again.
  soak.py readme DIR/soak.json README.md
      Writes it between README.md's fault-matrix markers.

Faults (kind: what is done; what the system must do):
  mpc_kill         SIGKILL of amc-mpc: LQR, the launcher restarts it, MPC again
  mpc_stop         SIGSTOP of amc-mpc for 0.5-3 s, then SIGCONT: LQR, MPC again
  supervisor_kill  SIGKILL of amc-supervisor: the RT loop stays in MPC mode,
                   the launcher restarts it and it hears the MPC again (recovery)
  nan_gains        amc-mpc publishes NaN gains for 0.3 s (SIGUSR1 to its
                   --inject nan-gains@usr1:0.3): LQR at once, MPC again
  slow_solve       amc-mpc's solves take 300 times as long for 1 s (SIGUSR2):
                   the supervisor sees the solve budget broken, LQR, MPC again
  sensor_dropout   amc-sim's state stops reaching the port for 0.08 s
                   (SIGUSR1 to its --sensor-dropout-s): HOLD, then MPC again
  bad_task         amc-ctl task with a broken task file: refused with its
                   file:line:column, the running task goes on, no mode change
  goal_jump        amc-ctl goal to a random point within 1 m of the origin:
                   accepted; the ball within 5 cm of it
  operator_lqr     amc-ctl mode lqr, 1-4 s later amc-ctl mode mpc: LQR, MPC
  link_cut         (two hosts) the link down for 0.5-3 s: LQR once the last
                   schedule is too old, MPC again after the link is back
  link_loss        (two hosts) 5, 10 or 20 % of the frames lost both ways
                   for 3-6 s: the RT loop may leave MPC mode meanwhile; it is
                   in MPC mode again, for good, within 10 s after the loss
A fault "survives" when the robot did not fall, no torque was non-finite, and
the system did what its line says within 10 s (the goal: within 20 s). A
fallback during a fault that asks for none (a bad task file, a goal jump, a
killed supervisor) is counted as unexpected and shown, not failed: it is the
system's answer to something real (the MPC's statuses late at the
supervisor), and it came back.
"""
import argparse
import calendar
import json
import math
import os
import random
import re
import signal
import subprocess
import sys
import time

KINDS = ["mpc_kill", "mpc_stop", "supervisor_kill", "nan_gains", "slow_solve", "sensor_dropout",
         "bad_task", "goal_jump", "operator_lqr"]
# On two hosts, the link's faults too.
LINK_KINDS = ["link_cut", "link_loss"]
# The faults whose handling leaves MPC mode (the RT loop falls back); the others must not, but link_loss may.
LEAVES_MPC = {"mpc_kill", "mpc_stop", "nan_gains", "slow_solve", "sensor_dropout", "operator_lqr", "link_cut"}
LOSS_PERCENT = [5, 10, 20]
# The prefix of the two hosts' network namespaces (deploy/two_hosts.sh), not the tests' "amc".
NETNS = "amcsoak"
MPC_INJECT = "nan-gains@usr1:0.3,slow-solve@usr2:300:1"
DROPOUT_S = 0.08
RECOVERY_LIMIT_S = 10.0
GOAL_LIMIT_S = 20.0
GOAL_REACHED_M = 0.05
SAMPLE_EVERY_S = 10.0
# RSS growth is judged after this much of a process's life (start-up allocates).
SETTLE_S = 120.0
RSS_GROWTH_LIMIT = 0.05
ROBOT_SIDE = {"sim", "rt_loop"}
COMPONENTS = {"sim": "amc-sim", "rt_loop": "amc-rt-loop", "mpc": "amc-mpc", "supervisor": "amc-supervisor",
              "estimator": "amc-estimator"}
BAD_TASKS = [
    ("out_of_range", '[task]\nname = "bad"\n[horizon]\ngain_s_per_m = 1.5\nmax_s = 9.0\n'),
    ("syntax", '[task]\nname = "bad"\n[horizon\ngain_s_per_m = 1.5\n'),
    ("unknown_key", '[task]\nname = "bad"\nhorizon_gain = 2\n'),
    ("wrong_type", '[task]\nname = "bad"\n[horizon]\ngain_s_per_m = "fast"\n'),
]
STAMP = re.compile(r"(\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}\.\d+)Z")
RT_MODE = re.compile(r"amc-rt-loop +(?:INFO|WARN) +mode (MPC|LQR|HOLD)(?! requested)")


def utc_ns(text):
    """ns since the epoch of the ISO stamp 2026-12-21T13:56:21.036 (UTC)."""
    day, clock = text.split("T")
    y, mo, d = map(int, day.split("-"))
    h, mi, s = clock.split(":")
    whole, _, frac = s.partition(".")
    secs = calendar.timegm((y, mo, d, int(h), int(mi), int(whole), 0, 0, 0))
    return secs * 1_000_000_000 + int((frac + "000000000")[:9])


def percentile(values, p):
    if not values:
        return None
    v = sorted(values)
    k = (len(v) - 1) * p / 100.0
    lo, hi = math.floor(k), math.ceil(k)
    return v[lo] + (v[hi] - v[lo]) * (k - lo)


class System:
    """The system under amc-launch on a robot name and DDS domain of its own, and its monitor. On one host
    (config/system.toml), or on two (config/two_hosts/: network namespaces joined by a veth pair, made with
    deploy/two_hosts.sh): the robot's (sim, RT loop, and the monitor beside them) and the planner's (MPC,
    supervisor, estimator, and amc-ctl, the operator's)."""

    def __init__(self, root, bin_dir, out, domain, two_hosts=False):
        self.root, self.bin, self.out = root, bin_dir, out
        self.robot = f"soak_{os.getpid()}"
        cfg = os.path.join(root, "config")
        if two_hosts:
            self.hosts = [
                {"name": "robot", "source": os.path.join(cfg, "two_hosts/robot.toml"), "netns": f"{NETNS}-robot"},
                {"name": "planner", "source": os.path.join(cfg, "two_hosts/planner.toml"),
                 "netns": f"{NETNS}-planner"}]
        else:
            self.hosts = [{"name": "", "source": os.path.join(cfg, "system.toml"), "netns": None}]
        for h in self.hosts:
            stem = h["name"] or "system"
            h["file"] = os.path.join(out, f"{stem}.toml")
            h["log"] = os.path.join(out, f"{h['name']}.log" if h["name"] else "launch.log")
            h["launcher"] = None
            self.write_system_file(h, domain)
        self.monitor = None
        self.two_hosts = two_hosts

    def write_system_file(self, host, domain):
        cfg = os.path.join(self.root, "config")
        text = open(host["source"]).read()
        text = re.sub(r'(?m)^robot = .*', f'robot = "{self.robot}"', text)
        text = re.sub(r'(?m)^domain_id = .*', f'domain_id = {domain}', text)
        text = re.sub(r'(?m)^profiles_file = .*', f'profiles_file = "{cfg}/dds/profiles.xml"', text)
        text = re.sub(r'(?m)^robot_file = .*', f'robot_file = "{cfg}/robots/rezero.toml"', text)
        # The soak pushes; no scenario. The MPC and the sim get their signal-armed faults.
        text = re.sub(r',\s*"--scenario", "\{config_dir\}/[./a-z_]*scenarios/[a-z_]+\.toml"', "", text)
        if "--scenario" in text:
            raise SystemExit(f"soak: could not take the scenario out of {host['source']}")
        text = text.replace("{config_dir}", os.path.dirname(host["source"]))
        if 'name = "mpc"' in text:
            text = add_args(text, "mpc", ["--inject", MPC_INJECT])
        if 'name = "sim"' in text:
            text = add_args(text, "sim", ["--sensor-dropout-s", str(DROPOUT_S)])
        with open(host["file"], "w") as f:
            f.write(text)

    def host(self, name):
        """The host a component (or "robot", "planner") runs on; the only one on one host."""
        if not self.two_hosts:
            return self.hosts[0]
        robot_side = name in ("robot", "sim", "rt_loop", "monitor")
        return self.hosts[0] if robot_side else self.hosts[1]

    def on(self, host, argv):
        return argv if host["netns"] is None else ["ip", "netns", "exec", host["netns"], *argv]

    def start(self):
        if self.two_hosts:
            two_hosts_sh(self.root, "two_hosts_up " + NETNS)
        for h in reversed(self.hosts):  # the planner's first: the robot's RT loop waits in LQR for schedules
            h["launcher"] = subprocess.Popen(self.on(h, [os.path.join(self.bin, "amc-launch"), "--config", h["file"]]),
                                             stdout=open(h["log"], "w"), stderr=subprocess.STDOUT)
        robot = self.host("monitor")
        self.monitor = subprocess.Popen(self.on(robot, [
            os.path.join(self.bin, "amc-monitor"), "summary", "--system", robot["file"], "--robot",
            os.path.join(self.root, "config/robots/rezero.toml"), "--json", os.path.join(self.out, "summary.json"),
            "--csv", os.path.join(self.out, "csv"), "--quiet"]),
            stdout=open(os.path.join(self.out, "monitor.log"), "w"), stderr=subprocess.STDOUT)

    def launchers(self):
        """(launch, proc) on one host; (launch@robot, proc), (launch@planner, proc) on two."""
        return [("launch@" + h["name"] if h["name"] else "launch", h["launcher"]) for h in self.hosts
                if h["launcher"] is not None]

    def ended(self):
        """A launcher that ended while it should run: (name, status), or None."""
        for name, proc in self.launchers():
            if proc.poll() is not None:
                return name, proc.returncode
        return None

    def log_text(self):
        return "".join(open(h["log"], errors="replace").read() for h in self.hosts)

    def stop(self):
        """The monitor first (it writes its summary), then the planner's launcher (the MPC before the RT loop)."""
        status = {}
        procs = [("monitor", self.monitor)] + list(reversed(self.launchers()))
        for name, proc in procs:
            if proc is None:
                continue
            proc.send_signal(signal.SIGINT)
            try:
                status[name] = proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
                status[name] = "killed after 30 s"
        self.monitor = None
        for h in self.hosts:
            h["launcher"] = None
        return status

    def kill_all(self, remove_segments=False):
        """Kills whatever still runs; remove_segments (a run that did not finish): also the robot's shared
        memory, which the killed components could not remove (a finished run judges what is left)."""
        for _, proc in [("monitor", self.monitor)] + self.launchers():
            if proc is not None and proc.poll() is None:
                proc.kill()
        for pid in self.pids().values():
            for p in pid:
                try:
                    os.kill(p, signal.SIGCONT)
                    os.kill(p, signal.SIGKILL)
                except ProcessLookupError:
                    pass
        if self.two_hosts:
            two_hosts_sh(self.root, f"two_hosts_prefix={NETNS}; two_hosts_down")
        for name in os.listdir("/dev/shm") if remove_segments else []:
            if name.startswith(f"amc_{self.robot}_"):
                os.remove(os.path.join("/dev/shm", name))

    def pids(self):
        """Every component's processes (name -> [pid]), from their command lines."""
        found = {name: [] for name in COMPONENTS}
        files = [h["file"].encode() for h in self.hosts]
        for entry in os.listdir("/proc"):
            if not entry.isdigit():
                continue
            try:
                argv = open(f"/proc/{entry}/cmdline", "rb").read().split(b"\0")
            except OSError:
                continue
            if len(argv) < 3 or not any(f in argv for f in files):
                continue
            exe = os.path.basename(argv[0].decode(errors="replace"))
            for name, binary in COMPONENTS.items():
                if exe == binary:
                    found[name].append(int(entry))
        return found

    def pid(self, name):
        p = self.pids()[name]
        return p[0] if p else None

    def ctl(self, *args, timeout=3.0):
        h = self.host("operator")
        return subprocess.Popen(self.on(h, [os.path.join(self.bin, "amc-ctl"), "--system", h["file"], "--timeout",
                                            str(timeout), *args]),
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def link(self, up):
        """The link at the robot's end up or down (two hosts only)."""
        subprocess.run(["ip", "-n", f"{NETNS}-robot", "link", "set", f"{NETNS}-r", "up" if up else "down"],
                       check=True)

    def loss(self, percent):
        """percent % of the frames lost at both ends of the link from now; 0: none (two hosts only)."""
        two_hosts_sh(self.root, f"two_hosts_prefix={NETNS}; " +
                     (f"two_hosts_loss {percent}" if percent else "two_hosts_loss_off"))


def two_hosts_sh(root, command):
    """One of deploy/two_hosts.sh's functions (the namespaces, the link, its loss), in bash."""
    subprocess.run(["bash", "-c", f'set -e; source "{root}/deploy/two_hosts.sh"; {command}'], check=True)


def add_args(text, component, extra):
    """Appends args to one [[launch.component]]'s args list."""
    block = text.index(f'name = "{component}"')
    end = text.index("]", text.index("args", block))
    return text[:end] + "".join(f', "{a}"' for a in extra) + text[end:]


def proc_sample(pid):
    try:
        rss = None
        for line in open(f"/proc/{pid}/status"):
            if line.startswith("VmRSS:"):
                rss = int(line.split()[1])
        return rss, len(os.listdir(f"/proc/{pid}/fd"))
    except OSError:
        return None, None


def plan(seed, faults, gaps=(15.0, 45.0), kinds=KINDS):
    """The run's faults (kind, gap before it, its parameters) and the push times, from the seed alone."""
    rng = random.Random(seed)
    deck, out = [], []
    for _ in range(faults):
        if not deck:
            deck = list(kinds)
            rng.shuffle(deck)
        kind = deck.pop()
        p = {}
        if kind == "mpc_stop":
            p["stop_s"] = round(rng.uniform(0.5, 3.0), 2)
        elif kind == "operator_lqr":
            p["lqr_s"] = round(rng.uniform(1.0, 4.0), 2)
        elif kind == "goal_jump":
            r, a = rng.uniform(0.2, 1.0), rng.uniform(0, 2 * math.pi)
            p["goal"] = [round(r * math.cos(a), 3), round(r * math.sin(a), 3)]
        elif kind == "bad_task":
            p["file"] = rng.choice(BAD_TASKS)[0]
        elif kind == "link_cut":
            p["cut_s"] = round(rng.uniform(0.5, 3.0), 2)
        elif kind == "link_loss":
            p["percent"], p["loss_s"] = rng.choice(LOSS_PERCENT), round(rng.uniform(3.0, 6.0), 2)
        out.append({"kind": kind, "gap_s": round(rng.uniform(*gaps), 2), "params": p})
    total = 10.0 + sum(f["gap_s"] for f in out) + 15.0
    pushes, t = [], 5.0
    while t < total:
        t += rng.uniform(3.0, 10.0)
        a, m = rng.uniform(0, 2 * math.pi), rng.uniform(0.3, 1.5)
        pushes.append({"t_s": round(t, 2), "rates": [round(m * math.cos(a), 3), round(m * math.sin(a), 3)]})
    return out, pushes


def read_log(path):
    """The launch log's lines with their stamps (ns since the epoch): (ns, tick_ns, text)."""
    out = []
    for line in open(path, errors="replace"):
        stamps = STAMP.findall(line)
        if stamps:
            out.append((utc_ns(stamps[0]), utc_ns(stamps[-1]), line.rstrip("\n")))
    return out


def read_states(csv_dir):
    """(monotonic ns, x, y, tilt) of every state the monitor saw."""
    rows = []
    with open(os.path.join(csv_dir, "state.csv")) as f:
        head = f.readline().strip().split(",")
        ix, iy, it = head.index("x_m"), head.index("y_m"), head.index("tilt_rad")
        for line in f:
            v = line.split(",")
            try:
                rows.append((int(v[0]), float(v[ix]), float(v[iy]), float(v[it])))
            except (ValueError, IndexError):
                pass
    return rows


def first(lines, t0, t1, pattern):
    rx = re.compile(pattern)
    for ns, tick, text in lines:
        if t0 <= ns < t1 and rx.search(text):
            return ns
    return None


def analyse_fault(f, nxt_ns, lines, states):
    """Fills f's figures (s after the fault) from the log and the states; says whether it survived."""
    t = f["at_ns"]
    window_end = min(nxt_ns, t + int(30e9))
    rt = [(tick, m.group(1)) for ns, tick, text in lines if t <= ns < window_end
          for m in [RT_MODE.search(text)] if m]
    kind = f["kind"]
    det_pattern = {
        "mpc_kill": r"amc-launch +WARN +mpc \(pid \d+\) failed|amc-rt-loop .*mode LQR|amc-supervisor +WARN +mode LQR",
        "mpc_stop": r"amc-rt-loop .*mode LQR|amc-supervisor +WARN +mode LQR",
        "supervisor_kill": r"amc-launch +WARN +supervisor \(pid \d+\) failed",
        "nan_gains": r"amc-rt-loop .*mode LQR|amc-supervisor +WARN",
        "slow_solve": r"amc-supervisor +WARN +mode LQR|amc-rt-loop .*mode LQR",
        "sensor_dropout": r"amc-rt-loop .*mode HOLD",
        "bad_task": r"amc-supervisor +WARN +task file refused",
        "goal_jump": r"amc-supervisor +INFO +goal \(",
        "operator_lqr": r"amc-rt-loop +INFO +mode LQR requested by amc-ctl",
        "link_cut": r"amc-rt-loop .*mode LQR|amc-rt-loop +WARN",
        # Some loss goes unnoticed: a lost state or schedule is replaced by the next.
        "link_loss": r"amc-rt-loop .*mode (LQR|HOLD)|amc-[a-z-]+ +WARN",
    }[kind]
    det = first(lines, t, window_end, det_pattern)
    f["detection_s"] = None if det is None else (det - t) / 1e9
    fallback = next((tick for tick, mode in rt if mode in ("LQR", "HOLD")), None)
    f["fallback_s"] = None if fallback is None else (fallback - t) / 1e9
    back = None
    if fallback is not None:
        back = next((tick for tick, mode in rt if mode == "MPC" and tick > fallback), None)
    problems = []
    if kind == "link_loss":
        # The RT loop may leave MPC mode while frames are lost; it must be back in MPC mode, for good, within
        # the recovery limit after the loss ended.
        loss_end = t + int(f["params"]["loss_s"] * 1e9)
        by = loss_end + int(RECOVERY_LIMIT_S * 1e9)
        modes = [(tick, mode) for tick, mode in rt if tick <= by]
        if fallback is not None and fallback > loss_end + int(1e9):
            fallback = None  # after the loss: not its doing (an unprovoked one is counted as such)
            f["fallback_s"] = None
        f["recovery_s"] = None
        if fallback is not None:
            last_fallback = max(tick for tick, mode in modes if mode in ("LQR", "HOLD"))
            back = next((tick for tick, mode in modes if mode == "MPC" and tick > last_fallback), None)
            f["recovery_s"] = None if back is None else (back - t) / 1e9
            if back is None:
                problems.append(f"not in MPC mode {RECOVERY_LIMIT_S:.0f} s after the loss ended")
    elif kind in LEAVES_MPC:
        if fallback is None:
            problems.append("the RT loop never left MPC mode")
        if back is None:
            problems.append("MPC mode never came back")
        f["recovery_s"] = None if back is None else (back - t) / 1e9
        if back is not None and (back - t) / 1e9 > RECOVERY_LIMIT_S:
            problems.append(f"MPC mode back only after {(back - t) / 1e9:.1f} s")
    else:
        # Until when the fault could act on the mode: it must not.
        quiet_until = t + int(3e9) if det is None else det + int(1e9)
        if kind == "supervisor_kill":
            # Recovered when the restarted supervisor has heard the MPC healthy (its watchdog's first "mode MPC").
            restart = first(lines, t, window_end, r"amc-launch +INFO +supervisor \(pid \d+\) ready")
            heard = first(lines, t, window_end, r"amc-supervisor +INFO +mode MPC: ")
            f["restart_s"] = None if restart is None else (restart - t) / 1e9
            f["recovery_s"] = None if heard is None else (heard - t) / 1e9
            if restart is None:
                problems.append("the supervisor was not restarted")
            elif heard is None:
                problems.append("the restarted supervisor never heard the MPC healthy")
            else:
                quiet_until = heard + int(1e9)
                if f["recovery_s"] > RECOVERY_LIMIT_S:
                    problems.append(f"the restarted supervisor heard the MPC only after {f['recovery_s']:.1f} s")
        elif kind == "bad_task":
            f["recovery_s"] = 0.0
            if not f.get("ctl_ok"):
                problems.append("amc-ctl task: " + f.get("ctl_detail", "no answer"))
        elif kind == "goal_jump":
            gx, gy = f["params"]["goal"]
            reached = None
            for mono, x, y, _ in states:
                if mono >= f["at_mono_ns"] and mono < f["at_mono_ns"] + (window_end - t) and \
                        math.hypot(x - gx, y - gy) < GOAL_REACHED_M:
                    reached = mono
                    break
            f["recovery_s"] = None if reached is None else (reached - f["at_mono_ns"]) / 1e9
            if not f.get("ctl_ok"):
                problems.append("amc-ctl goal: " + f.get("ctl_detail", "no answer"))
            if reached is None:
                problems.append(f"the ball never came within {GOAL_REACHED_M} m of the goal")
            else:
                quiet_until = t + (reached - f["at_mono_ns"])
                if f["recovery_s"] > GOAL_LIMIT_S:
                    problems.append(f"at the goal only after {f['recovery_s']:.1f} s")
        # Leaving MPC mode here is not what the fault asks for, but it is what the system does about a real
        # problem (e.g. the MPC's statuses late at the supervisor): counted and shown, not a failure.
        f["unexpected_fallback"] = None
        if fallback is not None and fallback < quiet_until:
            reason = next((text for ns, tick, text in lines if tick == fallback and RT_MODE.search(text)), "")
            # "mode LQR" alone: the reason is the request's, logged just before.
            request = [text for ns, tick, text in lines
                       if fallback - int(50e6) <= ns <= fallback + int(5e6) and " requested by " in text]
            if request and not re.search(r"mode \w+:", reason):
                reason = request[-1]
            f["unexpected_fallback"] = re.sub(r" \(tick at .*\)", "", reason[reason.find("mode "):])[:120]
        f["fallback_s"] = None  # none expected; an unexpected one is above
        f["quiet_until_s"] = (quiet_until - t) / 1e9
    if f.get("problems_at_injection"):
        problems.append(f["problems_at_injection"])
    if f["detection_s"] is None and kind != "link_loss":
        problems.append("no component's log noticed it")
    # The tilt from the fault until 2 s after its recovery (or the window's end).
    end_mono = f["at_mono_ns"] + (window_end - t)
    if f.get("recovery_s") is not None:
        end_mono = min(end_mono, f["at_mono_ns"] + int((f["recovery_s"] + 2.0) * 1e9))
    tilts = [tilt for mono, _, _, tilt in states if f["at_mono_ns"] <= mono <= end_mono]
    f["max_tilt_rad"] = max(tilts) if tilts else None
    if not tilts:
        problems.append("no state recorded over it")
    f["problems"] = problems
    f["survived"] = not problems
    return f


def run(args):
    # SIGTERM as Ctrl-C: the processes are killed and the namespaces removed on the way out.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    os.makedirs(args.out, exist_ok=True)
    out = os.path.abspath(args.out)
    gaps = tuple(float(g) for g in args.gaps.split(","))
    n_faults = max(1, round(args.minutes * 60 / (sum(gaps) / 2)))
    kinds = KINDS + LINK_KINDS if args.two_hosts else KINDS
    faults, pushes = plan(args.seed, n_faults, gaps, kinds)
    shm_before = set(os.listdir("/dev/shm"))
    system = System(os.path.abspath(args.root), os.path.abspath(args.bin), out, args.domain, args.two_hosts)
    for name, text in BAD_TASKS:
        with open(os.path.join(out, f"bad_task_{name}.toml"), "w") as f:
            f.write(text)
    print(f"soak: {'two hosts (' + NETNS + '-robot, ' + NETNS + '-planner), ' if args.two_hosts else ''}"
          f"{n_faults} faults, seed {args.seed}, about {(25 + sum(f['gap_s'] for f in faults)) / 60:.1f} min; "
          f"in {out}", flush=True)
    samples, pending, done = [], [], []
    t_start = time.monotonic()
    system.start()
    verdict = {}
    finished = False
    try:
        # Start-up: the supervisor hands the robot to the MPC.
        deadline = time.monotonic() + 30
        while "mode MPC requested by supervisor" not in system.log_text():
            if time.monotonic() > deadline or system.ended():
                raise RuntimeError("the MPC never took charge: " + system.log_text()[-3000:])
            time.sleep(0.2)
        t0 = time.monotonic() + 10.0
        events = []
        t = t0
        for f in faults:
            t += f["gap_s"]
            f["planned_s"] = round(t - t0, 2)
            events.append((t, "fault", f))
        t_end = t + 15.0
        for p in pushes:
            if t0 - 5 + p["t_s"] < t_end:
                events.append((t0 - 5 + p["t_s"], "push", p))
        next_sample = time.monotonic()
        events.sort(key=lambda e: e[0])
        count = 0
        while events or time.monotonic() < t_end:
            now = time.monotonic()
            if now >= next_sample:
                pids = system.pids()
                row = {"t_s": round(now - t_start, 1), "procs": {}}
                for name, plist in pids.items():
                    for pid in plist:
                        rss, fds = proc_sample(pid)
                        if rss is not None:
                            row["procs"][f"{name}:{pid}"] = [rss, fds]
                for name, proc in system.launchers() + [("monitor", system.monitor)]:
                    rss, fds = proc_sample(proc.pid)
                    if rss is not None:
                        row["procs"][f"{name}:{proc.pid}"] = [rss, fds]
                samples.append(row)
                next_sample += SAMPLE_EVERY_S
            # Finished amc-ctl calls and timed follow-ups.
            for item in pending[:]:
                when, action = item
                if now >= when:
                    action()
                    pending.remove(item)
            if system.ended():
                raise RuntimeError("amc-launch (%s) ended with status %s" % system.ended())
            if events and now >= events[0][0]:
                _, what, e = events.pop(0)
                if what == "push":
                    system.ctl("push", str(e["rates"][0]), str(e["rates"][1]))
                else:
                    count += 1
                    inject(system, e, pending, out)
                    print(f"  {count:3d}/{n_faults} {time.monotonic() - t0:7.1f} s  {e['kind']} {e['params'] or ''}",
                          flush=True)
                    done.append(e)
                continue
            time.sleep(0.02)
        for when, action in sorted(pending, key=lambda p: p[0]):
            action()
        time.sleep(2.0)
        verdict["stop"] = system.stop()
        finished = True
    finally:
        system.kill_all(remove_segments=not finished)
    verdict["duration_s"] = round(time.monotonic() - t_start, 1)
    left = sorted(set(os.listdir("/dev/shm")) - shm_before)
    verdict["amc_segments_left"] = [n for n in left if n.startswith(f"amc_{system.robot}_")]
    # A participant's segment and lock file (one per process: a leak when left); the port files are one per
    # port number, reused by the next participant on that port.
    verdict["fastdds_segments_left"] = [n for n in left if "fastrtps" in n and "fastrtps_port" not in n]
    verdict["fastdds_ports_left"] = [n for n in left if "fastrtps_port" in n]
    result = {"seed": args.seed, "minutes": args.minutes, "gaps": list(gaps), "faults": done, "pushes": len(pushes),
              "samples": samples, "verdict": verdict, "setup": "two_hosts" if args.two_hosts else "one_host",
              "kinds": kinds, "logs": [os.path.basename(h["log"]) for h in system.hosts]}
    return finish(out, result)


def finish(out, result):
    """Measures every fault from the run's files, judges the run, writes soak.json and matrix.md."""
    lines = sorted(x for log in result.get("logs", ["launch.log"]) for x in read_log(os.path.join(out, log)))
    states = read_states(os.path.join(out, "csv"))
    summary = json.load(open(os.path.join(out, "summary.json")))
    done, verdict = result["faults"], result["verdict"]
    for i, f in enumerate(done):
        nxt = done[i + 1]["at_ns"] if i + 1 < len(done) else f["at_ns"] + int(60e9)
        analyse_fault(f, nxt, lines, states)
    verdict["unprovoked_fallbacks"] = unprovoked(done, lines)
    verdict.update(resources(result["samples"]))
    for key in ("falls", "nonfinite_torques", "max_tilt_rad", "restarts"):
        verdict[key] = summary.get(key)
    result["summary"] = summary
    problems = judge(result)
    result["problems"] = problems
    with open(os.path.join(out, "soak.json"), "w") as f:
        json.dump(result, f, indent=1)
    text = matrix(result)
    with open(os.path.join(out, "matrix.md"), "w") as f:
        f.write(text)
    print(text)
    if problems:
        print("soak: FAILED:\n  " + "\n  ".join(problems))
        return 1
    print("soak: passed")
    return 0


def unprovoked(faults, lines):
    """The RT loop's departures from MPC mode that no fault explains: after the
    start-up's first MPC mode and outside every fault's span (from it to its
    recovery, or the end of its quiet span, plus 0.5 s). With their reasons."""
    spans = []
    for f in faults:
        if f["kind"] == "link_loss":
            end = max(f["params"]["loss_s"], f.get("recovery_s") or 0.0)
        else:
            end = f.get("recovery_s") if f["kind"] in LEAVES_MPC else f.get("quiet_until_s")
        spans.append((f["at_ns"], f["at_ns"] + int(((end if end is not None else 10.0) + 0.5) * 1e9)))
    started = None
    out = []
    previous = None
    for ns, tick, text in lines:
        if re.search(r"amc-launch +INFO +received SIG", text):
            break  # the stop: the MPC goes before the RT loop
        m = RT_MODE.search(text)
        if not m:
            continue
        mode = m.group(1)
        was, previous = previous, mode
        if started is None:
            started = mode == "MPC" or None
            continue
        # One per departure from MPC mode (a HOLD followed by an LQR is one).
        if mode == "MPC" or was != "MPC" or any(a <= tick < b for a, b in spans):
            continue
        out.append(text[text.index("mode "):][:160])
    return out


def inject(system, f, pending, out):
    """Does fault f now; follow-ups (SIGCONT, mode mpc, amc-ctl's answer) go to pending."""
    f["at_ns"] = time.time_ns()
    f["at_mono_ns"] = time.monotonic_ns()
    kind, p = f["kind"], f["params"]
    now = time.monotonic()

    def send(name, sig):
        pid = system.pid(name)
        if pid is None:
            f["problems_at_injection"] = f"no {name} process"
            return None
        os.kill(pid, sig)
        return pid

    if kind == "mpc_kill":
        send("mpc", signal.SIGKILL)
    elif kind == "supervisor_kill":
        send("supervisor", signal.SIGKILL)
    elif kind == "mpc_stop":
        pid = send("mpc", signal.SIGSTOP)
        if pid is not None:
            pending.append((now + p["stop_s"], lambda: os.kill(pid, signal.SIGCONT)))
    elif kind == "nan_gains":
        send("mpc", signal.SIGUSR1)
    elif kind == "slow_solve":
        send("mpc", signal.SIGUSR2)
    elif kind == "sensor_dropout":
        send("sim", signal.SIGUSR1)
    elif kind == "operator_lqr":
        first_call = system.ctl("mode", "lqr")
        pending.append((now + p["lqr_s"], lambda: system.ctl("mode", "mpc")))
        pending.append((now + 5.0, lambda: answer(f, first_call, 0)))
    elif kind == "bad_task":
        call = system.ctl("task", os.path.join(out, f"bad_task_{p['file']}.toml"))
        pending.append((now + 5.0, lambda: answer(f, call, 1, r"bad_task_[a-z_]+\.toml:\d+:\d+: ")))
    elif kind == "goal_jump":
        call = system.ctl("goal", str(p["goal"][0]), str(p["goal"][1]))
        pending.append((now + 5.0, lambda: answer(f, call, 0)))
    elif kind == "link_cut":
        system.link(up=False)
        pending.append((now + p["cut_s"], lambda: system.link(up=True)))
    elif kind == "link_loss":
        system.loss(p["percent"])
        pending.append((now + p["loss_s"], lambda: system.loss(0)))


def answer(f, call, expected, pattern=None):
    """Whether an amc-ctl call ended as expected (its exit status, and pattern in its stderr)."""
    try:
        outs, errs = call.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        call.kill()
        f["ctl_ok"], f["ctl_detail"] = False, "no answer within 15 s"
        return
    ok = call.returncode == expected and (pattern is None or re.search(pattern, errs))
    f["ctl_ok"] = bool(ok)
    f["ctl_detail"] = f"exit {call.returncode}: {(errs or outs).strip()[:300]}"


def resources(samples):
    """Per process: RSS growth after SETTLE_S of its life, fd counts over the same span. The launcher
    holds two pipes per running component, so its count is judged less those."""
    series = {}
    for row in samples:
        for key, (rss, fds) in row["procs"].items():
            if key.startswith("launch"):
                host = key.split(":")[0].partition("@")[2]
                fds -= 2 * sum(1 for k in row["procs"] if k.split(":")[0] in COMPONENTS and
                               (not host or (k.split(":")[0] in ROBOT_SIDE) == (host == "robot")))
            series.setdefault(key, []).append((row["t_s"], rss, fds))
    out = {}
    for key, s in series.items():
        t_first = s[0][0]
        settled = [x for x in s if x[0] - t_first >= SETTLE_S]
        entry = {"samples": len(s), "rss_kb_first": s[0][1], "rss_kb_last": s[-1][1],
                 "fds_min": min(x[2] for x in s), "fds_max": max(x[2] for x in s)}
        if len(settled) >= 2:
            base = settled[0][1]
            entry["rss_growth"] = (max(x[1] for x in settled) - base) / base
            entry["settled_fds"] = sorted({x[2] for x in settled})
            # A leak is an increase that lasts: the last samples against the first settled one. (A sample
            # can catch the launcher between forking a restarted component and its exec: two pipes more.)
            entry["fd_growth"] = min(x[2] for x in settled[-3:]) - settled[0][2]
        out[key] = entry
    return {"processes": out}


def judge(result):
    v, problems = result["verdict"], []
    if v.get("falls"):
        problems.append(f"{v['falls']} falls")
    if v.get("nonfinite_torques"):
        problems.append(f"{v['nonfinite_torques']} non-finite torques")
    for f in result["faults"]:
        if not f["survived"]:
            problems.append(f"fault {f['kind']} at {f['planned_s']} s: " + "; ".join(f["problems"]))
    for key, e in v["processes"].items():
        # The monitor is the measuring instrument, not a component: its summary keeps every solve time and
        # prediction error for exact medians (about 1 MB a minute at 200 Hz), by design.
        if key.startswith("monitor:"):
            continue
        if e.get("rss_growth") is not None and e["rss_growth"] > RSS_GROWTH_LIMIT:
            problems.append(f"{key}: RSS grew {100 * e['rss_growth']:.1f} % after its first {SETTLE_S:.0f} s")
        if e.get("fd_growth") is not None and e["fd_growth"] > 0:
            problems.append(f"{key}: open file descriptors from {e['settled_fds'][0]} to {e['settled_fds'][-1]}, "
                            f"{e['fd_growth']:+d} at the end")
    if v["amc_segments_left"] or v["fastdds_segments_left"]:
        problems.append("shared memory left: " + " ".join(v["amc_segments_left"] + v["fastdds_segments_left"]))
    stop = v.get("stop", {})
    launchers = {k: x for k, x in stop.items() if k.startswith("launch")}
    if not launchers:
        problems.append("no amc-launch was stopped")
    for name, status in launchers.items():
        if status != 0:
            problems.append(f"amc-launch's exit ({name}): {status}")
    return problems


def fmt(x, digits=3):
    return "–" if x is None else f"{x:.{digits}f}"


def matrix(result):
    by = {}
    for f in result["faults"]:
        by.setdefault(f["kind"], []).append(f)
    v = result["verdict"]
    where = "two hosts, the link's faults too" if result.get("setup") == "two_hosts" else "one host"
    lines = [f"Soak ({where}): seed {result['seed']}, {len(result['faults'])} faults and {result['pushes']} pushes over "
             f"{v['duration_s'] / 60:.1f} min; falls {v['falls']}, non-finite torques {v['nonfinite_torques']}, "
             f"max tilt {fmt(v['max_tilt_rad'])} rad, {v['restarts']} restarts.",
             "",
             "| fault | trials | survived | detection p50 / p99 (s) | fallback p50 / p99 (s) | recovery p50 / p99 (s) "
             "| max tilt (rad) |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for kind in result.get("kinds", KINDS):
        fs = by.get(kind, [])
        if not fs:
            continue

        def pair(key):
            vals = [f[key] for f in fs if f.get(key) is not None]
            return f"{fmt(percentile(vals, 50))} / {fmt(percentile(vals, 99))}" if vals else "–"
        tilt = max((f["max_tilt_rad"] for f in fs if f.get("max_tilt_rad") is not None), default=None)
        unexpected = sum(1 for f in fs if f.get("unexpected_fallback"))
        if kind in LEAVES_MPC:
            fallback = pair('fallback_s')
        elif kind == "link_loss":
            fell = sum(1 for f in fs if f.get("fallback_s") is not None)
            fallback = f"{fell} of {len(fs)} left MPC" + (f": {pair('fallback_s')}" if fell else "")
        else:
            fallback = "none (stays in MPC)" if not unexpected else f"{unexpected} unexpected"
        lines.append(f"| {kind} | {len(fs)} | {sum(f['survived'] for f in fs)} | {pair('detection_s')} | "
                     f"{fallback} | {pair('recovery_s')} | {fmt(tilt)} |")
    lines.append("")
    lines.append("Every process, sampled every 10 s (a restarted component is a new process; the monitor, the "
                 "measuring instrument, keeps every solve time for its exact medians and is not judged):")
    lines.append("")
    lines.append("| process | samples | RSS first → last (MB) | RSS growth after 2 min | open fds |")
    lines.append("|---|---:|---:|---:|---:|")
    for key, e in sorted(v["processes"].items()):
        growth = "–" if e.get("rss_growth") is None else f"{100 * e['rss_growth']:+.1f} %"
        fds = f"{e['fds_min']}" if e["fds_min"] == e["fds_max"] else f"{e['fds_min']}–{e['fds_max']}"
        if key.startswith("launch"):
            fds += " + 2 per component"
        lines.append(f"| {key.split(':')[0]} (pid {key.split(':')[1]}) | {e['samples']} | "
                     f"{e['rss_kb_first'] / 1024:.1f} → {e['rss_kb_last'] / 1024:.1f} | {growth} | {fds} |")
    lines.append("")
    for f in result["faults"]:
        if f.get("unexpected_fallback"):
            lines.append(f"Unexpected fallback: {f['kind']} at {f['planned_s']} s: {f['unexpected_fallback']}, "
                         f"{f.get('quiet_until_s', 0):.2f} s quiet span.")
    unprov = v.get("unprovoked_fallbacks", [])
    lines.append(f"Fallbacks no fault explains: {len(unprov)}" + (": " + "; ".join(sorted(set(
        re.sub(r" \(tick at .*\)", "", u) for u in unprov))) if unprov else "") + ".")
    lines.append("")
    lines.append(f"Shared memory left: {len(v['amc_segments_left'])} AMC segments; "
                 f"{len(v['fastdds_segments_left'])} Fast DDS participant segments (amc-launch removes those of the "
                 f"components killed); {len(v.get('fastdds_ports_left', []))} new Fast DDS port files (one per port "
                 f"number, kept by Fast DDS after a process that had the port open was killed, and reused by the next "
                 f"participant on that port).")
    return "\n".join(lines) + "\n"


README_MARKERS = {
    "one_host": ("<!-- soak matrix: begin (written by deploy/amc soak --readme from its soak.json) -->",
                 "<!-- soak matrix: end -->"),
    "two_hosts": ("<!-- soak matrix, two hosts: begin (written by deploy/amc soak --two-hosts --readme from its "
                  "soak.json) -->", "<!-- soak matrix, two hosts: end -->"),
}


def write_readme(result, path):
    """Puts the matrix of a run between the README's two markers for its setup (one host, two hosts)."""
    begin, end = README_MARKERS[result.get("setup", "one_host")]
    text = open(path).read()
    if begin not in text or end not in text:
        print(f"soak: {path} has no fault-matrix markers ({begin} ... {end})", file=sys.stderr)
        return 1
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    with open(path, "w") as f:
        f.write(head + begin + "\n" + matrix(result) + end + tail)
    return 0


def main():
    ap = argparse.ArgumentParser(description="AMC's chaos soak (see the module's text).")
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run")
    r.add_argument("--root", required=True)
    r.add_argument("--bin", required=True)
    r.add_argument("--out", required=True)
    r.add_argument("--minutes", type=float, default=30.0)
    r.add_argument("--seed", type=int, default=1)
    r.add_argument("--domain", type=int, default=153)
    r.add_argument("--gaps", default="15,45", help="MIN,MAX s between two faults (default 15,45)")
    r.add_argument("--two-hosts", action="store_true",
                   help="the two-host system (network namespaces; needs root), with link cuts and loss")
    m = sub.add_parser("matrix")
    m.add_argument("json")
    w = sub.add_parser("readme")
    w.add_argument("json")
    w.add_argument("readme")
    a = sub.add_parser("analyse")
    a.add_argument("dir")
    args = ap.parse_args()
    if args.command == "matrix":
        print(matrix(json.load(open(args.json))), end="")
        return 0
    if args.command == "readme":
        return write_readme(json.load(open(args.json)), args.readme)
    if args.command == "analyse":
        out = os.path.abspath(args.dir)
        return finish(out, json.load(open(os.path.join(out, "soak.json"))))
    if not (0 < args.minutes <= 24 * 60):
        ap.error("--minutes must be in (0, 1440]")
    if args.two_hosts and os.geteuid() != 0:
        ap.error("--two-hosts makes network namespaces: run as root")
    return run(args)


if __name__ == "__main__":
    sys.exit(main())
