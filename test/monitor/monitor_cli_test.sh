#!/usr/bin/env bash
# amc-monitor's topic tools against the running system, end to end: sim, RT
# loop, MPC, supervisor and estimator under amc-launch (test/system/system_lib.sh) on a
# robot name and DDS domain of their own (155), then:
#   list     every AMC topic the running components use, with its type
#   hz       `hz state` within 5 % of the RT loop's rate (config/rt_loop.toml)
#   echo     20 samples of state as JSON lines that python's json reads
#   status   a block per refresh with every component, the mode and the MPC rate
#   record   3 s of every topic; then the system stops, `play` writes the file
#            into a fresh domain (156) while a second `record` runs there, and
#            the second recording must hold the same samples: per topic the
#            same payload bytes in the same order, every reliable sample, and
#            of the best-effort state topics at least 98 % (a sample lost on
#            the way is not resent; none is lost at the start: play waits 1 s
#            for the recorder to match before its first sample).
#   mcap     the same 3 s also recorded as MCAP (FILE.mcap) at once; played into
#            the fresh domain and recorded again, it must hold the same samples
#            as the MCAP file does (read by `convert` into AMC's format), and
#            the AMC recording converted to MCAP and back keeps every topic's
#            receive times and payloads.
# Arguments: ROOT BIN_DIR. AMC_TEST_KEEP=1 keeps the files.
set -euo pipefail
root="$1"
bin="$2"
name=monitor_cli_test
domain=155
play_domain=156
# shellcheck source=../system/system_lib.sh
. "$root/test/system/system_lib.sh"
mon() { "$bin/amc-monitor" "$@"; }  # foreground only: $! of a function is its subshell, not amc-monitor
py=/usr/bin/python3

start_system
# The robot's state flows once the RT loop runs: the first 20 samples, as JSON lines.
timeout 20 "$bin/amc-monitor" echo state --json --count 20 --system "$tmp/system.toml" >"$tmp/echo.jsonl" \
  || fail "amc-monitor echo state --json --count 20 did not end within 20 s"
[ "$(wc -l <"$tmp/echo.jsonl")" -eq 20 ] || fail "echo printed $(wc -l <"$tmp/echo.jsonl") lines, not 20"
$py -c 'import json,sys;[json.loads(l) for l in sys.stdin]' <"$tmp/echo.jsonl" || fail "echo --json lines are not JSON"
$py - "$tmp/echo.jsonl" "$robot" <<'PY' || fail "echo --json: wrong content"
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
seqs = [r["header"]["seq"] for r in rows]
assert all(r["header"]["robot"] == sys.argv[2] for r in rows), "robot"
assert all(len(r["x"]) == 10 and all(isinstance(v, float) for v in r["x"]) for r in rows), "x"
assert seqs == sorted(seqs) and len(set(seqs)) == 20, f"seqs {seqs}"
PY
# Let the MPC take over before the topics are counted.
wait_line "amc-rt-loop .*mode MPC requested by supervisor" 0 20 >/dev/null || fail "the MPC never took charge"

mon list --system "$tmp/system.toml" --wait 2 --json >"$tmp/list.json" || fail "amc-monitor list failed"
mon list --system "$tmp/system.toml" --wait 1 >"$tmp/list.txt" || fail "amc-monitor list failed"
cat "$tmp/list.txt"
$py - "$tmp/list.json" <<'PY' || fail "list: topics or participants missing"
import json, sys
g = json.load(open(sys.argv[1]))
topics = {t["name"]: t for t in g["topics"]}
# What the running components use (amc-monitor summary of system_lib.sh also reads some):
# writer and reader sides of each, by component.
expect = {
    "amc/state": ("amc::msg::State", 1, 3),                      # rt_loop -> mpc, supervisor, estimator
    "amc/sim/true_state": ("amc::msg::State", 1, 1),             # sim -> summary
    "amc/applied_input": ("amc::msg::AppliedInput", 1, 2),       # rt_loop -> estimator, summary
    "amc/sim/push": ("amc::msg::Push", 0, 1),                    # sim reads
    "amc/mpc/settings": ("amc::msg::MpcSettings", 1, 1),         # supervisor -> mpc
    "amc/mpc/status": ("amc::msg::MpcStatus", 1, 1),             # mpc -> supervisor, summary
    "amc/mode_command": ("amc::msg::ModeCommand", 1, 1),         # supervisor -> rt_loop
    "amc/supervisor/task_command": ("amc::msg::TaskCommand", 0, 1),
    "amc/supervisor/task_result": ("amc::msg::TaskResult", 1, 0),
    "amc/status/component": ("amc::msg::ComponentStatus", 5, 1),  # every component -> supervisor
    "amc/rt_loop/status": ("amc::msg::RtLoopStatus", 1, 1),      # rt_loop -> supervisor/summary
    "amc/estimator/model_estimate": ("amc::msg::ModelEstimate", 1, 4),  # estimator -> mpc, rt_loop, supervisor, summary
}
problems = []
for name, (ty, w, r) in expect.items():
    t = topics.get(name)
    if t is None:
        problems.append(f"{name} not listed")
        continue
    if t["types"] != [ty]: problems.append(f"{name}: types {t['types']}")
    if t["writers"] < w or t["readers"] < r:
        problems.append(f"{name}: {t['writers']} writers {t['readers']} readers, expected at least {w} and {r}")
