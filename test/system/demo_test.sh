#!/usr/bin/env bash
# The running system end to end, headless: amc-launch starts sim, RT loop,
# MPC, supervisor (and the ballbot's estimator) from a robot's system file (on
# its own robot name and DDS domain, so it cannot meet another test),
# amc-monitor watches its scenario. Arguments: ROOT BIN_DIR [DURATION_S] [CASE]:
#   ballbot   config/system.toml, the push-recovery scenario: no fall, tilt
#             below 0.35 rad
#   cartpole  config/cartpole/system.toml, the swing-up from hanging down: up
#             (within 0.1 rad for 1 s) by 5 s, no fall after (0.6 rad), at
#             the goal within 2 cm at the end
#   mismatch  config/system.toml with amc-sim simulating
#             config/robots/rezero_mismatch.toml (body CoM (8, -5) mm off the
#             axis, 10 % heavier) in test/system/model_mismatch_short.toml (two
#             pushes, then rest; as deploy/amc demo --plant-robot ... --scenario
#             ...): the estimator's estimate within 1 mm and 5 % of the plant,
#             applied by the MPC and the RT loop (their log lines), in the
#             monitor's model_estimates.csv and summary; the ball within 1 cm of
#             the goal at the end
#   mismatch-no-estimation  the same without the estimator (amc-launch
#             --without estimator, as deploy/amc demo --no-estimation): no
#             estimate anywhere, the ball farther than 10 cm from the goal
#   budget    ballbot with the MPC's [ilqg] max_solve_time_s at half the
#             median 3 s solve of amc-bench on this machine: no fall, tilt
#             below 0.35 rad, solves cut short by it (budget_cut in
#             mpc_status.csv) and 99 % of them within 1.5 x the budget + 0.2 ms
# For all: the MPC in charge, state prediction paying (but for the wrong
# model of mismatch-no-estimation), and a clean
# shutdown: SIGINT ends the launcher with status 0 within 2 s and leaves
# nothing of the robot in /dev/shm.
set -euo pipefail
root="$1"
bin="$2"
duration="${3:-15}"
kind="${4:-ballbot}"
plant="" scenario="" launch_args=()
case "$kind" in
  ballbot) system_file="$root/config/system.toml" robot_file="$root/config/robots/rezero.toml" domain=150 ;;
  budget) system_file="$root/config/system.toml" robot_file="$root/config/robots/rezero.toml" domain=155 ;;
  cartpole) system_file="$root/config/cartpole/system.toml" robot_file="$root/config/robots/cartpole.toml" domain=158 ;;
  mismatch|mismatch-no-estimation)
    system_file="$root/config/system.toml" robot_file="$root/config/robots/rezero.toml"
    plant="$root/config/robots/rezero_mismatch.toml" scenario="$root/test/system/model_mismatch_short.toml"
    domain=153
    [ "$kind" = mismatch ] || { domain=154; launch_args=(--without estimator); } ;;
  *) echo "demo_test.sh: unknown case '$kind'" >&2; exit 2 ;;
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

# The plant and the scenario as deploy/amc demo --plant-robot and --scenario put them in.
subst=()
[ -z "$scenario" ] || subst+=(-e "s#{config_dir}/scenarios/[a-z0-9_]*\.toml#$scenario#")
[ -z "$plant" ] || subst+=(-e "/^executable = \"amc-sim\"\$/{n;s#^args = \[#args = [\"--plant-robot\", \"$plant\", #}")
sed -e "s/^robot = .*/robot = \"$robot\"/" \
    -e "s/^domain_id = .*/domain_id = $domain/" \
    -e "s#^profiles_file = .*#profiles_file = \"$root/config/dds/profiles.xml\"#" \
    -e "s#^robot_file = .*#robot_file = \"$robot_file\"#" \
    ${subst[@]+"${subst[@]}"} \
    -e "s#{config_dir}#$(dirname "$system_file")#g" \
    "$system_file" >"$tmp/system.toml"
[ -z "$plant" ] || grep -qF "\"--plant-robot\", \"$plant\"" "$tmp/system.toml" || fail "amc-sim was not given the plant"
budget_ms=""
if [ "$kind" = budget ]; then
  full_ms=$("$bin/amc-bench" --json --horizons 3 --states 4 --repeats 2 --budgets 1 |
    /usr/bin/python3 -c 'import json, sys; print(json.load(sys.stdin)["rows"][0]["solve_ms_median"])') ||
    fail "amc-bench failed"
  budget_ms=$(/usr/bin/python3 -c "print(f'{0.5 * $full_ms:.4f}')")
  sed "s/^max_solve_time_s = [0-9.]*/max_solve_time_s = $(/usr/bin/python3 -c "print($budget_ms / 1000)")/" \
    "$root/config/mpc.toml" >"$tmp/mpc.toml"
  grep -q "^max_solve_time_s = 0\.0*[1-9]" "$tmp/mpc.toml" || fail "no budget in the test's mpc.toml"
  sed -i "s#\"$root/config/mpc.toml\"#\"$tmp/mpc.toml\"#g" "$tmp/system.toml"
  grep -qF "\"$tmp/mpc.toml\"" "$tmp/system.toml" || fail "the MPC was not given the budgeted mpc.toml"
  echo "budget: ${budget_ms} ms, half the median 3 s solve of amc-bench here (${full_ms} ms)"
fi
[ -z "$scenario" ] || grep -qF "\"--scenario\", \"$scenario\"" "$tmp/system.toml" || fail "amc-sim was not given the scenario"

