#!/usr/bin/env bash
# The ballbot split over two hosts, as deploy/amc demo --two-hosts runs it:
# network namespaces amc-robot (sim, RT loop) and amc-planner (MPC,
# supervisor, estimator) joined by a veth pair, gain schedules over DDS.
# Arguments: ROOT BIN_DIR CASE:
#   split  20 s of the push-recovery demo: no fall, the ball within 5 mm of
#          the goal at the end, the MPC at 150 Hz or more, the link's slack
#          reported; every socket of the components bound to the namespaces'
#          addresses (10.77.0.x), none to any address or a multicast group
#   cut    the link down at 8 s for 2 s: LQR no later than the last schedule's
#          age limit (0.1 s) and one tick (5 ms) after its start, no fall, the
#          MPC in charge again within 1.5 s after the link is back, no
#          non-finite torque
#   loss10 10 % of the frames lost both ways: no fall, the MPC in charge 90 %
#          of the time or more, schedules lost and counted
#   loss30 30 % lost: no fall (the LQR may take over), the MPC's share printed
#   delay  every schedule held 50 ms where it arrives: no fall, the predicted
#          delay follows (latency above 50 ms), prediction error with
#          prediction below the one without
#   reorder schedules out of order from 8 s for 2 s: no fall, the overtaken
#          ones dropped and counted
#   offset the planner's processes' clocks 1000 s ahead: no fall, at the goal,
#          the MPC at 150 Hz or more, nothing refused by the receiver
# For all: no non-finite torque, the applied schedule's number never goes
# back while the MPC is in charge, and the namespaces are gone afterwards
# (also when the test fails).
set -euo pipefail
root="$1"
bin="$2"
kind="$3"
# shellcheck source=two_hosts_lib.sh
source "$root/test/system/two_hosts_lib.sh"
two_hosts_test_start two_hosts_test

args=()
case "$kind" in
  split) args=() ;;
  cut) args=(--fault cut@8:2) ;;
  loss10) args=(--fault loss:10) ;;
  loss30) args=(--fault loss:30) ;;
  delay) args=(--fault delay:50) ;;
  reorder) args=(--fault reorder@8:2) ;;
  offset) args=(--clock-offset-s 1000) ;;
  *) echo "two_hosts_test.sh: unknown case '$kind'" >&2; exit 2 ;;
esac
"$root/deploy/amc" demo --two-hosts --bin-dir "$bin" --duration 20 --summary "$tmp/summary.json" --csv "$tmp/csv" \
  ${args[@]+"${args[@]}"} >"$tmp/demo.log" 2>&1 &
demo=$!
if [ "$kind" = split ]; then
  # Mid-run: what the components have bound in each namespace.
  sleep 10
  ip netns exec amc-robot ss -uanpH >"$tmp/ss_robot.txt" || fail "ss in amc-robot"
  ip netns exec amc-planner ss -uanpH >"$tmp/ss_planner.txt" || fail "ss in amc-planner"
  ip netns exec amc-robot ip maddr show dev amc-r >"$tmp/maddr_robot.txt"
fi
status=0
wait "$demo" || status=$?
demo=""
[ "$status" -eq 0 ] || { cat "$tmp/demo.log" >&2; fail "deploy/amc demo --two-hosts exited with $status"; }
ip netns list | grep -q '^amc-' && fail "namespaces left behind: $(ip netns list)"

