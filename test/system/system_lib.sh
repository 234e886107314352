# Shared by the system tests that run the whole system with the supervisor
# (fault_test.sh, adaptation_test.sh). Source it after setting root, bin and
# name; then call start_system [TASK_FILE [EXTRA_MPC_ARGS...]].
#
# start_system writes $tmp/system.toml: the shipped config/system.toml on a
# robot name and DDS domain of its own (so it cannot meet another test),
# without the scenario's pushes (the tests push), its supervisor running
# TASK_FILE (default: the adaptive station_keeping.toml); starts amc-launch (log: $tmp/launch.log) and amc-monitor summary
# (JSON: $tmp/summary.json, CSV samples: $tmp/csv/).
#
# Times are integer nanoseconds since the epoch (now, stamp, wait_line) and
# are compared in the shell: no interpreter starts per log line, so the tests
# do not depend on which python3 is first on PATH or how long it takes to
# start. The few checks written in Python run $py, Debian's interpreter.

tmp="$(mktemp -d "/tmp/amc_${name}.XXXXXX")"
robot="${name}_$$"
domain="${domain:-151}"
launcher=""
monitor=""
py=/usr/bin/python3
# Removes what the run made, also when it failed: the processes (SIGKILL, so
# their own cleanup does not run), hence the robot's segments too.
cleanup() {
  [ -z "$monitor" ] || kill -KILL "$monitor" 2>/dev/null || true
  [ -z "$launcher" ] || kill -KILL "$launcher" 2>/dev/null || true
  pkill -CONT -f "$tmp/system.toml" 2>/dev/null || true
  pkill -KILL -f "$tmp/system.toml" 2>/dev/null || true
  rm -f /dev/shm/amc_"$robot"_* 2>/dev/null || true
  if [ -n "${AMC_TEST_KEEP:-}" ]; then echo "kept $tmp" >&2; else rm -rf "$tmp"; fi
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  echo "--- launch log (last 60 lines) ---" >&2
  tail -n 60 "$tmp/launch.log" >&2 || true
  exit 1
}
now() { date -u +%s%N; }

