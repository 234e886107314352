#!/usr/bin/env bash
# deploy/amc demo --plant-robot and --no-estimation, what they decide before
# the demo builds or starts anything: --help lists them, a missing plant file,
# a plant of another kind than the demo's robot and --no-estimation for a
# system without an estimator are refused with status 2 and a reason. (That
# amc-sim gets the file, and what it does with it: test_sim_process; the
# system with the estimator and without it, amc-launch --without estimator:
# test/system/demo_test.sh mismatch.)
# Usage: demo_plant_test.sh SOURCE_DIR
set -euo pipefail
root="$1"
tmp="$(mktemp -d /tmp/amc_demo_plant_test.XXXXXX)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$root/deploy/amc" demo --help >"$tmp/help" 2>&1 || fail "demo --help failed"
grep -q -- "--plant-robot ROBOT.toml" "$tmp/help" || fail "demo --help does not list --plant-robot: $(cat "$tmp/help")"
grep -q -- "--no-estimation runs the same system without the" "$tmp/help" ||
  fail "demo --help does not say what --no-estimation does: $(cat "$tmp/help")"

# refused CASE STATUS TEXT ARGS...: deploy/amc demo ARGS exits with STATUS and says TEXT.
refused() {
  local what="$1" want="$2" text="$3" status=0
  shift 3
  "$root/deploy/amc" demo "$@" >"$tmp/out" 2>&1 || status=$?
  [ "$status" -eq "$want" ] || fail "$what: status $status, not $want: $(cat "$tmp/out")"
  grep -qF -- "$text" "$tmp/out" || fail "$what: no '$text' in: $(cat "$tmp/out")"
  echo "$what: $(tail -n 1 "$tmp/out")"
}
refused "no file" 2 "demo: no plant robot file '$tmp/none.toml'" --plant-robot "$tmp/none.toml"
refused "no argument" 2 "demo: --plant-robot needs a file" --plant-robot
refused "a cart-pole for the ballbot" 2 \
  "demo: the plant's robot file $root/config/robots/cartpole.toml is not of the kind of $root/config/robots/rezero.toml" \
  --plant-robot "$root/config/robots/cartpole.toml"
refused "a ballbot for the cart-pole" 2 "is not of the kind of $root/config/robots/cartpole.toml" \
  --robot cartpole --plant-robot "$root/config/robots/rezero_mismatch.toml"
refused "no estimator in the cart-pole's system" 2 \
  "demo: --no-estimation: $root/config/cartpole/system.toml starts no estimator" --robot cartpole --no-estimation
