#!/usr/bin/env bash
# deploy/amc install-units into a temporary root, then systemd-analyze verify
# on every unit (any output fails: a warning counts), the security exposure of
# each service (printed; above 2.0 fails), and the installed configuration
# accepted by amc-launch.
# Usage: units_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
root="$1"
build="$2"
tmp="$(mktemp -d /tmp/amc_units_test.XXXXXX)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$root/deploy/amc" install-units --root "$tmp/root" --build-dir "$build" 2>"$tmp/install.log" ||
  { cat "$tmp/install.log" >&2; fail "install-units failed"; }
unitdir="$tmp/root/etc/systemd/system"
robot="$(/usr/bin/python3 -c 'import sys, tomllib; print(tomllib.load(open(sys.argv[1], "rb"))["robot"])' \
  "$root/config/system.toml")"
units=()
for f in "$unitdir"/*@.service; do units+=("$(basename "${f%@.service}")@$robot.service"); done
[ ${#units[@]} -eq 5 ] || fail "expected 5 services, found: ${units[*]}"
[ -f "$unitdir/amc.target" ] || fail "no amc.target"

# ExecStart= and ExecStopPost= name the installed executables as the system in the root sees them.
for f in "$unitdir"/*@.service; do
  for key in ExecStart ExecStopPost; do
    exe="$(sed -n "s/^$key=\([^ ]*\).*/\1/p" "$f")"
    case "$exe" in /opt/amc/bin/*) ;; *) fail "$(basename "$f"): $key= names $exe, not /opt/amc/bin/..." ;; esac
    [ -x "$tmp/root$exe" ] || fail "$(basename "$f"): $key= names $exe, not an executable in the root"
  done
done

# The root as a system: systemd's own units beside AMC's, so verify and security read it as its root.
mkdir -p "$tmp/root/usr/lib/systemd"
cp -a /usr/lib/systemd/system "$tmp/root/usr/lib/systemd/"
verify() { systemd-analyze verify --root="$tmp/root" "$@" 2>&1; }
# The check can fail: a unit with an unknown key makes verify speak.
cp "$unitdir/amc-mpc@.service" "$tmp/amc-mpc@.service.good"
sed -i 's/^\[Service\]/[Service]\nNoSuchKey=1/' "$unitdir/amc-mpc@.service"
[ -n "$(verify "amc-mpc@$robot.service")" ] || fail "systemd-analyze verify ignores the unit files (--root)"
cp "$tmp/amc-mpc@.service.good" "$unitdir/amc-mpc@.service"

for u in "${units[@]}" amc.target; do
  out="$(verify "$u")" || fail "systemd-analyze verify $u failed: $out"
  [ -z "$out" ] || fail "systemd-analyze verify $u is not silent: $out"
  echo "verify $u: clean"
done

for u in "${units[@]}"; do
  line="$(systemd-analyze security --root="$tmp/root" --offline=true --no-pager "$u" 2>&1 | tail -n 1)"
  echo "security: $line"
  score="$(sed -n 's/.*: \([0-9.]*\) [A-Z]*.*/\1/p' <<<"$line")"
  [ -n "$score" ] || fail "no exposure score for $u: $line"
  awk -v s="$score" 'BEGIN { exit !(s <= 2.0) }' || fail "$u: exposure $score above 2.0"
done

"$tmp/root/opt/amc/bin/amc-launch" --config "$tmp/root/etc/amc/$robot/system.toml" --dry-run >"$tmp/plan.txt" ||
  fail "amc-launch refuses the installed configuration: $(cat "$tmp/plan.txt")"
grep -q "$tmp/root/opt/amc/bin/amc-mpc --system $tmp/root/etc/amc/$robot/system.toml" "$tmp/plan.txt" ||
  fail "the installed plan does not run the installed executables: $(cat "$tmp/plan.txt")"
# A system in a folder of its own whose paths reach up (config/cartpole/: ../robots, ../dds): the folders
# they reach come along, and the installed plan's files all exist.
cart="$tmp/cart"
"$root/deploy/amc" install-units --root "$cart" --config "$root/config/cartpole/system.toml" --build-dir "$build" \
  2>"$tmp/install_cart.log" || { cat "$tmp/install_cart.log" >&2; fail "install-units of config/cartpole failed"; }
cart_system="$cart/etc/amc/cartpole/cartpole/system.toml"
[ -f "$cart_system" ] || fail "no $cart_system: $(cd "$cart/etc/amc" && find . | head -20)"
"$cart/opt/amc/bin/amc-launch" --config "$cart_system" --dry-run >"$tmp/plan_cart.txt" ||
  fail "amc-launch refuses the installed cart-pole configuration: $(cat "$tmp/plan_cart.txt")"
grep -q -- "--robot $cart/etc/amc/cartpole/cartpole/../robots/cartpole.toml" "$tmp/plan_cart.txt" ||
  fail "the installed cart-pole plan does not name its robot file: $(cat "$tmp/plan_cart.txt")"
for f in $(grep -o "$cart/etc/amc/[^ ]*\.\(toml\|xml\)" "$tmp/plan_cart.txt" | sort -u); do
  [ -f "$f" ] || fail "the installed cart-pole plan names $f, which was not installed"
done
grep -q "^ExecStart=.*--system /etc/amc/%i/cartpole/system.toml" "$cart/etc/systemd/system/amc-mpc@.service" ||
  fail "the cart-pole's units do not run its installed system file: $(grep ExecStart "$cart/etc/systemd/system/amc-mpc@.service")"
echo "PASS"
