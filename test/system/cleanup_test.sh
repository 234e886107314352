#!/usr/bin/env bash
# A system test that fails removes what it made: runs system_lib.sh's
# start_system in a child shell that then fails on purpose (as a real test's
# fail() does, after SIGKILL-worthy trouble), and checks that the child's
# exit leaves no process of that system and none of the robot's segments in
# /dev/shm. Arguments: ROOT BIN_DIR.
set -euo pipefail
root="$1"
bin="$2"
domain=157
run_info="$(mktemp /tmp/amc_cleanup_test_run.XXXXXX)"
trap 'rm -f "$run_info"' EXIT

set +e
bash -c '
  set -euo pipefail
  root="$1"; bin="$2"; domain="$3"; name=cleanup_test
  . "$root/test/system/system_lib.sh"
  echo "$robot $tmp" >"$4"
  start_system
  wait_line "amc-rt-loop .*mode MPC requested by supervisor" 0 20 >/dev/null || fail "the MPC never took charge"
  [ -n "$(ls /dev/shm/amc_"$robot"_* 2>/dev/null)" ] || fail "no segments of $robot while running"
  fail "on purpose, to see what a failed test leaves"
' _ "$root" "$bin" "$domain" "$run_info" 2>"$run_info.err"
status=$?
set -e
read -r robot tmp <"$run_info"
if ! grep -q "FAIL: on purpose" "$run_info.err"; then
  cat "$run_info.err" >&2
  rm -f "$run_info.err"
  echo "FAIL: the child did not get as far as its deliberate failure (status $status)" >&2
  exit 1
fi
rm -f "$run_info.err"
[ "$status" -eq 1 ] || { echo "FAIL: the failing child exited with $status, not 1" >&2; exit 1; }
sleep 0.2
left="$(ls /dev/shm/amc_"$robot"_* 2>/dev/null || true)"
[ -z "$left" ] || { echo "FAIL: left in /dev/shm after the failed run: $left" >&2; exit 1; }
procs="$(pgrep -af "$tmp/system.toml" || true)"
[ -z "$procs" ] || { echo "FAIL: processes of the failed run still there: $procs" >&2; exit 1; }
[ ! -e "$tmp" ] || { echo "FAIL: $tmp still there" >&2; exit 1; }
echo "PASS: the failed run of $robot left no segment, no process, no folder"