"$py" - "$kind" "$tmp" "$logs" <<'PY' || fail "the checks above"
import csv, json, re, sys
kind, tmp, logs = sys.argv[1:]
s = json.load(open(f"{tmp}/summary.json"))
errors = []
def need(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        errors.append(what)
link = s.get("schedule_link")
need(link is not None, "the summary has the schedule link's figures")
need(s["falls"] == 0, f"no fall (falls {s['falls']}, max tilt {s['max_tilt_rad']} rad)")
need(s["nonfinite_torques"] == 0, f"no non-finite torque ({s['nonfinite_torques']})")
backwards, newest = 0, 0  # (no component restarts in these runs: one MPC run, one numbering)
for r in csv.DictReader(open(f"{tmp}/csv/applied_input.csv")):
    if r["mode"] == "0":
        q = int(r["schedule_seq"])
        backwards += q < newest
        newest = max(newest, q)
need(backwards == 0, f"the applied schedule's number never went back under the MPC ({backwards} times)")
share = 1 - s["fallback_s"] / s["duration_s"]
print(f"MPC share {share * 100:.1f} %, link {link}")
if kind in ("split", "offset"):
    need(s["final_goal_distance_m"] < 0.005, f"final distance {s['final_goal_distance_m']} m < 5 mm")
    need(s["mpc_rate_hz_median"] >= 150, f"MPC {s['mpc_rate_hz_median']} Hz >= 150 Hz")
    if link:
        need(link["applied"] > 0 and "slack_s_p99_max" in link,
             f"slack p99 reported: {link.get('slack_s_p99_max')} s, {link['applied']} schedules applied")
        need(link["refused"] == 0, f"no schedule refused ({link['refused']})")
if kind == "split":
    for host in ("robot", "planner"):
        rows = [l.split() for l in open(f"{tmp}/ss_{host}.txt") if "amc-" in l]
        need(len(rows) >= 4, f"{host}: {len(rows)} UDP sockets of AMC's components")
        bad = [r[3] for r in rows if not r[3].startswith("10.77.0.")]
        need(not bad, f"{host}: every socket bound to 10.77.0.x (others: {bad})")
    groups = [l.split()[1] for l in open(f"{tmp}/maddr_robot.txt") if l.strip().startswith("inet ")]
    need(groups == ["224.0.0.1"], f"robot's link: multicast groups {groups} (only the kernel's all-hosts group)")
elif kind == "loss10":
    need(share >= 0.9, f"MPC share {share * 100:.1f} % >= 90 %")
    need(link is not None and link["lost"] > 0, "schedules lost and counted")
elif kind == "loss30":
    need(link is not None and link["applied"] > 0, "schedules still arrive")
elif kind == "delay":
    need(link is not None and link["latency_s_p50_median"] > 0.05, "latency above the 50 ms hold")
    need(0 < s["prediction_error_median"] < s["prediction_error_without_median"],
         f"prediction error {s['prediction_error_median']} < {s['prediction_error_without_median']} without")
elif kind == "reorder":
    need(link is not None and link["out_of_order"] > 0, "overtaken schedules dropped and counted")
elif kind == "cut":
    times = dict((m.group(1), int(m.group(2))) for m in
                 (re.match(r"link (down|up) at (\d+) ns", l) for l in open(f"{logs}/link.log")) if m)
    need("down" in times and "up" in times, f"the link was cut and restored: {times}")
    rows = list(csv.DictReader(open(f"{tmp}/csv/applied_input.csv")))
    ticks = [(int(r["stamp_ns"]), int(r["mode"]), float(r["schedule_age_s"])) for r in rows]
    down, up = times["down"], times["up"]
    lqr = next((i for i, t in enumerate(ticks) if t[0] >= down and t[1] == 1), None)
    need(lqr is not None, "LQR after the cut")
    if lqr is not None:
        last = ticks[lqr - 1]
        start = last[0] - last[2] * 1e9
        late = (ticks[lqr][0] - start) * 1e-9
        need(last[1] == 0 and late <= 0.1 + 0.005 + 1e-4,
             f"LQR {late * 1e3:.1f} ms after the last schedule's start (its age limit 100 ms + a tick)")
    back = None
    for i, t in enumerate(ticks):
        if t[0] >= up and t[1] == 0 and all(u[1] == 0 for u in ticks[i:i + 200]):
            back = (t[0] - up) * 1e-9
            break
    need(back is not None and back <= 1.5, f"MPC in charge again {back} s after the link is back (<= 1.5 s)")
sys.exit(1 if errors else 0)
PY
echo "PASS: two hosts, $kind"
