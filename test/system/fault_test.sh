#!/usr/bin/env bash
# Faults while the robot runs, end to end under amc-launch with the
# supervisor: sim, RT loop, MPC, supervisor on their own robot name and DDS
# domain. Each fault named on the command line, in this order, while the
# robot recovers from a push:
#   kill        SIGKILL of amc-mpc: the RT loop is in LQR within the staleness
#               limit plus one tick (plus the 2 ms its log thread takes, and the
#               clock read of the kill), the launcher restarts the MPC, MPC mode
#               is back within 2 s of the restart, and stays when the killed
#               MPC's participant lease runs out.
#   stop        SIGSTOP of amc-mpc for 3 s, then SIGCONT: LQR as fast; MPC mode
#               back within 2 s of the SIGCONT.
#   nan         amc-mpc --inject nan-gains@8: from then on every schedule's
#               gains are NaN; the RT loop falls back to LQR ("non-finite
#               gains") and no applied torque is ever non-finite.
#   supervisor  SIGKILL of amc-supervisor: the RT loop stays in MPC mode (the
#               MPC's gains stay fresh) and the robot up; the launcher restarts
#               the supervisor. Then a bad task file: amc-ctl task is refused
#               with file:line:column, exit 1, and the running task goes on.
# Over the whole run: no fall, tilt below 0.35 rad. Prints the measured
# latencies. Arguments: ROOT BIN_DIR FAULT... (default: kill stop).
set -euo pipefail
root="$1"
bin="$2"
shift 2
faults=" ${*:-kill stop} "
for f in $faults; do
  case "$f" in kill|stop|nan|supervisor) ;; *) echo "fault_test.sh: unknown fault '$f'" >&2; exit 2 ;; esac
done
has() { [[ "$faults" == *" $1 "* ]]; }
kill_lqr_ms=0 kill_back_ms=0 stop_lqr_ms=0 stop_back_ms=0 nan_lqr_ms=0

name=fault_test
# shellcheck source=system_lib.sh
. "$(dirname "$0")/system_lib.sh"
if has nan; then start_system "" --inject nan-gains@8; else start_system; fi

# Start-up: the supervisor hands the robot to the MPC.
wait_line "amc-rt-loop .*mode MPC requested by supervisor" 0 20 >/dev/null || fail "the MPC never took charge"
sleep 2

# 1. SIGKILL of the MPC right after a push.
if has kill; then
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
# The killed MPC's participant lease (5 s, profiles.xml) runs out while its
# successor drives: that is no fault, the RT loop stays in MPC mode.
mark=$(lines)
sleep_until $(( t_kill + 6500000000 ))
left=$(tail -n +"$((mark + 1))" "$tmp/launch.log" | grep -E "amc-rt-loop +(INFO|WARN) +mode (LQR|HOLD)" || true)
[ -z "$left" ] || fail "kill: the RT loop left MPC mode when the killed MPC's lease ran out: $left"
echo "kill: the restarted MPC kept the robot past the killed one's lease (6.5 s after the kill)"
fi
# 2. SIGSTOP of the MPC for 3 s right after a push.
if has stop; then
wait_mpc_steady || fail "stop: the RT loop is not steadily in MPC mode"
ctl push 1.5 0 >/dev/null || fail "amc-ctl push failed"
sleep 0.2
pid=$(mpc_pid)
[ -n "$pid" ] || fail "no amc-mpc process"
mark=$(lines)
t_stop=$(now)
kill -STOP "$pid"
t_lqr=$(rt_lqr_after "$t_stop") || { kill -CONT "$pid" 2>/dev/null || true; fail "stop: the RT loop did not fall back to LQR"; }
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
# 3. SIGKILL of the supervisor, then a bad task file.
if has supervisor; then
wait_mpc_steady || fail "supervisor: the RT loop is not steadily in MPC mode"
ctl push 0 -1.5 >/dev/null || fail "amc-ctl push failed"
sleep 0.2
pid=$(supervisor_pid)
[ -n "$pid" ] || fail "no amc-supervisor process"
mark=$(lines)
t_sup_kill=$(now)
kill -KILL "$pid"
wait_line "started supervisor \(pid" "$mark" 10 >/dev/null || fail "supervisor: the launcher did not restart the supervisor"
sleep 3
# The RT loop's own mode lines since the kill: none may leave MPC.
left=$(tail -n +"$((mark + 1))" "$tmp/launch.log" | grep -E "amc-rt-loop +(INFO|WARN) +mode (LQR|HOLD)" || true)
[ -z "$left" ] || fail "supervisor: the RT loop left MPC mode after the supervisor's SIGKILL: $left"
echo "supervisor: SIGKILL, restarted by the launcher; the RT loop stayed in MPC mode for the 3 s after"
# The restarted supervisor must hear the MPC again. It usually does within
# 1-2 s; once in CI it had not 4.5 s after the restart, with the MPC solving
# at 200 Hz all along (the new participant not yet matched to the MPC's
# status writer), so wait up to 15 s and say how long it took.
heard=""
for i in $(seq 30); do
  ctl status --timeout 1.0 >"$tmp/status.out" 2>/dev/null || true
  if grep -E "^supervisor " "$tmp/status.out" | grep -qE " ok +station_keeping"; then heard=yes; break; fi
  sleep 0.5
