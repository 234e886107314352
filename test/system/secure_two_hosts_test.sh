#!/usr/bin/env bash
# DDS Security between the two hosts: deploy/amc demo --two-hosts --secure
# with credentials made by deploy/amc certs in a temporary folder, then the
# same system without security, each for a while, with a capture of every
# frame on the robot's end of the link during part of it. Arguments: ROOT BIN_DIR.
#
# Secure run (30 s):
#   - no fall, the MPC at 150 Hz or more;
#   - a participant without credentials, in either namespace, sees no AMC
#     topic, receives no State, and its mode command (amc-ctl mode lqr)
#     reaches no one: the RT loop stays in MPC mode (its status, read by an
#     observer) and its log has no mode requested by amc-ctl;
#   - the observer identity reads State, and amc-ctl as the observer is
#     refused a mode_command writer (the permission error);
#   - an identity of another CA sees no topic and is refused at
#     authentication (by itself or by a component, whose log says so);
#   - the capture holds none of the topic names, the type names, the robot's
#     name, nor the bytes of a State sample the observer received then.
# Plain run (14 s): the capture holds all of those, and amc-ctl mode lqr from
# anyone switches the RT loop to LQR (so each check above can fail).
# The namespaces are gone afterwards, also when the test fails.
set -euo pipefail
root="$1"
bin="$2"
# shellcheck source=two_hosts_lib.sh
source "$root/test/system/two_hosts_lib.sh"
two_hosts_test_start secure_test
plain_robot="$root/config/two_hosts/robot.toml"
plain_planner="$root/config/two_hosts/planner.toml"

# Credentials of another CA, for an identity the system must not accept.
"$root/deploy/amc" certs "$tmp/other" --bin-dir "$bin" --config "$plain_robot" >"$tmp/certs.log" 2>&1 ||
  { cat "$tmp/certs.log" >&2; fail "deploy/amc certs"; }

# Waits until the observer (system file $1) receives a State in the robot's namespace.
wait_for_state() {
  local i
  for i in $(seq 1 40); do
    in_robot timeout 2 "$bin/amc-monitor" echo state --count 1 --json --system "$1" >/dev/null 2>&1 && return 0
    sleep 0.5
  done
  return 1
}
# A capture of the robot's end of the link for 6 s while a participant joins
# the robot's host (the planner's components then send it their endpoints'
# discovery data across the link) and the observer prints 40 States.
capture() {  # NAME SYSTEM [--identity ...]
  local name="$1" system="$2"
  shift 2
  in_robot "$py" "$root/test/system/link_capture.py" amc-r 6 "$tmp/$name.cap" 2>>"$tmp/capture.log" &
  local capturer=$!
  sleep 0.5
  in_robot timeout 5 "$bin/amc-monitor" list --wait 3 --system "$system" >"$tmp/$name.joiner.txt" 2>/dev/null || true
  in_robot timeout 4 "$bin/amc-monitor" echo state --count 40 --json --system "$system" >"$tmp/$name.states.jsonl" 2>/dev/null || true
  wait "$capturer" || fail "capture on amc-r"
}
rt_mode() {  # SYSTEM: the RT loop's mode as its status says
  in_robot timeout 4 "$bin/amc-monitor" echo rt_loop/status --count 1 --json --system "$1" 2>/dev/null |
    "$py" -c 'import json, sys; print(json.loads(sys.stdin.readline())["mode"])'
}

# --- the secure run ---
"$root/deploy/amc" demo --two-hosts --secure --certs "$tmp/certs" --bin-dir "$bin" --duration 30 \
  --summary "$tmp/secure.json" >"$tmp/secure_demo.log" 2>&1 &
demo=$!
secure_robot="$logs/robot.toml"
for _ in $(seq 1 100); do grep -q '^\[dds.security\]' "$secure_robot" 2>/dev/null && break; sleep 0.1; done
wait_for_state "$secure_robot" || fail "the observer received no State within 20 s"
capture secure "$secure_robot"
for host in robot planner; do
  plain="$plain_robot"
  [ "$host" = robot ] || plain="$plain_planner"
  "in_$host" timeout 6 "$bin/amc-monitor" list --wait 3 --system "$plain" >"$tmp/rogue_$host.txt" 2>/dev/null ||
    fail "amc-monitor list without credentials in amc-$host"
  grep -q '^topics (0):' "$tmp/rogue_$host.txt" || { cat "$tmp/rogue_$host.txt" >&2; fail "a participant without credentials in amc-$host sees topics"; }
  if "in_$host" timeout 3 "$bin/amc-monitor" echo state --count 1 --json --system "$plain" >"$tmp/rogue_state_$host.txt" 2>/dev/null; then
    fail "a participant without credentials in amc-$host received a State"
  fi
  [ ! -s "$tmp/rogue_state_$host.txt" ] || fail "a participant without credentials in amc-$host printed a State"
done
if in_robot "$bin/amc-ctl" mode lqr --system "$plain_robot" --timeout 3 >"$tmp/rogue_ctl.txt" 2>&1; then
  fail "amc-ctl without credentials delivered a mode command: $(cat "$tmp/rogue_ctl.txt")"
fi
if in_robot "$bin/amc-ctl" --identity observer mode lqr --system "$secure_robot" --timeout 3 >"$tmp/observer_ctl.txt" 2>&1; then
  fail "amc-ctl as the observer delivered a mode command"
fi
grep -q "could not create a DDS writer on 'amc/mode_command' (with DDS Security, identity 'observer' needs its permissions" \
  "$tmp/observer_ctl.txt" || { cat "$tmp/observer_ctl.txt" >&2; fail "amc-ctl as the observer: not the permission error"; }
