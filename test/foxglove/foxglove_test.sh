#!/usr/bin/env bash
# AMC's MCAP files and live server, read by the Foxglove ecosystem's own
# libraries (this folder's Node project: @mcap/core, @foxglove/omgidl-parser
# and -serialization, @foxglove/ws-protocol with ws), against the running
# system (sim, RT loop, MPC, supervisor, estimator under amc-launch on a
# robot name and DDS domain of their own, 157):
#   experiment  the cart-pole swing-up on the simulated clock, twice: the same run.mcap
#           to the byte, every channel (the topics and the two views) read and decoded;
#   record  10 s of every topic as MCAP, beside amc-monitor hz of the periodic
#           topics and amc-monitor echo state --json: check_mcap.mjs reads the
#           file, decodes every message from its channel's schema, holds the
#           counts to hz's rates (1 %) and 50 states to echo's (field by field);
#   serve   amc-monitor serve on a free port: check_live.mjs subscribes to the
#           state and the two views, decodes 200 states at the RT loop's rate
#           (5 %), the scene's body and the plot at the state's tilt (1e-6 rad),
#           and the states to a concurrent echo's.
# Arguments: ROOT BIN_DIR. AMC_TEST_KEEP=1 keeps the files.
set -euo pipefail
root="$1"
bin="$2"
name=foxglove_test
domain=157
here="$root/test/foxglove"
[ -d "$here/node_modules/@mcap/core" ] \
  || { echo "FAIL: $here/node_modules is missing: run 'npm ci --prefix $here' (deploy/amc test does)" >&2; exit 1; }
# shellcheck source=../system/system_lib.sh
. "$root/test/system/system_lib.sh"
node=node
rate=$($py -c 'import tomllib,sys; print(tomllib.load(open(sys.argv[1],"rb"))["rt_loop"]["rate_hz"])' "$root/config/rt_loop.toml")

# --- amc-experiment: run.mcap of a simulated-clock run, the same twice ---
for run in a b; do
  "$bin/amc-experiment" "$root/config/cartpole/scenarios/swing_up.toml" --out "$tmp/experiment_$run" \
    --config-dir "$root/config" --robot "$root/config/robots/cartpole.toml" >"$tmp/experiment_$run.log" 2>&1 \
    || fail "amc-experiment failed: $(cat "$tmp/experiment_$run.log")"
done
cmp "$tmp/experiment_a/run.mcap" "$tmp/experiment_b/run.mcap" || fail "two runs of one experiment wrote different MCAP files"
(cd "$here" && $node check_mcap.mjs "$tmp/experiment_a/run.mcap" \
   --expect amc/sim/true_state,amc/applied_input,amc/mpc/settings,amc/mpc/status,amc/view/scene,amc/view/plot) \
   >"$tmp/experiment_report.json" || fail "check_mcap.mjs failed on the experiment's run.mcap"
rm -rf "$tmp/experiment_b"

start_system
wait_line "amc-rt-loop .*mode MPC requested by supervisor" 0 30 >/dev/null || fail "the MPC never took charge"

# --- record: 10 s as MCAP, with hz and echo of the same samples ---
periodic="state sim/true_state applied_input mpc/status rt_loop/status"
"$bin/amc-monitor" record "$tmp/run.mcap" --duration 10 --system "$tmp/system.toml" 2>"$tmp/record.log" &
record_pid=$!
hz_pids=()
for t in $periodic; do
  "$bin/amc-monitor" hz "$t" --duration 11 --system "$tmp/system.toml" >"$tmp/hz_${t//\//_}.txt" 2>&1 &
  hz_pids+=($!)
done
sleep 2
timeout 20 "$bin/amc-monitor" echo state --json --count 50 --system "$tmp/system.toml" >"$tmp/echo_state.jsonl" \
  || fail "amc-monitor echo state --json --count 50 did not end within 20 s"
wait "$record_pid" || fail "amc-monitor record failed: $(cat "$tmp/record.log")"
for p in "${hz_pids[@]}"; do wait "$p" || fail "amc-monitor hz failed"; done
cat "$tmp/record.log"
# The last average rate each hz printed, by full topic name.
$py - "$tmp" "$periodic" >"$tmp/rates.json" <<'PY' || fail "hz printed no rate"
import json, re, sys
tmp, topics = sys.argv[1], sys.argv[2].split()
rates = {}
for t in topics:
    lines = re.findall(r"average rate: ([0-9.]+)", open(f"{tmp}/hz_{t.replace('/', '_')}.txt").read())
    assert lines, t
    rates["amc/" + t] = float(lines[-1])
print(json.dumps(rates))
PY
cat "$tmp/rates.json"
# Every AMC topic must be a channel, with samples or not: the names record's last line lists (NAME COUNT ...).
expect=$(sed -n 's/^recorded .* into [^:]*: //p' "$tmp/record.log" | tr ' ' '\n' | awk 'NR % 2 == 1 { printf "%samc/%s", sep, $0; sep = "," }')
[ "$(echo "$expect" | tr ',' '\n' | wc -l)" -ge 14 ] || fail "record listed too few topics: $expect"
(cd "$here" && $node check_mcap.mjs "$tmp/run.mcap" --expect "$expect" --rates "$tmp/rates.json" \
   --echo "amc/state=$tmp/echo_state.jsonl") >"$tmp/mcap_report.json" || fail "check_mcap.mjs failed"
cat "$tmp/mcap_report.json"

# --- serve: a live client ---
"$bin/amc-monitor" serve --port 0 --duration 60 --system "$tmp/system.toml" >"$tmp/serve.log" 2>&1 &
serve_pid=$!
port=""
for _ in $(seq 1 100); do
  port=$(sed -n 's#^serving [0-9]* channels on ws://127\.0\.0\.1:\([0-9]*\) .*#\1#p' "$tmp/serve.log")
  [ -n "$port" ] && break
  sleep 0.1
done
[ -n "$port" ] || fail "amc-monitor serve did not say its port: $(cat "$tmp/serve.log")"
timeout 30 "$bin/amc-monitor" echo state --json --count 200 --system "$tmp/system.toml" >"$tmp/echo_live.jsonl" &
echo_pid=$!
(cd "$here" && $node check_live.mjs "ws://127.0.0.1:$port" --prefix amc --state-hz "$rate" --samples 200 \
   --echo "$tmp/echo_live.jsonl" --echo-lines 200 --timeout 40) >"$tmp/live_report.json" || fail "check_live.mjs failed: $(cat "$tmp/serve.log")"
wait "$echo_pid" || true
cat "$tmp/live_report.json"
kill -INT "$serve_pid"
wait "$serve_pid" || fail "amc-monitor serve failed: $(cat "$tmp/serve.log")"
cat "$tmp/serve.log"
grep -q "served [1-9][0-9]* clients" "$tmp/serve.log" || fail "serve counted no client"

stop_system
echo "PASS: MCAP and the Foxglove server read by the ecosystem's libraries"