names = [p["name"] for p in g["participants"]]
# Five components, amc-launch's own if it has one, and the summary monitor; never the listing participant itself.
if len(g["participants"]) < 5: problems.append(f"participants {names}")
for p in problems: print("list:", p, file=sys.stderr)
sys.exit(1 if problems else 0)
PY

rate=$($py -c 'import tomllib,sys; print(tomllib.load(open(sys.argv[1],"rb"))["rt_loop"]["rate_hz"])' "$root/config/rt_loop.toml")
mon hz state --duration 3 --system "$tmp/system.toml" >"$tmp/hz.txt" || fail "amc-monitor hz failed"
cat "$tmp/hz.txt"
measured=$(grep "average rate:" "$tmp/hz.txt" | tail -n 1 | awk '{print $3}')
[ -n "$measured" ] || fail "hz printed no rate"
$py -c 'import sys; r, m = float(sys.argv[1]), float(sys.argv[2]); sys.exit(0 if abs(m - r) <= 0.05 * r else 1)' \
  "$rate" "$measured" || fail "hz state: $measured Hz, not within 5 % of the RT loop's $rate Hz"

# 3 s of everything, with the dashboard running alongside.
"$bin/amc-monitor" status --duration 2.2 --system "$tmp/system.toml" >"$tmp/status.txt" &
status_pid=$!
"$bin/amc-monitor" record "$tmp/a.mcap" --duration 3 --system "$tmp/system.toml" 2>"$tmp/record_mcap.log" &
mcap_pid=$!
mon record "$tmp/a.amcrec" --duration 3 --system "$tmp/system.toml" 2>"$tmp/record_a.log" \
  || fail "amc-monitor record failed: $(cat "$tmp/record_a.log")"
wait "$mcap_pid" || fail "amc-monitor record a.mcap failed: $(cat "$tmp/record_mcap.log")"
cat "$tmp/record_mcap.log"
wait "$status_pid" || fail "amc-monitor status failed"
cat "$tmp/record_a.log"
tail -n 8 "$tmp/status.txt"
[ "$(grep -c "^amc-monitor status" "$tmp/status.txt")" -ge 3 ] || fail "status: fewer than 3 refreshes in 2.2 s"
last_block=$(awk '/^amc-monitor status/{b=""} {b=b $0 "\n"} END{printf "%s", b}' "$tmp/status.txt")
for c in sim rt_loop mpc supervisor estimator; do
  # DEGRADED is a healthy component's answer too: the RT loop says so after a
  # single overrun, which a VM's stall of the vCPU causes now and then.
  echo "$last_block" | grep -qE "^  $c +pid [0-9]+ +(OK|DEGRADED) " ||
    fail "status: component $c not shown with its pid as OK or DEGRADED"
done
echo "$last_block" | grep -q "^mode: MPC" || fail "status: mode not MPC"
echo "$last_block" | grep -qE "^MPC: [1-9][0-9]* Hz" || fail "status: no MPC rate"
echo "$last_block" | grep -q "^RT loop: $rate Hz" || fail "status: no RT loop line"
stop_system >/dev/null

