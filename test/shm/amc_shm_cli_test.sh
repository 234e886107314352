#!/usr/bin/env bash
# amc-shm from the outside, on segments of its own (/amc_shm_cli_test_PID*):
#   usage      --help on stdout (0); no command, an unknown one, a missing NAME
#              or an unknown option: exit status 2
#   inspect    a gain schedule with a live writer (layout, "alive"), a
#              segment that is not AMC's (1), one that does not exist (1)
#   remove     refused while the writer lives (1), done with --force or once
#              it is dead (0), and the segment is gone after it
#   clean      keeps a live writer's segment, removes a dead one's, quiet
#              when there is nothing to remove
# Arguments: BIN_DIR (amc-shm and test_shm_peer).
set -uo pipefail
bin="$1"
name="/amc_shm_cli_test_$$"
tmp=$(mktemp -d)
peer_pid=
cleanup() {
  [ -n "$peer_pid" ] && kill "$peer_pid" 2>/dev/null && wait "$peer_pid" 2>/dev/null
  rm -f "/dev/shm$name" "/dev/shm${name}_junk"
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  echo "--- stdout:" >&2; cat "$tmp/out" >&2
  echo "--- stderr:" >&2; cat "$tmp/err" >&2
  exit 1
}
# expect STATUS ARGS...: runs amc-shm ARGS, output in $tmp/out and $tmp/err.
expect() {
  local status="$1"
  shift
  "$bin/amc-shm" "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  [ "$got" -eq "$status" ] || fail "amc-shm $* exited $got, expected $status"
}
has() { grep -qF -- "$2" "$tmp/$1" || fail "no '$2' on $1"; }
# Starts a writer of a 10x3 gain schedule on $name and waits for it to own the segment.
start_writer() {
  "$bin/test_shm_peer" writer "$name" 60 >"$tmp/peer" 2>&1 &
  peer_pid=$!
  for _ in $(seq 100); do
    grep -q '^ready' "$tmp/peer" && return
    sleep 0.05
  done
  fail "test_shm_peer did not get ready"
}
stop_writer() {
  kill "$peer_pid"
  wait "$peer_pid" 2>/dev/null
  peer_pid=
}

expect 0 --help
has out "usage: amc-shm inspect NAME"
expect 2
has err "usage: amc-shm"
expect 2 bogus "$name"
has err "unknown command 'bogus'"
expect 2 inspect
has err "NAME is required"
expect 2 remove "$name" --bad
has err "--bad"
expect 0 inspect --help
has out "Usage: amc-shm inspect"
expect 0 remove --help
has out "--force"

expect 1 inspect "$name"
has err "$name: no such shared-memory segment"

start_writer
expect 0 inspect "$name"
has out "$name: AMC gain schedule"
has out "nx 10  nu 3  capacity 250 steps"
has out "(alive)"
expect 1 remove "$name"
has err "its writer (pid $peer_pid) is alive; stop it first or use --force"
[ -e "/dev/shm$name" ] || fail "a refused remove removed the segment"
expect 0 remove "$name" --force
has out "removed $name"
[ -e "/dev/shm$name" ] && fail "remove --force left the segment"
stop_writer

# A writer killed without its destructor leaves its segment behind, with its pid: dead.
start_writer
stop_writer
expect 0 inspect "${name#/}"  # the leading slash is optional
has out "(dead)"
expect 0 remove "$name"
has out "removed $name"
expect 1 inspect "$name"

# Not AMC's: inspect refuses it by its magic; remove deletes it.
printf 'not a segment header' >"/dev/shm${name}_junk"
expect 1 inspect "${name}_junk"
has err "not an AMC segment (unknown magic"
expect 0 remove "${name}_junk"
# clean ROBOT: the robot's segments ($name is /amc_<robot>_<pid> for robot shm_cli_test): one with a live
# writer stays (and is said), a dead writer's goes, and with nothing left it says nothing of the robot.
robot=shm_cli_test
expect 2 clean
has err "ROBOT is required"
start_writer
expect 0 clean "$robot"
has out "left $name: its writer (pid $peer_pid) is alive"
[ -e "/dev/shm$name" ] || fail "clean removed a live writer's segment"
stop_writer
expect 0 clean "$robot"
has out "removed $name"
[ -e "/dev/shm$name" ] && fail "clean left a dead writer's segment"
expect 0 clean "$robot"
# (Fast DDS segments of other dead processes on this machine may still be reported.)
grep -q "amc_$robot" "$tmp/out" && fail "clean with nothing of the robot's left printed: $(cat "$tmp/out")"
echo "amc-shm: usage, inspect, remove and clean as expected"