shm_before="$(ls /dev/shm | sort)"
"$bin/amc-launch" --config "$tmp/system.toml" ${launch_args[@]+"${launch_args[@]}"} >"$tmp/launch.log" 2>&1 &
launcher=$!
"$bin/amc-monitor" summary --system "$tmp/system.toml" --robot "$robot_file" --duration "$duration" --json "$tmp/summary.json" \
  --csv "$tmp/csv" --quiet || fail "amc-monitor failed"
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
# The estimate in the MPC's and the RT loop's logs (or, without the estimator, nowhere).
applied_mpc=$(grep -cE "^\[mpc\] .* amc-mpc +INFO +model estimate version [0-9]+ applied: " "$tmp/launch.log" || true)
applied_rt=$(grep -cE "^\[rt_loop\] .* amc-rt-loop +INFO +model estimate version [0-9]+ applied to the LQR fallback" \
  "$tmp/launch.log" || true)
case "$kind" in
  mismatch)
    grep -E "model estimate|amc-estimator +INFO +proposed" "$tmp/launch.log" | cut -c1-240
    [ "$applied_mpc" -ge 1 ] || fail "the MPC applied no model estimate"
    [ "$applied_rt" -ge 1 ] || fail "the RT loop applied no model estimate"
    [ -f "$tmp/csv/model_estimates.csv" ] || fail "no model_estimates.csv from the monitor"
    cat "$tmp/csv/model_estimates.csv" ;;
  mismatch-no-estimation)
    ! grep -q "^\[estimator\]" "$tmp/launch.log" || fail "the estimator ran under --without estimator"
    [ "$applied_mpc$applied_rt" = 00 ] || fail "an estimate was applied without the estimator"
    [ ! -e "$tmp/csv/model_estimates.csv" ] || fail "model_estimates.csv without the estimator" ;;
esac
/usr/bin/python3 - "$tmp/summary.json" "$duration" "$kind" "$tmp/csv/model_estimates.csv" "$tmp/csv/mpc_status.csv" \
  "${budget_ms:-0}" <<'PY' || fail "summary out of bounds"
import csv, json, os, sys
s = json.load(open(sys.argv[1]))
duration = float(sys.argv[2])
kind = sys.argv[3]
problems = []
if kind == "budget":
    budget_ms = float(sys.argv[6])
    rows = [r for r in csv.DictReader(open(sys.argv[5])) if r["success"] == "1"]
    times = sorted(float(r["solve_ms"]) for r in rows)
    cut = sum(1 for r in rows if r["budget_cut"] == "1")
    p99 = times[int(0.99 * (len(times) - 1))] if times else float("nan")
    print(f"budget {budget_ms} ms: {len(rows)} solves, {cut} cut by it, "
          f"solve_ms median {times[len(times) // 2] if times else float('nan')}, p99 {p99}, max {times[-1] if times else float('nan')}")
    if cut == 0: problems.append("no solve was cut by the budget")
    if not p99 <= 1.5 * budget_ms + 0.2: problems.append(f"p99 solve_ms {p99} beyond 1.5 x the budget {budget_ms} + 0.2")
if s["falls"] != 0: problems.append(f"falls {s['falls']}")
if kind != "cartpole":
    if not s["max_tilt_rad"] < 0.35: problems.append(f"max_tilt_rad {s['max_tilt_rad']} (bound 0.35)")
if kind == "mismatch":
    # The plant: config/robots/rezero_mismatch.toml.
    plant = {"body_com_offset_x": (0.008, 0.001), "body_com_offset_y": (-0.005, 0.001), "body_mass": (20.526, 0.05 * 20.526)}
    e = s.get("model_estimate")
    if e is None:
        problems.append("no model_estimate in the summary")
    else:
        if list(e["names"]) != list(plant): problems.append(f"model_estimate names {e['names']}")
        for name, value in zip(e["names"], e["values"]):
            want, within = plant.get(name, (0.0, -1.0))
            if not abs(value - want) <= within: problems.append(f"estimated {name} {value}, the plant's {want} (within {within})")
    rows = list(csv.DictReader(open(sys.argv[4])))
    if not rows: problems.append("model_estimates.csv has no rows")
    elif e is not None and int(float(rows[-1]["version"])) != e["version"]:
        problems.append(f"model_estimates.csv ends at version {rows[-1]['version']}, the summary at {e['version']}")
    if not s["final_goal_distance_m"] < 0.01:
        problems.append(f"final_goal_distance_m {s['final_goal_distance_m']} (bound 0.01: the estimated model holds the goal)")
elif kind == "mismatch-no-estimation":
    if "model_estimate" in s: problems.append("a model_estimate in the summary without the estimator")
    if not s["final_goal_distance_m"] > 0.10:
        problems.append(f"final_goal_distance_m {s['final_goal_distance_m']} (bound > 0.10: the robot file's model misses it)")
elif kind == "cartpole":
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
# State prediction pays: schedules start closer to the state they were designed for. Not with a model that is
# not the plant's: predicted with the robot file's parameters, the state is farther off than not predicted
# (0.0051 against 0.0035, measured without the estimator).
if kind != "mismatch-no-estimation" and not s["prediction_error_median"] < s["prediction_error_without_median"]:
    problems.append(f"prediction_error_median {s['prediction_error_median']} not below "
                    f"prediction_error_without_median {s['prediction_error_without_median']}")
for p in problems: print("out of bounds:", p, file=sys.stderr)
sys.exit(1 if problems else 0)
PY
echo "PASS"