# Play into a fresh domain, the same robot, while a second recorder listens there.
sed -e "s/^domain_id = .*/domain_id = $play_domain/" "$tmp/system.toml" >"$tmp/play.toml"
replay() {  # RECORDING OUT.amcrec: plays the one while recording the other
  "$bin/amc-monitor" record "$2" --system "$tmp/play.toml" 2>"$2.log" &
  local recorder=$!
  sleep 0.5
  mon play "$1" --system "$tmp/play.toml" --wait 1 2>"$1.play.log" || fail "amc-monitor play $1 failed: $(cat "$1.play.log")"
  cat "$1.play.log"
  sleep 0.3
  kill -INT "$recorder"
  wait "$recorder" || fail "amc-monitor record $2 (of the replay) failed: $(cat "$2.log")"
  cat "$2.log"
}
replay "$tmp/a.amcrec" "$tmp/b.amcrec"

cat >"$tmp/compare.py" <<'PY'
import struct, sys
from collections import defaultdict

def read(path):
    # The documented format (components/monitor/include/amc/monitor/record_file.hpp), read independently.
    data = open(path, "rb").read()
    assert data[:8] == b"AMCREC\r\n" and struct.unpack_from("<II", data, 8) == (1, 0), "header"
    i, out = 16, defaultdict(list)
    times = []
    while i < len(data):
        t, n = struct.unpack_from("<QH", data, i); i += 10
        topic = data[i:i + n].decode(); i += n
        (m,) = struct.unpack_from("<I", data, i); i += 4
        out[topic].append(data[i:i + m]); i += m
        times.append(t)
    assert i == len(data), "trailing bytes"
    return out, times

a, ta = read(sys.argv[1])
b, tb = read(sys.argv[2])
best_effort = {"state", "sim/true_state"}
problems = []
for topic in sorted(set(a) | set(b)):
    pa, pb = a.get(topic, []), b.get(topic, [])
    # b must be a subsequence of a: the same bytes in the same order, nothing invented.
    it = iter(pa)
    if not all(any(x == y for y in it) for x in pb):
        problems.append(f"{topic}: replayed payloads are not the recorded ones in order")
    need = int(0.98 * len(pa)) if topic in best_effort else len(pa)
    print(f"{topic}: recorded {len(pa)}, replayed and recorded again {len(pb)} (need >= {need})")
    if len(pb) < need: problems.append(f"{topic}: {len(pb)} of {len(pa)}")
for t in ("state", "sim/true_state", "applied_input", "mpc/status", "rt_loop/status", "status/component"):
    if len(a.get(t, [])) == 0: problems.append(f"the first recording has no {t}")
span_a, span_b = (ta[-1] - ta[0]) / 1e9, (tb[-1] - tb[0]) / 1e9
print(f"time span: recorded {span_a:.3f} s, replayed {span_b:.3f} s")
if abs(span_b - span_a) > 0.05 * span_a + 0.05: problems.append(f"replay took {span_b:.3f} s for {span_a:.3f} s")
for p in problems: print("replay:", p, file=sys.stderr)
sys.exit(1 if problems else 0)
PY
$py "$tmp/compare.py" "$tmp/a.amcrec" "$tmp/b.amcrec" || fail "the replayed recording differs from the original"

# The MCAP recording: played and recorded again, against its own contents (convert reads it).
replay "$tmp/a.mcap" "$tmp/b2.amcrec"
mon convert "$tmp/a.mcap" "$tmp/a2.amcrec" --system "$tmp/system.toml" || fail "amc-monitor convert a.mcap"
$py "$tmp/compare.py" "$tmp/a2.amcrec" "$tmp/b2.amcrec" || fail "the replayed MCAP recording differs from the MCAP file"
mon convert "$tmp/a.amcrec" "$tmp/c.mcap" --system "$tmp/system.toml" || fail "amc-monitor convert a.amcrec"
mon convert "$tmp/c.mcap" "$tmp/c.amcrec" --system "$tmp/system.toml" || fail "amc-monitor convert c.mcap"
$py - "$tmp/a.amcrec" "$tmp/c.amcrec" <<'PY' || fail "AMC's format to MCAP and back changed records"
import struct, sys
from collections import defaultdict
def read(path):
    data, i, out = open(path, "rb").read(), 16, defaultdict(list)
    while i < len(data):
        t, n = struct.unpack_from("<QH", data, i); i += 10
        topic = data[i:i + n].decode(); i += n
        (m,) = struct.unpack_from("<I", data, i); i += 4
        out[topic].append((t, data[i:i + m])); i += m
    return out
a, c = read(sys.argv[1]), read(sys.argv[2])
print("round trip through MCAP:", ", ".join(f"{t} {len(v)}" for t, v in sorted(c.items())))
sys.exit(0 if a == c else 1)
PY
echo "PASS"
