#!/usr/bin/env bash
# The installed system's faults, run inside the systemd test's container by
# check_in_container.sh once under systemd and once under amc-launch: the
# same steps, the same checks, the same components' log lines; only how a
# component is started, found and seen restarting differs (b_* below).
#   start      the system started: each component ready in system.toml's
#              order, the next started only after it; MPC mode.
#   kill       SIGKILL of the MPC: LQR; restarted (Restart=on-failure), ready
#              again, MPC mode again.
#   pause      SIGSTOP of the MPC for 3 s (under its WatchdogSec = 10 s, a
#              WATCHDOG=1 due every 5 s): LQR, no restart; MPC mode after SIGCONT.
#   watchdog   SIGSTOP of the MPC until the watchdog fires: SIGABRT and
#              SIGCONT (both managers), so it dies at once; restarted, MPC
#              mode again.
#   limit      the MPC's configuration made unreadable and the MPC killed:
#              every restart fails at start until the start limit (5 in 10 s)
#              ends it failed; the RT loop in LQR holds the robot for 30 s
#              (the monitor: no fall); the configuration put back.
#   stop       the system stopped: in reverse order, exit status 0 each (the
#              MPC already failed), no /dev/shm/amc_* left.
# Figures (milliseconds, from the log lines' stamps) to OUT/BACKEND.figures,
# one "name value" a line; the monitor's summaries after the start and from 2 s before the MPC's kill to
# the end of the start-limit hold to OUT/monitor/BACKEND_{start,limit}.json.
# Usage: faults.sh systemd|launch OUT  (as root, the system installed by
# deploy/amc install-units under /opt/amc and /etc/amc/ROBOT)
set -euo pipefail
backend="$1"
out="$2"
here="$(cd "$(dirname "$0")" && pwd)"
export TZ=UTC
robot="$(sed -n 's/^robot = "\([a-z0-9_]*\)"/\1/p' /etc/amc/*/system.toml | head -n 1)"
cfg="/etc/amc/$robot"
bin=/opt/amc/bin
log="$out/$backend.log"
figures="$out/$backend.figures"
: >"$figures"
: >"$log"
# shellcheck source=../system/log_lib.sh
. "$here/log_lib.sh"
say() { echo "[$backend] $*"; }
fail() {
  echo "FAIL [$backend]: $*" >&2
  echo "--- $backend log (last 40 lines) ---" >&2
  tail -n 40 "$log" | cut -c1-300 >&2 || true
  exit 1
}
figure() { echo "$1 $2" >>"$figures"; say "$1 = $2 ms"; }
# The components in system.toml's [[launch.component]] order; each runs as the unit of its executable.
mapfile -t order < <(sed -n 's/^name = "\([a-z_]*\)"/\1/p' "$cfg/system.toml")
for c in sim rt_loop mpc; do  # what the faults act on and read
  [[ " ${order[*]} " == *" $c "* ]] || fail "no component $c in $cfg/system.toml: ${order[*]}"
done
# Every process beside the services runs as their user: Fast DDS's shared-memory segments (and AMC's) are
# their creator's, and a root participant's would shut the amc user's processes out of them.
# (An array, not a function: a background function is a subshell, and $! would be it, not the process.)
as_amc=(setpriv --reuid=amc --regid=amc --init-groups --inh-caps=-all --)
install -d -o amc -g amc "$out/monitor"  # the monitor's summaries
unit() { echo "amc-${1//_/-}@$robot.service"; }
re_unit() { unit "$1" | sed 's/[.@]/\\&/g'; }

follower=""
launcher=""
monitor=""
restore_mpc_config() { [ ! -f "$out/mpc.toml.good" ] || cp "$out/mpc.toml.good" "$cfg/mpc.toml"; }
cleanup() {
  [ -z "$monitor" ] || kill -KILL "$monitor" 2>/dev/null || true
  [ -z "$follower" ] || kill "$follower" 2>/dev/null || true
  restore_mpc_config
  if [ "$backend" = systemd ]; then
    local c units=()
    for c in "${order[@]}"; do units+=("$(unit "$c")"); done
    systemctl stop amc.target "${units[@]}" 2>/dev/null || true
    systemctl reset-failed "${units[@]}" 2>/dev/null || true
  elif [ -n "$launcher" ]; then
    kill -CONT -- $(b_pids) 2>/dev/null || true
    kill -KILL "$launcher" $(b_pids) 2>/dev/null || true
    rm -f /dev/shm/amc_"$robot"_*
  fi
}
trap cleanup EXIT

