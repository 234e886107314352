#!/usr/bin/env bash
# Faults of the MPC while the robot runs, end to end under amc-launch with
# the supervisor: sim, RT loop, MPC, supervisor on their own robot name and
# DDS domain. For each fault, while the robot recovers from a push:
#   kill  SIGKILL of amc-mpc: the RT loop is in LQR within the staleness
#         limit plus one tick (plus the 2 ms its log thread takes, and the
#         clock read of the kill), the launcher restarts the MPC, MPC mode is
#         back within 2 s of the restart.
#   stop  SIGSTOP of amc-mpc for 3 s, then SIGCONT: LQR as fast; MPC mode
#         back within 2 s of the SIGCONT.
# Over the whole run: no fall, tilt below 0.35 rad. Prints the measured
# latencies. Arguments: ROOT BIN_DIR [kill|stop|both].
set -euo pipefail
root="$1"
bin="$2"
faults="${3:-both}"
kill_lqr_ms=0 kill_back_ms=0 stop_lqr_ms=0 stop_back_ms=0

tmp="$(mktemp -d /tmp/amc_fault_test.XXXXXX)"
robot="fault_test_$$"
domain=151
launcher=""
monitor=""
cleanup() {
  [ -z "$monitor" ] || kill -KILL "$monitor" 2>/dev/null || true
  [ -z "$launcher" ] || kill -KILL "$launcher" 2>/dev/null || true
  pkill -CONT -f "$tmp/system.toml" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  echo "--- launch log (last 60 lines) ---" >&2
  tail -n 60 "$tmp/launch.log" >&2 || true
  exit 1
}
now() { date -u +%s.%N; }

# The shipped system, plus the supervisor; no scenario pushes (the test pushes).
sed -e "s/^robot = .*/robot = \"$robot\"/" \
    -e "s/^domain_id = .*/domain_id = $domain/" \
    -e "s#^profiles_file = .*#profiles_file = \"$root/config/dds/profiles.xml\"#" \
    -e "s#, \"--scenario\", \"{config_dir}/scenarios/push_recovery.toml\"##" \
    -e "s#\"--scenario\", \"{config_dir}/scenarios/push_recovery.toml\"##" \
    -e "s#{config_dir}#$root/config#g" \
    "$root/config/system.toml" >"$tmp/system.toml"
cat >>"$tmp/system.toml" <<TOML

[[launch.component]]
name = "supervisor"
executable = "amc-supervisor"
args = ["--system", "$tmp/system.toml", "--config", "$root/config/supervisor.toml", "--mpc-config",
        "$root/config/mpc.toml", "--robot", "$root/config/robots/rezero.toml",
        "--task", "$root/config/tasks/station_keeping.toml"]
TOML
grep -q scenario "$tmp/system.toml" && fail "the scenario was not removed from the test's system.toml"

"$bin/amc-launch" --config "$tmp/system.toml" >"$tmp/launch.log" 2>&1 &
launcher=$!
"$bin/amc-monitor" summary --system "$tmp/system.toml" --robot "$root/config/robots/rezero.toml" --json "$tmp/summary.json" \
  --quiet >"$tmp/monitor.log" 2>&1 &
monitor=$!
ctl() { "$bin/amc-ctl" --system "$tmp/system.toml" "$@"; }

mpc_pid() { pgrep -f "amc-mpc --system $tmp/system.toml" | head -n 1; }
# Waits until the launch log has a line matching $1 after line $2; prints its time (s since epoch).
wait_line() {
  local pattern="$1" after="$2" limit="$3" start
  start=$(now)
  while :; do
    local line
    line=$(tail -n +"$((after + 1))" "$tmp/launch.log" | grep -m1 -E "$pattern" || true)
    if [ -n "$line" ]; then
      date -u -d "$(echo "$line" | grep -oE '[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9:.]+Z' | head -n1)" +%s.%N
      return 0
    fi
    if python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) - float(sys.argv[2]) > float(sys.argv[3]) else 1)" \
         "$(now)" "$start" "$limit"; then
      return 1
    fi
    sleep 0.05
  done
}
lines() { wc -l <"$tmp/launch.log"; }
# The RT loop's own mode lines ("mode LQR: MPC silent", "mode MPC"), not the requests it logs.
rt_modes() { grep -E "amc-rt-loop +(INFO|WARN) +mode (MPC|LQR|HOLD)" "$tmp/launch.log" | grep -v "requested by" || true; }
stamp() { date -u -d "$(echo "$1" | grep -oE '[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9:.]+Z' | head -n1)" +%s.%N; }
# Waits (up to 15 s) until the RT loop has been in MPC mode for 0.5 s: a fault then starts from MPC.
wait_mpc_steady() {
  local i last
  for i in $(seq 300); do
    last=$(rt_modes | tail -n 1)
    if echo "$last" | grep -q "mode MPC" &&
       python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) - float(sys.argv[2]) > 0.5 else 1)" "$(now)" "$(stamp "$last")"; then
      return 0
    fi
    sleep 0.05
  done
  return 1
}
# Time of the RT loop's first switch to LQR at or after $1 (waits up to 5 s).
rt_lqr_after() {
  local t="$1" i line
  for i in $(seq 100); do
    while read -r line; do
      [ -n "$line" ] || continue
      if python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) >= float(sys.argv[2]) else 1)" "$(stamp "$line")" "$t"; then
        stamp "$line"
        return 0
      fi
    done < <(rt_modes | grep "mode LQR")
    sleep 0.05
  done
  return 1
}
ms() { python3 -c "import sys; print(round((float(sys.argv[1]) - float(sys.argv[2])) * 1000))" "$1" "$2"; }

