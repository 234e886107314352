#!/usr/bin/env bash
# What watching costs the running system: the demo (deploy/amc demo, the
# push-recovery scenario) three times back to back for SECONDS each, alone,
# with amc-monitor record FILE.mcap, and with amc-monitor serve and a client
# subscribed to every channel (test/foxglove/subscribe_all.mjs); a table of
# the RT loop's and the MPC's figures of each run (their summaries) and the
# CPU the recorder or server took.
# tools/foxglove/overhead.sh [SECONDS]   (default 40; needs npm ci in test/foxglove)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
seconds="${1:-40}"
bin="$root/build/bin"
out="$(mktemp -d /tmp/amc_overhead.XXXXXX)"
trap 'rm -rf "$out"' EXIT
cpu_s() { awk '{ print ($14 + $15) / 100 }' "/proc/$1/stat"; }  # utime + stime, at 100 ticks/s
for mode in alone record serve; do
  "$root/deploy/amc" demo --duration "$seconds" --summary "$out/$mode.json" >"$out/$mode.log" 2>&1 &
  demo=$!
  sleep 3  # the system up and the MPC in charge
  tool=""
  case "$mode" in
    record) "$bin/amc-monitor" record "$out/run.mcap" --duration $((seconds - 6)) 2>"$out/tool.log" & tool=$! ;;
    serve)
      "$bin/amc-monitor" serve --port 0 --duration $((seconds - 6)) >"$out/tool.log" 2>&1 & tool=$!
      sleep 1
      port=$(sed -n 's#^serving [0-9]* channels on ws://127\.0\.0\.1:\([0-9]*\) .*#\1#p' "$out/tool.log")
      (cd "$root/test/foxglove" && node subscribe_all.mjs "ws://127.0.0.1:$port" $((seconds - 9))) >"$out/client.json" &
      ;;
  esac
  if [ -n "$tool" ]; then
    sleep $((seconds - 7))
    cpu_s "$tool" >"$out/$mode.cpu"
    wait "$tool"
  fi
  wait "$demo"
done
/usr/bin/python3 - "$out" "$seconds" <<'PY'
import json, os, sys
out, seconds = sys.argv[1], float(sys.argv[2])
print(f"| {seconds:.0f} s each | MPC rate (median) | solve (median) | RT period error p99 | max | overruns | falls | max tilt | watcher CPU |")
print("|---|---|---|---|---|---|---|---|---|")
for mode in ("alone", "record", "serve"):
    s = json.load(open(f"{out}/{mode}.json"))
    cpu = "-"
    if os.path.exists(f"{out}/{mode}.cpu"):
        cpu = f"{100 * float(open(f'{out}/{mode}.cpu').read()) / (seconds - 7):.1f} %"
    print(f"| {mode} | {s['mpc_rate_hz_median']} Hz | {s['mpc_solve_ms_median']} ms | {s['rt_period_error_us_p99']} us | "
          f"{s['rt_period_error_us_max']} us | {s['rt_overruns']} | {s['falls']} | {s['max_tilt_rad']} rad | {cpu} |")
if os.path.exists(f"{out}/client.json"):
    c = json.load(open(f"{out}/client.json"))
    print(f"\nserve's client: {c['channels']} channels, {c['messages']} messages, {c['bytes'] / 1e6:.1f} MB in {c['seconds']} s")
if os.path.exists(f"{out}/run.mcap"):
    print(f"record: {os.path.getsize(f'{out}/run.mcap') / 1e6:.1f} MB of MCAP in {seconds - 6:.0f} s")
PY