# The backends. b_start starts the system (returns when started); b_pid C is
# component C's main process; b_ready, b_starting, b_failed, b_restart,
# b_watchdog, b_limit, b_stopped are the patterns of the manager's lines for
# C: ready (READY=1), starting, its process failed, a restart scheduled, the
# watchdog fired, the start limit hit, stopped.
if [ "$backend" = systemd ]; then
  journalctl -f -n 0 -o short-iso-precise --no-hostname >"$log" 2>&1 &
  follower=$!
  sleep 0.5
  b_start() { systemctl start amc.target; }
  b_pid() { systemctl show -p MainPID --value "$(unit "$1")"; }
  b_ready() { echo "systemd\[1\]: Started $(re_unit "$1")"; }
  b_starting() { echo "systemd\[1\]: Starting $(re_unit "$1")"; }
  b_failed() { echo "systemd\[1\]: $(re_unit "$1"): Main process exited, code=(killed|dumped|exited), status=[1-9]"; }
  b_restart() { echo "systemd\[1\]: $(re_unit "$1"): Scheduled restart job"; }
  b_watchdog() { echo "systemd\[1\]: $(re_unit "$1"): Watchdog timeout"; }
  b_limit() { echo "systemd\[1\]: $(re_unit "$1"): Start request repeated too quickly"; }
  b_stopped() { echo "systemd\[1\]: Stopped $(re_unit "$1")"; }
  b_stop() {
    systemctl stop amc.target
    local c i
    for i in $(seq 100); do
      local active=""
      for c in "${order[@]}"; do systemctl -q is-active "$(unit "$c")" && active+=" $c"; done
      [ -n "$active" ] || return 0
      sleep 0.1
    done
    fail "stop: still active 10 s after systemctl stop amc.target:$active"
  }
  # Exit status of each component's last process, as "name status" lines.
  b_exit_statuses() {
    local c
    for c in "${order[@]}"; do
      echo "$c $(systemctl show -p ExecMainStatus --value "$(unit "$c")") $(systemctl show -p Result --value "$(unit "$c")")"
    done
  }
else
  b_start() {
    "${as_amc[@]}" "$bin/amc-launch" --config "$cfg/system.toml" >"$log" 2>&1 &
    launcher=$!
    wait_line "amc-launch +INFO +estimator \(pid [0-9]+\) ready after" 0 30 >/dev/null ||
      fail "start: amc-launch did not start the system within 30 s"
  }
  b_pid() { grep -E "amc-launch +INFO +started $1 \(pid [0-9]+\)" "$log" | tail -n 1 | sed -E 's/.*\(pid ([0-9]+)\).*/\1/'; }
  b_pids() { local c; for c in "${order[@]}"; do b_pid "$c"; done; }
  b_ready() { echo "amc-launch +INFO +$1 \(pid [0-9]+\) ready after"; }
  b_starting() { echo "amc-launch +INFO +started $1 \(pid"; }
  b_failed() { echo "amc-launch +WARN +$1 \(pid [0-9]+\) failed: "; }
  b_restart() { echo "amc-launch +INFO +restarting $1 in "; }
  b_watchdog() { echo "amc-launch +ERROR +$1 \(pid [0-9]+\): watchdog expired"; }
  b_limit() { echo "amc-launch +ERROR +giving up on $1:"; }
  b_stopped() { echo "amc-launch +INFO +$1 \(pid [0-9]+\) stopped: "; }
  b_stop() {
    kill -TERM "$launcher"
    launch_status=0
    wait "$launcher" || launch_status=$?
    launcher=""
  }
  b_exit_statuses() {
    local c line
    for c in "${order[@]}"; do
      line=$(grep -E "$(b_stopped "$c")" "$log" | tail -n 1 || true)
      [ -n "$line" ] || { echo "$c none failed"; continue; }
      if [[ "$line" == *"exit status 0"* ]]; then echo "$c 0 success"; else echo "$c ${line##*stopped: } failed"; fi
    done
  }
fi

