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
# The log the helpers of log_lib.sh read.
log="$tmp/launch.log"
# shellcheck source=log_lib.sh
. "$(dirname "${BASH_SOURCE[0]}")/log_lib.sh"