done
[ -n "$heard" ] || fail "supervisor: the restarted supervisor never reported the MPC healthy: $(cat "$tmp/status.out")"
echo "supervisor: the restarted one healthy with the MPC's status $(ms "$(now)" "$t_sup_kill") ms after the kill"
cat >"$tmp/bad_task.toml" <<'TOML'
[task]
name = "bad"
[horizon]
gain_s_per_m = 1.5
max_s = 9.0
TOML
set +e
"$bin/amc-ctl" --system "$tmp/system.toml" task "$tmp/bad_task.toml" >"$tmp/ctl.out" 2>"$tmp/ctl.err"
ctl_status=$?
set -e
[ "$ctl_status" -eq 1 ] || fail "bad task: amc-ctl exited with $ctl_status, not 1 ($(cat "$tmp/ctl.err"))"
grep -qE "bad_task\.toml:5:[0-9]+: .*max_s" "$tmp/ctl.err" || fail "bad task: no file:line:column in: $(cat "$tmp/ctl.err")"
ctl status --timeout 1.5 >"$tmp/status.out" || fail "amc-ctl status failed"
grep -E "^supervisor " "$tmp/status.out" | grep -q "station_keeping" ||
  fail "bad task: the running task did not go on: $(cat "$tmp/status.out")"
echo "bad task: amc-ctl exit 1, $(head -n 1 "$tmp/ctl.err")"
fi
# 4. NaN gains from 8 s after the MPC's start on.
if has nan; then
t_inject=$(wait_line "amc-mpc .*FAULT INJECTED: nan-gains" 0 20) || fail "nan: the injection never happened"
t_lqr=$(rt_lqr_after "$t_inject") || fail "nan: the RT loop did not fall back to LQR"
rt_modes | grep -q "mode LQR: non-finite gains" || fail "nan: the RT loop's fallback was not for the non-finite gains"
nan_lqr_ms=$(ms "$t_lqr" "$t_inject")
echo "nan: LQR ${nan_lqr_ms} ms after the first NaN schedule"
sleep 2
fi

stop_system

# Staleness limit (rt_loop.toml writer_timeout_s / max_schedule_age_s: 0.1 s)
# + one 5 ms tick + the RT loop's 2 ms log drain; 30 ms for reading the clock
# around kill and the log's millisecond stamps on a loaded machine.
"$py" - "$tmp/summary.json" "$kill_lqr_ms" "$kill_back_ms" "$stop_lqr_ms" "$stop_back_ms" "$nan_lqr_ms" <<'PY' || fail "out of bounds"
import json, sys
s = json.load(open(sys.argv[1]))
kill_lqr, kill_back, stop_lqr, stop_back, nan_lqr = map(float, sys.argv[2:7])
problems = []
limit = 100 + 5 + 2 + 30
if kill_lqr > limit: problems.append(f"kill: LQR after {kill_lqr} ms (limit {limit})")
if stop_lqr > limit: problems.append(f"stop: LQR after {stop_lqr} ms (limit {limit})")
if kill_back > 2000: problems.append(f"kill: MPC mode {kill_back} ms after the restart (limit 2000)")
if stop_back > 2000: problems.append(f"stop: MPC mode {stop_back} ms after SIGCONT (limit 2000)")
# The first NaN schedule is refused at the tick that would apply it: after
# the solve that makes it (logged before it), a tick, the log drain.
if nan_lqr > 100: problems.append(f"nan: LQR {nan_lqr} ms after the injection (limit 100)")
if s["nonfinite_torques"] != 0: problems.append(f"{s['nonfinite_torques']} non-finite torques applied")
if s["applied_inputs"] < 1000: problems.append(f"only {s['applied_inputs']} applied inputs seen")
if s["falls"] != 0: problems.append(f"falls {s['falls']}")
if not s["max_tilt_rad"] < 0.35: problems.append(f"max_tilt_rad {s['max_tilt_rad']}")
for p in problems: print("out of bounds:", p, file=sys.stderr)
sys.exit(1 if problems else 0)
PY
echo "PASS"
