#!/usr/bin/env bash
# Runs inside the systemd test's container, as amc-systemd-check.service, once
# the container's systemd (PID 1) has booted: the environment the services
# get (the amc user from sysusers.d, their sandbox, real time, loopback
# only), then the faults under systemd, then the same under amc-launch
# (faults.sh). Writes OUT/result (PASS or the failure), OUT/journal.json
# (journalctl -o json of the boot) and what faults.sh writes; the unit powers
# the container off when this ends, whatever the outcome.
# Usage: check_in_container.sh OUT
set -uo pipefail
out="$1"
here="$(cd "$(dirname "$0")" && pwd)"
export TZ=UTC
exec > >(tee -a "$out/check.log") 2>&1
echo "FAIL: the checks did not finish" >"$out/result"
fail() { echo "FAIL: $*"; echo "FAIL: $*" >"$out/result"; journalctl -b -o json --no-pager >"$out/journal.json"; exit 1; }
robot="$(sed -n 's/^robot = "\([a-z0-9_]*\)"/\1/p' /etc/amc/*/system.toml | head -n 1)"
[ -n "$robot" ] || fail "no AMC system under /etc/amc"
echo "systemd $(systemctl --version | head -n 1 | cut -d' ' -f2) as PID 1 ($(cat /proc/1/comm)), robot $robot"

# The amc user: made at boot by systemd-sysusers from /usr/lib/sysusers.d/amc.conf.
amc_uid="$(getent passwd amc | cut -d: -f3)"
[ -n "$amc_uid" ] || fail "no amc user: systemd-sysusers did not make it from /usr/lib/sysusers.d/amc.conf"
journalctl -b -u systemd-sysusers.service -o cat --no-pager | grep -q "amc" ||
  echo "note: systemd-sysusers did not log the amc user's creation"
echo "amc user: uid $amc_uid, $(getent passwd amc | cut -d: -f5-)"

interfaces() { awk -F: 'NR > 2 { gsub(/ /, "", $1); print $1 }' /proc/net/dev | sort | tr '\n' ' '; }
lo_bytes() { awk -F: '$1 ~ /^ *lo$/ { split($2, f, " "); print f[1] }' /proc/net/dev; }
[ "$(interfaces)" = "lo " ] || fail "interfaces other than loopback in the container: $(interfaces)"
lo_before=$(lo_bytes)

# The services' sandbox, read while the system runs under systemd (faults.sh calls this after its start).
check_running() {
  [ "$1" = systemd ] || return 0
  local c unit pid
  for c in "${order[@]}"; do  # faults.sh's: this runs in it
    unit=$(unit "$c")
    pid=$(systemctl show -p MainPID --value "$unit")
    [ "$pid" -gt 0 ] || { echo "$unit has no main process"; return 1; }
    local uid caps nnp seccomp sched
    uid=$(awk '/^Uid:/ { print $2 }' "/proc/$pid/status")
    caps=$(awk '/^CapEff:/ { print $2 }' "/proc/$pid/status")
    nnp=$(awk '/^NoNewPrivs:/ { print $2 }' "/proc/$pid/status")
    seccomp=$(awk '/^Seccomp:/ { print $2 }' "/proc/$pid/status")
    sched=$(chrt -p "$pid" | sed -n 's/.*policy: //p')
    [ "$uid" = "$amc_uid" ] || { echo "$unit runs as uid $uid, not amc ($amc_uid)"; return 1; }
    [ "$caps" = 0000000000000000 ] || { echo "$unit has capabilities $caps"; return 1; }
    [ "$nnp" = 1 ] || { echo "$unit without NoNewPrivileges"; return 1; }
    [ "$seccomp" = 2 ] || { echo "$unit without its system-call filter (Seccomp: $seccomp)"; return 1; }
    echo "$unit: pid $pid, user amc, no capabilities, no new privileges, seccomp filter, $sched," \
      "RLIMIT_RTPRIO $(awk '/^Max realtime priority/ { print $4 }' "/proc/$pid/limits")," \
      "RLIMIT_MEMLOCK $(awk '/^Max locked memory/ { print $4 }' "/proc/$pid/limits")"
  done
  ls -l /dev/shm | grep " amc_" | sed 's/^/segment: /'
  [ -e "/dev/shm/amc_${robot}_gains" ] && [ -e "/dev/shm/amc_${robot}_port" ] ||
    { echo "the services did not make /dev/shm/amc_${robot}_gains and _port"; return 1; }
  # Real time granted, or cleanly done without: each of sim and RT loop says which.
  for c in sim rt-loop; do
    local line
    line=$(journalctl -b -u "amc-$c@$robot.service" -o cat --no-pager | grep -m1 "real time: " || true)
    [[ -n "$line" && ( "$line" != *"refused"* || "$line" == *"(running without)" ) ]] ||
      { echo "amc-$c@$robot.service did not say what real time it got: ${line:-no line}"; return 1; }
    echo "  ${line#*INFO  }" | sed "s/^  /  amc-$c: /"
  done
}
export -f check_running
export amc_uid

"$here/faults.sh" systemd "$out" || fail "the faults under systemd (above)"
# No permission failure in the services' journal: the one refusal expected
# is the real-time line's, where the container's limits (the host's hard
# RLIMIT_RTPRIO and RLIMIT_MEMLOCK, which its systemd cannot raise) stop it.
denied=$(journalctl -b -u "amc-*@*" -o cat --no-pager |
  grep -iE "permission denied|not permitted|EACCES|EPERM|read-only file system" | grep -v "real time: " || true)
[ -z "$denied" ] || fail "permission failures in the services' journal: $denied"
echo "journal: no permission failure from the services"
journalctl -b -o json --no-pager >"$out/journal.json"

"$here/faults.sh" launch "$out" || fail "the faults under amc-launch (above)"

[ "$(interfaces)" = "lo " ] || fail "interfaces other than loopback in the container: $(interfaces)"
lo_after=$(lo_bytes)
echo "network: loopback only; $(( (lo_after - lo_before) / 1000000 )) MB over it during the runs"
(( lo_after > lo_before )) || fail "no traffic on loopback: the DDS traffic went elsewhere"
echo PASS >"$out/result"
echo PASS
