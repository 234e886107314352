#!/usr/bin/python3
"""Where control breaks on the MuJoCo plant: a scenario run on the simulated
clock (amc-experiment --plant mujoco) while one thing at a time gets worse
than Rezero's MJCF model and sim.toml have it -- the ball-floor friction
coefficient, the contact's time constant (a softer floor), the torque noise
sigma -- until the robot falls. Prints a table per parameter (max tilt, fell,
final distance), the first value at which the robot ends the scenario 5 cm
or more from its goal and the first at which it falls.

Each value is a copy of the robot file and its MJCF model (or of the config
folder's sim.toml) in a temporary folder, with that one number changed; the
runs are deterministic, so the table is the same on every machine.

  /usr/bin/python3 tools/mujoco_limits.py                   # all three, config/scenarios/push_recovery.toml
  /usr/bin/python3 tools/mujoco_limits.py --only friction --bin build/bin
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# From Rezero's values towards worse, in the order they are tried.
SWEEPS = {
    "friction": ("ball-floor sliding friction coefficient", [1.0, 0.5, 0.4, 0.35, 0.3, 0.25, 0.2, 0.15, 0.1]),
    "timeconst": ("contact time constant (s)", [0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 2.0]),
    "noise": ("torque noise sigma per motor (N m)", [0.1, 0.5, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 20.0]),
}


def set_contact(mjcf_text, friction=None, timeconst=None):
    """The floor's and the ball's geoms with another friction or solref time
    constant (MuJoCo takes the larger friction of a pair and mixes solref:
    both are changed alike)."""
    def geom(match):
        g = match.group(0)
        if friction is not None:
            g = re.sub(r'friction="[^ "]+', 'friction="%g' % friction, g)
        if timeconst is not None:
            g = re.sub(r'solref="[^ "]+', 'solref="%g' % timeconst, g)
        return g
    changed = re.sub(r'<geom name="(floor|ball)"[^>]*>', geom, mjcf_text)
    if changed.count("friction=") < 2 or changed.count("solref=") < 2:
        sys.exit("mujoco_limits: the MJCF model has no floor and ball geoms with friction and solref")
    return changed


def run(args, tmp, label, robot_file, config_dir):
    out = os.path.join(tmp, label)
    cmd = [os.path.join(args.bin, "amc-experiment"), args.scenario, "--plant", "mujoco", "--plant-robot", robot_file,
           "--config-dir", config_dir, "--no-mcap", "--out", out]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("mujoco_limits: %s failed (%d):\n%s" % (" ".join(cmd), p.returncode, p.stderr))
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    return s["fell"], s["summary"]["max_tilt_rad"], s["summary"]["final_goal_distance_m"]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario", default="config/scenarios/push_recovery.toml")
    p.add_argument("--robot", default="config/robots/rezero.toml", help="the robot file whose [mujoco] model is varied")
    p.add_argument("--config-dir", default="config", help="whose sim.toml the noise sweep varies")
    p.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    p.add_argument("--only", choices=sorted(SWEEPS), action="append", help="just these sweeps (repeatable)")
    a = p.parse_args()
    robot_text = open(os.path.join(ROOT, a.robot)).read()
    mjcf_name = re.search(r'^model\s*=\s*"([^"]+)"', robot_text, re.M)
    if not mjcf_name:
        sys.exit("mujoco_limits: %s names no [mujoco] model" % a.robot)
    mjcf_text = open(os.path.join(ROOT, os.path.dirname(a.robot), mjcf_name.group(1))).read()
    config_dir = os.path.join(ROOT, a.config_dir)
    sim_text = open(os.path.join(config_dir, "sim.toml")).read()

    tmp = tempfile.mkdtemp(prefix="amc_mujoco_limits_")
    try:
        for name in a.only or ["friction", "timeconst", "noise"]:
            what, values = SWEEPS[name]
            print("%s (%s, %s):" % (what, a.scenario, a.robot))
            print("  %10s  %12s  %5s  %15s" % ("value", "max_tilt_rad", "fell", "final_distance_m"))
            held = broke = lost = None
            for v in values:
                label = "%s_%g" % (name, v)
                robot_file, cfg = os.path.join(ROOT, a.robot), config_dir
                if name in ("friction", "timeconst"):
                    mjcf = os.path.join(tmp, label + ".xml")
                    with open(mjcf, "w") as f:
                        f.write(set_contact(mjcf_text, **({"friction": v} if name == "friction" else {"timeconst": v})))
                    robot_file = os.path.join(tmp, label + ".toml")
                    with open(robot_file, "w") as f:
                        f.write(re.sub(r'^model\s*=\s*"[^"]+"', 'model = "%s"' % mjcf, robot_text, flags=re.M))
                else:
                    cfg = os.path.join(tmp, label + "_config")
                    shutil.copytree(config_dir, cfg, symlinks=True)
                    noisy = re.sub(r"^input_noise_sigma\s*=.*$", "input_noise_sigma = [%g, %g, %g]" % (v, v, v),
                                   sim_text, flags=re.M)
                    with open(os.path.join(cfg, "sim.toml"), "w") as f:
                        f.write(noisy)
                fell, tilt, distance = run(a, tmp, label, robot_file, cfg)
                print("  %10g  %12.3f  %5s  %15.4f" % (v, tilt, "yes" if fell else "no", distance))
                sys.stdout.flush()
                if fell:
                    broke = v
                    break
                held = v
                if lost is None and distance >= 0.05:
                    lost = v
            print("  5 cm or more from the goal at the end from %s on; %s" %
                  ("%g" % lost if lost is not None else "no value tried",
                   "up at %g, falls at %g" % (held, broke) if broke is not None
                   else "no fall at any value tried (to %g)" % values[-1]))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
