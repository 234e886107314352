#!/usr/bin/env bash
# The supervisor's adaptation end to end under amc-launch (system_lib.sh),
# checked by check_adaptation.py against what amc-monitor recorded.
#   horizon  experiment 1, station keeping (config/tasks/station_keeping.toml,
#            the paper's T_min = 0.5 s):
#            a push and a live goal 1 m away (amc-ctl goal); every published
#            horizon is clamp(k_T d + k_tilt tilt, T_min, T_max) at the state
#            it was made from, and every MPC solve has the settings made from
#            states up to one MPC cycle before its own;
#            3 s of LQR at the new goal (amc-ctl mode lqr) end within 5 cm of
#            it: the RT loop's LQR follows the supervisor's goal.
#   profile  experiment 2 (config/tasks/goal_profile.toml): the published goal
#            follows the task's ramps and step, the ball follows the goal
#            (bounds in check_adaptation.py), the horizon follows the law.
# Over the whole run: no fall, tilt below 0.35 rad.
# Arguments: ROOT BIN_DIR horizon|profile.
set -euo pipefail
root="$1"
bin="$2"
mode="${3:-horizon}"
name="adaptation_test"
domain=152
# shellcheck source=system_lib.sh
. "$(dirname "$0")/system_lib.sh"

case "$mode" in
  horizon) task="$root/config/tasks/station_keeping.toml" ;;
  profile) task="$root/config/tasks/goal_profile.toml" ;;
  *) echo "adaptation_test.sh: unknown mode '$mode' (horizon or profile)" >&2; exit 2 ;;
esac
# The true state at every step of the sim (its stamps are those of the states the supervisor reads): the
# check finds the state each published horizon was made from.
sim_config="$tmp/sim.toml"
sed 's/^true_state_rate_hz = .*/true_state_rate_hz = 1000/' "$root/config/sim.toml" >"$sim_config"
grep -q '^true_state_rate_hz = 1000$' "$sim_config" || fail "true_state_rate_hz not set in the test's sim.toml"
start_system "$task"
wait_line "amc-rt-loop .*mode MPC requested by supervisor" 0 20 >/dev/null || fail "the MPC never took charge"

if [ "$mode" = horizon ]; then
  sleep 1
  ctl push 0 1.5 >/dev/null || fail "amc-ctl push failed"
  sleep 2.5
  ctl goal 1 0 >/dev/null || fail "amc-ctl goal 1 0 was not accepted"
  sleep 6
  # LQR at the new goal: the RT loop's LQR holds (1, 0), not its start (0, 0).
  ctl mode lqr --reason "test: LQR about the new goal" >/dev/null || fail "amc-ctl mode lqr failed"
  sleep 3
  ctl mode mpc >/dev/null || fail "amc-ctl mode mpc failed"
  sleep 1
  ctl goal 0 0 >/dev/null || fail "amc-ctl goal 0 0 was not accepted"
  sleep 4
else
  # The profile ends 22 s after the task's start (about when the MPC takes over); 3 s to settle.
  sleep 27
fi
stop_system

/usr/bin/python3 "$(dirname "$0")/check_adaptation.py" "$mode" "$tmp/csv" "$task" || fail "adaptation out of bounds"
"$py" - "$tmp/summary.json" <<'PY' || fail "out of bounds"
import json, sys
s = json.load(open(sys.argv[1]))
problems = []
if s["falls"] != 0: problems.append(f"falls {s['falls']}")
if not s["max_tilt_rad"] < 0.35: problems.append(f"max_tilt_rad {s['max_tilt_rad']}")
for p in problems: print("out of bounds:", p, file=sys.stderr)
sys.exit(1 if problems else 0)
PY
echo "PASS"