mode="$(rt_mode "$secure_robot")" || fail "the observer read no rt_loop/status"
[ "$mode" = MODE_MPC ] || fail "the RT loop's mode is $mode after the refused mode commands"
sed "s#^certs_dir = .*#certs_dir = \"$tmp/other\"#" "$secure_robot" >"$tmp/other_robot.toml"
in_robot timeout 8 "$bin/amc-monitor" list --wait 4 --system "$tmp/other_robot.toml" >"$tmp/other_ca.txt" 2>/dev/null ||
  fail "amc-monitor list with another CA's credentials"
wait "$demo" || { cat "$tmp/secure_demo.log" >&2; fail "deploy/amc demo --two-hosts --secure failed"; }
demo=""
cp "$logs/robot.log" "$tmp/secure_robot.log"
cp "$logs/planner.log" "$tmp/secure_planner.log"

# --- the same system without security ---
"$root/deploy/amc" demo --two-hosts --bin-dir "$bin" --duration 14 >"$tmp/plain_demo.log" 2>&1 &
demo=$!
for _ in $(seq 1 100); do grep -q '^\[dds.security\]' "$logs/robot.toml" 2>/dev/null || break; sleep 0.1; done
wait_for_state "$plain_robot" || fail "no State within 20 s without security"
capture plain "$plain_robot"
in_robot "$bin/amc-ctl" mode lqr --system "$plain_robot" --timeout 3 >"$tmp/plain_ctl.txt" 2>&1 ||
  fail "amc-ctl mode lqr without security: $(cat "$tmp/plain_ctl.txt")"
sleep 0.3
plain_mode="$(rt_mode "$plain_robot")" || fail "no rt_loop/status without security"
in_robot "$bin/amc-ctl" mode mpc --system "$plain_robot" --timeout 3 >/dev/null 2>&1 || true
wait "$demo" || { cat "$tmp/plain_demo.log" >&2; fail "deploy/amc demo --two-hosts failed"; }
demo=""
ip netns list | grep -q '^amc-' && fail "namespaces left behind: $(ip netns list)"
[ "$plain_mode" = MODE_LQR ] || fail "without security, amc-ctl mode lqr left the RT loop in $plain_mode"
grep -q "requested by amc-ctl" "$logs/robot.log" || fail "without security, the RT loop logged no mode from amc-ctl"

"$py" - "$tmp" "$bin" <<'PY' || fail "the checks above"
import json, re, struct, subprocess, sys
tmp, bin_dir = sys.argv[1:]
ok = True
def check(cond, what):
    global ok
    print(("ok:   " if cond else "FAIL: ") + what)
    ok = ok and cond

s = json.load(open(f"{tmp}/secure.json"))
check(s["falls"] == 0, f"secure run: no fall ({s['falls']})")
check(s["mpc_rate_hz_median"] >= 150, f"secure run: MPC at {s['mpc_rate_hz_median']:.0f} Hz, at least 150")

for host in ("robot", "planner"):
    log = open(f"{tmp}/secure_{host}.log").read()
    check("requested by amc-ctl" not in log, f"secure run, amc-{host}: no mode requested by amc-ctl in the log")
other = open(f"{tmp}/other_ca.txt").read()
logs = open(f"{tmp}/secure_robot.log").read() + open(f"{tmp}/secure_planner.log").read()
check("topics (0):" in other and "(authenticated)" not in other, "another CA's identity: no topic, no participant authenticated")
check("(refused at authentication)" in other or "refused participant" in logs,
      "another CA's identity refused at authentication (its own list or a component's log)")
check("(authenticated)" in open(f"{tmp}/secure.joiner.txt").read(), "the observer is authenticated")

# What must not cross the link in the clear, and does without security.
table = subprocess.run([f"{bin_dir}/amc-security", "table"], capture_output=True, text=True, check=True).stdout
topics = re.findall(r"^\| `([^`]+)` \|", table, re.M)
names = [b"amc/" + t.encode() for t in topics]
types = [b"amc::msg::" + t.encode() for t in ("State", "AppliedInput", "MpcStatus", "GainSchedule", "ModeCommand",
                                              "RtLoopStatus", "ScheduleLinkStatus", "ComponentStatus")]
def frames(name):
    data, out, i = open(f"{tmp}/{name}.cap", "rb").read(), [], 0
    while i + 4 <= len(data):
        n = struct.unpack_from("<I", data, i)[0]
        out.append(data[i + 4:i + 4 + n])
        i += 4 + n
    return b"\x00".join(out)
def state_patterns(name):
    pats = []
    for line in open(f"{tmp}/{name}.states.jsonl"):
        x = json.loads(line)["x"]
        pats.append(struct.pack("<3d", *x[:3]))
    return pats
for name, secure in (("secure", True), ("plain", False)):
    cap = frames(name)
    pats = state_patterns(name)
    check(len(cap) > 100000 and len(pats) >= 20, f"{name}: {len(cap)} bytes captured, {len(pats)} States received")
    found = {
        "topic names": [n.decode() for n in names if n in cap],
        "type names": [t.decode() for t in types if t in cap],
        "the robot's name": ["rezero"] if b"rezero" in cap else [],
        "a State sample's bytes": [str(sum(p in cap for p in pats))] if any(p in cap for p in pats) else [],
    }
    for what, hits in found.items():
        if secure:
            check(not hits, f"secure capture: none of {what} ({', '.join(hits) or 'none'})")
        else:
            check(bool(hits), f"plain capture: {what} found ({', '.join(hits[:4]) or 'none'})")
sys.exit(0 if ok else 1)
PY
echo "secure two hosts: pass"