# Start-up: the supervisor hands the robot to the MPC.
wait_line "amc-rt-loop .*mode MPC requested by supervisor" 0 20 >/dev/null || fail "the MPC never took charge"
sleep 2

# 1. SIGKILL of the MPC right after a push.
if [ "$faults" != stop ]; then
wait_mpc_steady || fail "kill: the RT loop is not steadily in MPC mode"
ctl push 0 1.5 >/dev/null || fail "amc-ctl push failed"
sleep 0.2
pid=$(mpc_pid)
[ -n "$pid" ] || fail "no amc-mpc process"
mark=$(lines)
t_kill=$(now)
kill -KILL "$pid"
t_lqr=$(rt_lqr_after "$t_kill") || fail "kill: the RT loop did not fall back to LQR"
t_restart=$(wait_line "started mpc \(pid" "$mark" 10) || fail "kill: the launcher did not restart the MPC"
t_back=$(wait_line "amc-rt-loop .*mode MPC requested by supervisor" "$mark" 10) || fail "kill: MPC mode never came back"
kill_lqr_ms=$(ms "$t_lqr" "$t_kill")
kill_back_ms=$(ms "$t_back" "$t_restart")
echo "kill: LQR ${kill_lqr_ms} ms after SIGKILL; MPC restarted after $(ms "$t_restart" "$t_kill") ms, MPC mode ${kill_back_ms} ms after the restart"
sleep 3
fi
# 2. SIGSTOP of the MPC for 3 s right after a push.
if [ "$faults" != kill ]; then
wait_mpc_steady || fail "stop: the RT loop is not steadily in MPC mode"
ctl push 1.5 0 >/dev/null || fail "amc-ctl push failed"
sleep 0.2
pid=$(mpc_pid)
mark=$(lines)
t_stop=$(now)
kill -STOP "$pid"
t_lqr=$(rt_lqr_after "$t_stop") || { kill -CONT "$pid"; fail "stop: the RT loop did not fall back to LQR"; }
sleep 3
mark2=$(lines)
t_cont=$(now)
kill -CONT "$pid"
t_back=$(wait_line "amc-rt-loop .*mode MPC requested by supervisor" "$mark2" 10) || fail "stop: MPC mode never came back"
stop_lqr_ms=$(ms "$t_lqr" "$t_stop")
stop_back_ms=$(ms "$t_back" "$t_cont")
echo "stop: LQR ${stop_lqr_ms} ms after SIGSTOP; MPC mode ${stop_back_ms} ms after SIGCONT"
sleep 2
fi

kill -INT "$monitor"
wait "$monitor" || true
monitor=""
kill -INT "$launcher"
status=0
wait "$launcher" || status=$?
launcher=""
[ "$status" -eq 0 ] || fail "amc-launch exited with status $status"
cat "$tmp/monitor.log"

# Staleness limit (rt_loop.toml writer_timeout_s / max_schedule_age_s: 0.1 s)
# + one 5 ms tick + the RT loop's 2 ms log drain; 30 ms for reading the clock
# around kill and the log's millisecond stamps on a loaded machine.
python3 - "$tmp/summary.json" "$kill_lqr_ms" "$kill_back_ms" "$stop_lqr_ms" "$stop_back_ms" <<'PY' || fail "out of bounds"
import json, sys
s = json.load(open(sys.argv[1]))
kill_lqr, kill_back, stop_lqr, stop_back = map(float, sys.argv[2:6])
problems = []
limit = 100 + 5 + 2 + 30
if kill_lqr > limit: problems.append(f"kill: LQR after {kill_lqr} ms (limit {limit})")
if stop_lqr > limit: problems.append(f"stop: LQR after {stop_lqr} ms (limit {limit})")
if kill_back > 2000: problems.append(f"kill: MPC mode {kill_back} ms after the restart (limit 2000)")
if stop_back > 2000: problems.append(f"stop: MPC mode {stop_back} ms after SIGCONT (limit 2000)")
if s["falls"] != 0: problems.append(f"falls {s['falls']}")
if not s["max_tilt_rad"] < 0.35: problems.append(f"max_tilt_rad {s['max_tilt_rad']}")
for p in problems: print("out of bounds:", p, file=sys.stderr)
sys.exit(1 if problems else 0)
PY
echo "PASS"
