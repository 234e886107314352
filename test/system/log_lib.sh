# Reading a running system's log, shared by the system tests (system_lib.sh,
# under amc-launch) and the systemd test (test/systemd, the journal): the
# components write the same lines to either. Set $log to the file the log is
# written to before calling these.
#
# Times are integer nanoseconds since the epoch, compared in the shell: no
# interpreter starts per log line. A line's stamps are ISO 8601 in UTC, as
# the components write them (2026-12-24T22:55:01.253Z) or as
# journalctl -o short-iso-precise does with TZ=UTC (...01.253125+0000).
stamp_re='[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9:.]+(Z|\+0000)'
now() { date -u +%s%N; }
# Waits up to $3 s until the log has a line matching $1 after line $2; prints its time (ns since the epoch).
wait_line() {
  local pattern="$1" after="$2" limit_ns start
  limit_ns=$(seconds_ns "$3")
  start=$(now)
  while :; do
    local line
    line=$(tail -n +"$((after + 1))" "$log" | grep -m1 -E "$pattern" || true)
    if [ -n "$line" ]; then
      date -u -d "$(echo "$line" | grep -oE "$stamp_re" | head -n1)" +%s%N
      return 0
    fi
    (( $(now) - start <= limit_ns )) || return 1
    sleep 0.05
  done
}
lines() { wc -l <"$log"; }
# The RT loop's own mode lines ("mode LQR: MPC silent", "mode MPC"), not the requests it logs.
rt_modes() { grep -E "amc-rt-loop +(INFO|WARN) +mode (MPC|LQR|HOLD)" "$log" | grep -v "requested by" || true; }
# The time a line speaks of: its last stamp (the RT loop's mode lines end with
# the tick's own, "(tick at ...)"; the line's first one is when it was logged).
stamp() { date -u -d "$(echo "$1" | grep -oE "$stamp_re" | tail -n1)" +%s%N; }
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

