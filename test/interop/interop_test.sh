#!/usr/bin/env bash
# A standard DDS implementation watches AMC: amc-cyclone-echo (Eclipse Cyclone
# DDS, types from Cyclone's idlc on the same idl/ files) subscribes to
# amc/state while the whole system runs under amc-launch over Fast DDS, on a
# robot name and DDS domain of its own (system_lib.sh's start_system; domain
# 160, which no other test uses). Asserts: 20 samples of our robot arrive;
# seq strictly increasing; stamps increasing, about the RT loop's 5 ms apart
# and recent on this host's CLOCK_MONOTONIC; 10 finite state values each (the
# ballbot), angles and rates of a robot that stands; Cyclone's sockets on
# 127.0.0.1 or unicast ports only, no multicast group joined; and the Fast DDS
# side unharmed by the foreign participant (monitor and launcher end cleanly);
# and amc-monitor list, run meanwhile, shows the foreign participant and its
# reader on amc/state (so the monitor watches any vendor's endpoints too).
# Arguments: ROOT BIN_DIR.
set -euo pipefail
root="$1"
bin="$2"
name=interop_test
domain=160
# shellcheck source=../system/system_lib.sh
. "$root/test/system/system_lib.sh"

igmp_before="$(cat /proc/net/igmp)"
start_system
# The RT loop publishes State once it runs; the echo waits for it (20 s at most).
# 1600 samples (8 s): long enough for amc-monitor list to see it; the first 20 are checked.
"$bin/amc-cyclone-echo" "$domain" amc/state "$robot" 1600 30 >"$tmp/echo.out" 2>"$tmp/echo.err" &
echo_pid=$!
# Cyclone's sockets, while it runs (they exist from the domain's creation on).
sockets=""
for _ in $(seq 40); do
  sleep 0.05
  sockets="$(ss -uanp 2>/dev/null | grep "pid=$echo_pid," || true)"
  [ -z "$sockets" ] || break
done
sleep 0.2   # all of them, not the first few
sockets="$(ss -uanp 2>/dev/null | grep "pid=$echo_pid," || echo "$sockets")"
igmp_during="$(cat /proc/net/igmp)"
# Once Cyclone receives (its reader matched), what discovery shows: a new
# participant learns Cyclone's endpoints a moment after Cyclone itself, so
# the listing is taken again (up to 3 times, 2 s each) until its reader is in.
for _ in $(seq 200); do [ -s "$tmp/echo.out" ] && break; sleep 0.05; done
for _ in 1 2 3; do
  "$bin/amc-monitor" list --system "$tmp/system.toml" --wait 2 --json >"$tmp/list.json" 2>"$tmp/list.err" ||
    fail "amc-monitor list failed: $(cat "$tmp/list.err")"
  grep -q '"readers": *4' "$tmp/list.json" && break
done
echo_status=0
wait "$echo_pid" || echo_status=$?
head -n 3 "$tmp/echo.out"
[ "$echo_status" -eq 0 ] || fail "amc-cyclone-echo exited with status $echo_status: $(cat "$tmp/echo.err")"

echo "--- Cyclone's UDP sockets ---"
echo "$sockets"
[ -n "$sockets" ] || fail "no UDP socket of amc-cyclone-echo seen with ss -uanp"
# Local address column (5th): 127.0.0.1:PORT, or the wildcard on a unicast port.
bad=$(echo "$sockets" | awk '{ print $4 }' | grep -vE '^(127\.0\.0\.1|0\.0\.0\.0|\*):[0-9]+$' || true)
[ -z "$bad" ] || fail "amc-cyclone-echo has sockets bound elsewhere than 127.0.0.1: $bad"
[ "$igmp_before" = "$igmp_during" ] || fail "multicast group memberships changed while amc-cyclone-echo ran:
$igmp_during"

/usr/bin/python3 - "$tmp/list.json" <<'PY' || fail "amc-monitor list does not show the Cyclone participant and its reader"
import json, sys
g = json.load(open(sys.argv[1]))
names = [p["name"] for p in g["participants"]]
state = [t for t in g["topics"] if t["name"] == "amc/state"]
print(f"amc-monitor list: participants {names}; amc/state {state}")
# AMC's participants are named amc-<component>; Cyclone's is not.
foreign = [n for n in names if not n.startswith("amc-")]
assert foreign, "no foreign participant"
# The RT loop writes; the MPC, the supervisor, the estimator and Cyclone's echo read.
assert state and state[0]["writers"] == 1 and state[0]["readers"] == 4, "amc/state: 1 writer, 4 readers expected"
PY

/usr/bin/python3 - "$tmp/echo.out" "$robot" <<'PY' || fail "the samples Cyclone received are not the RT loop's State"
import math, sys, time
lines = open(sys.argv[1]).read().split("\n")[:20]
robot = sys.argv[2]
problems = []
samples = []
for line in lines:
    f = dict(kv.split("=", 1) for kv in line.split(" "))
    x = [float(v) for v in f["x"].split(",")] if f["x"] else []
    samples.append((f["robot"], int(f["seq"]), int(f["stamp_ns"]), int(f["nx"]), x))
if len(samples) != 20: problems.append(f"{len(samples)} samples, expected 20")
now = time.monotonic_ns()
for i, (r, seq, stamp, nx, x) in enumerate(samples):
    if r != robot: problems.append(f"sample {i}: robot {r!r}, expected {robot!r}")
    if nx != 10 or len(x) != 10: problems.append(f"sample {i}: nx {nx}, {len(x)} values; the ballbot has 10 states")
    if not all(math.isfinite(v) for v in x): problems.append(f"sample {i}: non-finite x {x}")
    # Angles (even entries but the ball's) and rates of a robot balancing at its goal.
    elif not all(abs(v) < 50 for v in x): problems.append(f"sample {i}: implausible x {x}")
    if not now - 60e9 < stamp <= now: problems.append(f"sample {i}: stamp {stamp} ns is not a recent CLOCK_MONOTONIC time (now {now})")
for i in range(1, len(samples)):
    (_, s0, t0, _, _), (_, s1, t1, _, _) = samples[i - 1], samples[i]
    if not s1 > s0: problems.append(f"seq not increasing: {s0} then {s1}")
    if not t1 > t0: problems.append(f"stamp not increasing: {t0} then {t1}")
if len(samples) == 20 and not problems:
    # The RT loop ticks at 200 Hz: per seq step 5 ms (best effort may skip some).
    per_step = (samples[-1][2] - samples[0][2]) / (samples[-1][1] - samples[0][1])
    if not 4.5e6 < per_step < 5.5e6: problems.append(f"{per_step / 1e6:.3f} ms between seq steps, expected 5")
    print(f"20 samples: seq {samples[0][1]}..{samples[-1][1]}, {per_step / 1e6:.3f} ms per seq step, "
          f"newest {(now - samples[-1][2]) / 1e6:.1f} ms old when checked")
for p in problems: print("out of bounds:", p, file=sys.stderr)
sys.exit(1 if problems else 0)
PY

# The Fast DDS side met a foreign participant and went on: the monitor still
# got its summary, the launcher stops everything with status 0.
stop_system >/dev/null
echo "PASS"