start_system() {
  local task="${1:-$root/config/tasks/station_keeping.toml}"
  shift || true
  sed -e "s/^robot = .*/robot = \"$robot\"/" \
      -e "s/^domain_id = .*/domain_id = $domain/" \
      -e "s#^profiles_file = .*#profiles_file = \"$root/config/dds/profiles.xml\"#" \
      -e "s#^robot_file = .*#robot_file = \"$root/config/robots/rezero.toml\"#" \
      -e "s#, \"--scenario\", \"{config_dir}/scenarios/push_recovery.toml\"##" \
      -e "s#\"--scenario\", \"{config_dir}/scenarios/push_recovery.toml\"##" \
      -e "s#{config_dir}/tasks/[a-z_]*\.toml#$task#" \
      -e "s#{config_dir}#$root/config#g" \
      "$root/config/system.toml" >"$tmp/system.toml"
  grep -q -- "--scenario" "$tmp/system.toml" && fail "the scenario was not removed from the test's system.toml"
  if [ -n "${sim_config:-}" ]; then
    sed -i "s#\"$root/config/sim.toml\"#\"$sim_config\"#" "$tmp/system.toml"
    grep -qF "\"$sim_config\"" "$tmp/system.toml" || fail "the sim's configuration was not set in the test's system.toml"
  fi
  if [ $# -gt 0 ]; then
    # The MPC's args end its component's block: add the extra ones there.
    "$py" - "$tmp/system.toml" "$@" <<'PY'
import sys
p, extra = sys.argv[1], sys.argv[2:]
s = open(p).read()
block = s.index('name = "mpc"')
end = s.index("]", s.index("args", block))
open(p, "w").write(s[:end] + "".join(f', "{a}"' for a in extra) + s[end:])
PY
  fi
  grep -qF "\"--task\", \"$task\"" "$tmp/system.toml" || fail "the supervisor's task was not set in the test's system.toml"
  "$bin/amc-launch" --config "$tmp/system.toml" >"$tmp/launch.log" 2>&1 &
  launcher=$!
  "$bin/amc-monitor" summary --system "$tmp/system.toml" --robot "$root/config/robots/rezero.toml" \
    --json "$tmp/summary.json" --csv "$tmp/csv" --quiet >"$tmp/monitor.log" 2>&1 &
  monitor=$!
}
# Stops the monitor, then the launcher (which must exit 0).
stop_system() {
  kill -INT "$monitor"
  wait "$monitor" || fail "amc-monitor failed: $(cat "$tmp/monitor.log")"
  monitor=""
  kill -INT "$launcher"
  local status=0
  wait "$launcher" || status=$?
  launcher=""
  [ "$status" -eq 0 ] || fail "amc-launch exited with status $status"
  cat "$tmp/monitor.log"
}
ctl() { "$bin/amc-ctl" --system "$tmp/system.toml" "$@"; }
mpc_pid() { pgrep -f "amc-mpc --system $tmp/system.toml" | head -n 1; }
supervisor_pid() { pgrep -f "amc-supervisor --system $tmp/system.toml" | head -n 1; }
# Waits up to $3 s until the launch log has a line matching $1 after line $2; prints its time (ns since the epoch).
wait_line() {
  local pattern="$1" after="$2" limit_ns start
  limit_ns=$(seconds_ns "$3")
  start=$(now)
  while :; do
    local line
    line=$(tail -n +"$((after + 1))" "$tmp/launch.log" | grep -m1 -E "$pattern" || true)
    if [ -n "$line" ]; then
      date -u -d "$(echo "$line" | grep -oE '[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9:.]+Z' | head -n1)" +%s%N
      return 0
    fi
    (( $(now) - start <= limit_ns )) || return 1
    sleep 0.05
  done
}
lines() { wc -l <"$tmp/launch.log"; }
# The RT loop's own mode lines ("mode LQR: MPC silent", "mode MPC"), not the requests it logs.
rt_modes() { grep -E "amc-rt-loop +(INFO|WARN) +mode (MPC|LQR|HOLD)" "$tmp/launch.log" | grep -v "requested by" || true; }
# The time a line speaks of: its last stamp (the RT loop's mode lines end with
# the tick's own, "(tick at ...)"; the line's first one is when it was logged).
stamp() { date -u -d "$(echo "$1" | grep -oE '[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9:.]+Z' | tail -n1)" +%s%N; }
# Seconds (a decimal like 0.5 or 20) as integer nanoseconds.
seconds_ns() {
  local whole="${1%%.*}" frac=""
  [[ "$1" == *.* ]] && frac="${1#*.}"
  frac="${frac}000000000"
  echo $(( 10#${whole:-0} * 1000000000 + 10#${frac:0:9} ))
}
# Waits (up to 15 s) until the RT loop has been in MPC mode for 0.5 s: a fault then starts from MPC.
wait_mpc_steady() {
  local i last
  for i in $(seq 300); do
    last=$(rt_modes | tail -n 1)
    if echo "$last" | grep -q "mode MPC" && (( $(now) - $(stamp "$last") > 500000000 )); then
      return 0
    fi
    sleep 0.05
  done
  return 1
}
# Time of the RT loop's first switch to LQR at or after $1 (ns), waiting up to
# 5 s. The RT loop must have been in MPC mode at $1, or there is no latency to
# measure: then it fails at once and says which mode it was in. Each mode
# line's stamp is read once.
rt_lqr_after() {
  local t="$1" deadline seen=0 before="" line at
  local -a modes
  deadline=$(( $(now) + 5000000000 ))
  while :; do
    mapfile -t modes < <(rt_modes)
    for (( ; seen < ${#modes[@]}; seen++ )); do
      line="${modes[seen]}"
      at=$(stamp "$line")
      if (( at < t )); then before="$line"; continue; fi
      if [ -n "$before" ] && [[ "$before" != *"mode MPC"* ]]; then
        echo "the RT loop was not in MPC mode when the fault came: $before" >&2
        return 1
      fi
      if [[ "$line" == *"mode LQR"* ]]; then echo "$at"; return 0; fi
      before="$line"
    done
    (( $(now) < deadline )) || { echo "no LQR mode line within 5 s; the last: ${before:-none}" >&2; return 1; }
    sleep 0.05
  done
}
# Sleeps until the time $1 (ns since the epoch); at once when it has passed.
sleep_until() {
  local d=$(( $1 - $(now) ))
  (( d > 0 )) || return 0
  sleep "$(( d / 1000000000 )).$(printf %09d $(( d % 1000000000 )))"
}
# Milliseconds from $2 to $1 (ns stamps), rounded to the nearest.
ms() { local d=$(( $1 - $2 )); if (( d >= 0 )); then echo $(( (d + 500000) / 1000000 )); else echo $(( -((-d + 500000) / 1000000) )); fi; }