# amc-monitor summary for $1 s (the robot up, the modes): OUT/monitor/BACKEND_$2.json; killed if it
# outlives its duration by 20 s.
monitor_for() {
  timeout -s KILL $(( $1 + 20 )) "${as_amc[@]}" "$bin/amc-monitor" summary --system "$cfg/system.toml" --duration "$1" --json "$out/monitor/${backend}_$2.json" \
    --quiet >"$out/${backend}_$2_monitor.log" 2>&1 || fail "$2: amc-monitor failed: $(tail -n 3 "$out/${backend}_$2_monitor.log")"
  say "$2: $(grep "^summary:" "$out/${backend}_$2_monitor.log" | cut -c1-160)"
}
# The time of the first line matching $1 after line $2, within $3 s, or fail with $4.
event() { wait_line "$1" "$2" "$3" || fail "$4"; }
mpc_mode="amc-rt-loop +INFO +mode MPC requested by supervisor"
# Fault $1 begins: once the RT loop is steadily in MPC mode, signal $2 to the MPC. Sets pid (the MPC's),
# mark (the log's line count before) and t_fault.
fault() {
  wait_mpc_steady || fail "$1: the RT loop is not steadily in MPC mode"
  pid=$(b_pid mpc)
  mark=$(lines)
  t_fault=$(now)
  kill "-$2" "$pid"
}
# Fault $1 ends with the MPC restarted: sets t_ready (ready again) and t_back (MPC mode again).
restarted() {
  t_ready=$(event "$(b_ready mpc)" "$mark" 10 "$1: the MPC was not ready again")
  t_back=$(event "$mpc_mode" "$mark" 10 "$1: MPC mode never came back")
  [ "$(b_pid mpc)" != "$pid" ] || fail "$1: the MPC's process is still $pid"
}

# start
t0=$(now)
b_start
t_mpc=$(event "$mpc_mode" 0 20 "start: the MPC never took charge")
figure start_to_mpc "$(ms "$t_mpc" "$t0")"
prev_ready=0
for c in "${order[@]}"; do
  t_starting=$(event "$(b_starting "$c")" 0 1 "start: $c was never started")
  t_ready=$(event "$(b_ready "$c")" 0 1 "start: $c never ready")
  (( t_starting >= prev_ready )) || fail "start: $c started $(ms "$prev_ready" "$t_starting") ms before the one before it was ready"
  prev_ready=$t_ready
done
figure start_to_ready "$(ms "$prev_ready" "$t0")"
monitor_for 3 start
say "start: ${order[*]} ready in that order, each started after the one before was ready"
# The caller's checks of the running system (check_in_container.sh: the services' sandbox).
if declare -F check_running >/dev/null; then check_running "$backend" || fail "start: the running system's checks"; fi

# kill
fault kill KILL
t_lqr=$(rt_lqr_after "$t_fault") || fail "kill: the RT loop did not fall back to LQR"
event "$(b_failed mpc)" "$mark" 5 "kill: the MPC's end was not seen" >/dev/null
event "$(b_restart mpc)" "$mark" 5 "kill: no restart of the MPC was scheduled" >/dev/null
restarted kill
figure kill_to_lqr "$(ms "$t_lqr" "$t_fault")"
figure kill_to_ready "$(ms "$t_ready" "$t_fault")"
figure kill_to_mpc "$(ms "$t_back" "$t_fault")"

# pause: 3 s, no restart
fault pause STOP
t_lqr=$(rt_lqr_after "$t_fault") || { kill -CONT "$pid"; fail "pause: the RT loop did not fall back to LQR"; }
sleep_until $(( t_fault + 3000000000 ))
t_cont=$(now)
kill -CONT "$pid"
t_back=$(event "$mpc_mode" "$mark" 10 "pause: MPC mode never came back")
sleep 1
for p in "$(b_watchdog mpc)" "$(b_failed mpc)" "$(b_restart mpc)"; do
  ! tail -n +"$((mark + 1))" "$log" | grep -qE "$p" || fail "pause: a 3 s stop ended the MPC: $(grep -E "$p" "$log" | tail -n 1)"
done
[ "$(b_pid mpc)" = "$pid" ] || fail "pause: the MPC's process changed"
figure pause_to_lqr "$(ms "$t_lqr" "$t_fault")"
figure cont_to_mpc "$(ms "$t_back" "$t_cont")"

# watchdog
fault watchdog STOP
t_dog=$(event "$(b_watchdog mpc)" "$mark" 13 "watchdog: it did not fire within 13 s of the SIGSTOP")
restarted watchdog
figure stop_to_watchdog "$(ms "$t_dog" "$t_fault")"
figure watchdog_to_ready "$(ms "$t_ready" "$t_dog")"
figure watchdog_to_mpc "$(ms "$t_back" "$t_dog")"

