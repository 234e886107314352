#!/usr/bin/env bash
# The far-setpoint comparison (config/scenarios/far_setpoint.toml) through
# amc-experiment, checked against the paper's claim: Rezero's plain LQR falls
# (or leans beyond 0.8 rad) for far enough goals; the MPC with the adaptive
# horizon arrives from every distance within 0.35 rad of tilt and 5 cm.
#   far_setpoint_test.sh ROOT BIN
set -euo pipefail
root="$1" bin="$2"
out="$(mktemp -d /tmp/amc_far_setpoint.XXXXXX)"
trap 'rm -rf "$out"' EXIT
"$bin/amc-experiment" "$root/config/scenarios/far_setpoint.toml" --out "$out" --config-dir "$root/config" \
  --robot "$root/config/robots/rezero.toml" --no-mcap
/usr/bin/python3 - "$out/comparison.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
def of(c): return sorted((r for r in rows if r["controller"] == c), key=lambda r: float(r["distance_m"]))
plain, mpc = of("plain_lqr"), of("mpc")
assert plain and mpc and len(plain) == len(mpc), f"runs missing: {rows}"
failed = []
lost = [r for r in plain if r["fell"] == "1" or float(r["max_tilt_rad"]) > 0.8]
if not lost:
    failed.append("plain LQR stayed up and below 0.8 rad at every distance")
else:
    print(f"plain LQR: lost from {float(lost[0]['distance_m']):g} m on "
          f"(tilt {', '.join(r['max_tilt_rad'] for r in plain)} rad)")
    # Beyond some distance: every farther goal is lost too.
    first = float(lost[0]["distance_m"])
    kept = [r["distance_m"] for r in plain if float(r["distance_m"]) > first and r not in lost]
    if kept: failed.append(f"plain LQR lost at {first} m but not at {kept}")
for r in mpc:
    d, tilt, dist = r["distance_m"], float(r["max_tilt_rad"]), float(r["final_goal_distance_m"])
    print(f"MPC from {d} m: max tilt {tilt:.3f} rad, {dist * 100:.1f} cm from the goal at the end, settled {r['settle_s']} s")
    if r["fell"] != "0": failed.append(f"MPC fell from {d} m")
    if tilt > 0.35: failed.append(f"MPC leaned {tilt} rad from {d} m (limit 0.35)")
    if dist > 0.05: failed.append(f"MPC ended {dist} m from the goal from {d} m (limit 0.05)")
if failed:
    print("FAIL: " + "; ".join(failed))
    sys.exit(1)
PY
