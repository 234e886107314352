#!/usr/bin/env bash
# The running system end to end, headless: amc-launch starts sim, RT loop,
# MPC and supervisor from a robot's system file (on its own robot name and
# DDS domain, so it cannot meet another test), amc-monitor watches its
# scenario. Arguments: ROOT BIN_DIR [DURATION_S] [ROBOT]:
#   ballbot   config/system.toml, the push-recovery scenario: no fall, tilt
#             below 0.35 rad
#   cartpole  config/cartpole/system.toml, the swing-up from hanging down: up
#             (within 0.1 rad for 1 s) by 5 s, no fall after (0.6 rad), at
#             the goal within 2 cm at the end
# For both: the MPC in charge, state prediction paying, and a clean
# shutdown: SIGINT ends the launcher with status 0 within 2 s and leaves
# nothing of the robot in /dev/shm.
set -euo pipefail
root="$1"
bin="$2"
duration="${3:-15}"
kind="${4:-ballbot}"
case "$kind" in
  ballbot) system_file="$root/config/system.toml" robot_file="$root/config/robots/rezero.toml" domain=150 ;;
  cartpole) system_file="$root/config/cartpole/system.toml" robot_file="$root/config/robots/cartpole.toml" domain=158 ;;
  *) echo "demo_test.sh: unknown robot '$kind'" >&2; exit 2 ;;
esac

tmp="$(mktemp -d /tmp/amc_demo_test.XXXXXX)"
robot="demo_test_$$"
launcher=""
# Also after a failure: SIGKILL leaves the launcher's children and the
# robot's segments, which this removes.
cleanup() {
  [ -z "$launcher" ] || kill -KILL "$launcher" 2>/dev/null || true
  pkill -KILL -f "$tmp/system.toml" 2>/dev/null || true
  rm -f /dev/shm/amc_"$robot"_* 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  echo "--- launch log (last 40 lines) ---" >&2
  tail -n 40 "$tmp/launch.log" >&2 || true
  exit 1
}

sed -e "s/^robot = .*/robot = \"$robot\"/" \
    -e "s/^domain_id = .*/domain_id = $domain/" \
    -e "s#^profiles_file = .*#profiles_file = \"$root/config/dds/profiles.xml\"#" \
    -e "s#^robot_file = .*#robot_file = \"$robot_file\"#" \
    -e "s#{config_dir}#$(dirname "$system_file")#g" \
    "$system_file" >"$tmp/system.toml"

shm_before="$(ls /dev/shm | sort)"
"$bin/amc-launch" --config "$tmp/system.toml" >"$tmp/launch.log" 2>&1 &
launcher=$!
"$bin/amc-monitor" summary --system "$tmp/system.toml" --robot "$robot_file" --duration "$duration" --json "$tmp/summary.json" --quiet \
  || fail "amc-monitor failed"
kill -0 "$launcher" 2>/dev/null || fail "amc-launch ended before it was asked to"

start=$(date +%s%N)
kill -INT "$launcher"
status=0
wait "$launcher" || status=$?
elapsed_ms=$(( ($(date +%s%N) - start) / 1000000 ))
launcher=""
echo "shutdown: amc-launch exited with status $status ${elapsed_ms} ms after SIGINT"
[ "$status" -eq 0 ] || fail "amc-launch exited with status $status"
[ "$elapsed_ms" -lt 2000 ] || fail "shutdown took ${elapsed_ms} ms (limit 2000)"
# Nothing new in /dev/shm: neither our segments nor Fast DDS's shared-memory transport files.
left=$(comm -13 <(echo "$shm_before") <(ls /dev/shm | sort) || true)
[ -z "$left" ] || fail "left in /dev/shm: $left"

cat "$tmp/summary.json"
/usr/bin/python3 - "$tmp/summary.json" "$duration" "$kind" <<'PY' || fail "summary out of bounds"
import json, sys
s = json.load(open(sys.argv[1]))
duration = float(sys.argv[2])
kind = sys.argv[3]
problems = []
if s["falls"] != 0: problems.append(f"falls {s['falls']}")
if kind == "ballbot":
    if not s["max_tilt_rad"] < 0.35: problems.append(f"max_tilt_rad {s['max_tilt_rad']} (bound 0.35)")
else:
    # The monitor's clock starts with the first state, when the sim starts.
    if not 0 <= s["swing_up_s"] <= 5.0: problems.append(f"swing_up_s {s['swing_up_s']} (bound 5 s)")
    if not s["max_tilt_rad"] < 0.6: problems.append(f"max_tilt_rad {s['max_tilt_rad']} after swing-up (bound 0.6)")
    if not s["final_goal_distance_m"] < 0.02:
        problems.append(f"final_goal_distance_m {s['final_goal_distance_m']} (bound 0.02)")
if not s["duration_s"] > 0.9 * duration: problems.append(f"duration_s {s['duration_s']}")
# The MPC ran and was in charge for most of the run.
if not s["mpc_solves"] > 10 * duration: problems.append(f"mpc_solves {s['mpc_solves']}")
if not s["fallback_s"] < 0.2 * duration: problems.append(f"fallback_s {s['fallback_s']}")
if s["restarts"] != 0: problems.append(f"restarts {s['restarts']}")
# State prediction pays: schedules start closer to the state they were designed for.
if not s["prediction_error_median"] < s["prediction_error_without_median"]:
    problems.append(f"prediction_error_median {s['prediction_error_median']} not below "
                    f"prediction_error_without_median {s['prediction_error_without_median']}")
for p in problems: print("out of bounds:", p, file=sys.stderr)
sys.exit(1 if problems else 0)
PY
echo "PASS"