# limit: the MPC fails at start until its start limit
wait_mpc_steady || fail "limit: the RT loop is not steadily in MPC mode"
cp "$cfg/mpc.toml" "$out/mpc.toml.good"
echo "no_such_key = 1" >>"$cfg/mpc.toml"
# The monitor joins while the MPC still runs: a participant that joins after the watchdog's kill can take the
# dead MPC's Fast DDS shared-memory port and then hears nothing from the RT loop (Fast DDS 2.9; one that
# joined before hears it throughout). It counts the time under LQR from the MPC's last tick on.
timeout -s KILL 80 "${as_amc[@]}" "$bin/amc-monitor" summary --system "$cfg/system.toml" \
  --json "$out/monitor/${backend}_limit.json" --quiet >"$out/${backend}_limit_monitor.log" 2>&1 &
monitor=$!
sleep 2
fault limit KILL
t_limit=$(event "$(b_limit mpc)" "$mark" 20 "limit: the start limit was never reached")
starts=$(tail -n +"$((mark + 1))" "$log" | grep -cE "$(b_starting mpc)" || true)
refused=$(tail -n +"$((mark + 1))" "$log" | grep -cE "no_such_key" || true)
(( refused >= 1 )) || fail "limit: the MPC's starts did not refuse its configuration"
if [ "$backend" = systemd ]; then
  [ "$(systemctl show -p ActiveState --value "$(unit mpc)")" = failed ] || fail "limit: $(unit mpc) is not failed"
  say "limit: $(unit mpc) $(systemctl show -p ActiveState --value "$(unit mpc)"), result $(systemctl show -p Result --value "$(unit mpc)")"
fi
figure kill_to_start_limit "$(ms "$t_limit" "$t_fault")"
echo "limit_starts $starts" >>"$figures"
say "limit: $starts starts after the kill, each refused at start; then the start limit"
sleep_until $(( t_limit + 30000000000 ))
kill -TERM "$monitor"
wait "$monitor" || fail "limit: amc-monitor failed: $(tail -n 3 "$out/${backend}_limit_monitor.log")"
monitor=""
say "limit: $(grep "^summary:" "$out/${backend}_limit_monitor.log" | cut -c1-160)"
echo "limit_hold_ms $(ms "$(now)" "$t_limit")" >>"$figures"
echo "limit_watched_after_kill_ms $(ms "$(now)" "$t_fault")" >>"$figures"
left=$(tail -n +"$((mark + 1))" "$log" | grep -E "$mpc_mode|$(b_ready mpc)" || true)
[ -z "$left" ] || fail "limit: the MPC came back: $left"
last_mode=$(rt_modes | tail -n 1)
[[ "$last_mode" == *"mode LQR"* ]] || fail "limit: the RT loop is not in LQR: ${last_mode:-no mode line}"
restore_mpc_config

# stop
mark=$(lines)
t_stop=$(now)
b_stop
t_prev=0
for (( i = ${#order[@]} - 1; i >= 0; i-- )); do
  c=${order[i]}
  [ "$c" = mpc ] && continue  # failed at its start limit: nothing to stop
  t=$(event "$(b_stopped "$c")" "$mark" 5 "stop: $c was not stopped")
  (( t >= t_prev )) || fail "stop: $c stopped before the one started after it"
  t_prev=$t
done
figure stop_all "$(ms "$t_prev" "$t_stop")"
b_exit_statuses >"$out/$backend.exits"
while read -r c status result; do
  if [ "$c" = mpc ]; then continue; fi
  [ "$status" = 0 ] && [ "$result" = success ] || fail "stop: $c ended with status $status ($result)"
done <"$out/$backend.exits"
[ "$backend" != launch ] || [ "$launch_status" -eq 1 ] ||
  fail "stop: amc-launch exited with status $launch_status, not 1 (the MPC gave up)"
shm=$(ls /dev/shm | grep "^amc_" || true)
[ -z "$shm" ] || fail "stop: left in /dev/shm: $shm"
say "stop: reverse order, each exit status 0 (the MPC: $(grep '^mpc ' "$out/$backend.exits" | cut -d' ' -f2-)), no /dev/shm/amc_* left"

# The robot up all along: the sim's last line ("..., up; signal 15").
sim_end=$(grep -E "amc-sim +INFO +stopped at t = " "$log" | tail -n 1)
[[ "$sim_end" == *", up; "* ]] || fail "stop: the robot was not up at the end: ${sim_end:-no line from the sim at its stop}"
echo "PASS [$backend]"
