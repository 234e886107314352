#!/usr/bin/env bash
# AMC's systemd units under a real systemd: a minimal Debian bookworm root
# file system (debootstrap --variant=minbase: systemd, dbus and the run-time
# libraries of AMC's executables, made once and kept in BUILD/systemd-test/
# rootfs), a copy of it with AMC installed by deploy/amc install-units --root,
# booted with systemd-nspawn (systemd as PID 1; --private-network: loopback
# only). Inside, amc-systemd-check.service runs check_in_container.sh (the
# sandbox, then the faults of faults.sh under systemd and under amc-launch)
# and powers the container off. Then, here: the verdict, the figures of
# both side by side, and nothing of the container left running or mounted.
# Usage: systemd_test.sh SOURCE_DIR BUILD_DIR [OUT_DIR]  (as root; OUT_DIR
# default BUILD_DIR/systemd-test/out: logs, figures, the container's journal)
set -euo pipefail
root="$1"
build="$(cd "$2" && pwd)"
base="$build/systemd-test"
out="${3:-$base/out}"
started=$(date +%s)
say() { printf 'systemd-test: %s\n' "$*" >&2; }
fail() { say "FAIL: $*"; exit 1; }
[ "$(id -u)" -eq 0 ] || fail "needs root (debootstrap, systemd-nspawn)"
for tool in debootstrap systemd-nspawn; do
  command -v "$tool" >/dev/null || fail "no $tool: deploy/amc setup installs it (debootstrap, systemd-container)"
done
[ -x "$build/bin/amc-launch" ] || fail "no $build/bin/amc-launch: build first"

# The root file system: remade when the packages it needs change.
exes=(amc-sim amc-rt-loop amc-mpc amc-supervisor amc-estimator amc-launch amc-ctl amc-monitor)
libs=()
for exe in "${exes[@]}"; do
  while read -r lib; do libs+=("$lib"); done < <(ldd "$build/bin/$exe" | awk '$3 ~ /^\// { print $3 }')
done
packages="systemd systemd-sysv dbus"
for lib in $(printf '%s\n' "${libs[@]}" | sort -u); do
  p=$(dpkg -S "$lib" 2>/dev/null || dpkg -S "$(readlink -f "$lib")" 2>/dev/null) || fail "no Debian package has $lib"
  packages+=" ${p%%:*}"
done
packages="$(tr ' ' '\n' <<<"$packages" | sort -u | tr '\n' ',' | sed 's/,$//')"
rootfs="$base/rootfs"
if [ "$(cat "$base/rootfs.packages" 2>/dev/null)" != "$packages" ]; then
  say "making the root file system (debootstrap --variant=minbase bookworm, with $packages)"
  rm -rf "$rootfs" "$rootfs.new" "$base/rootfs.packages"
  mkdir -p "$base"
  t=$(date +%s)
  debootstrap --variant=minbase --include="$packages" bookworm "$rootfs.new" http://deb.debian.org/debian \
    >"$base/debootstrap.log" 2>&1 || { tail -n 20 "$base/debootstrap.log" >&2; fail "debootstrap failed ($base/debootstrap.log)"; }
  rm -rf "$rootfs.new/var/cache/apt/archives/"*.deb
  mv "$rootfs.new" "$rootfs"
  echo "$packages" >"$base/rootfs.packages"
  say "root file system made in $(( $(date +%s) - t )) s ($(du -sh "$rootfs" | cut -f1))"
else
  say "the root file system of $base/rootfs ($(cut -c1-60 "$base/rootfs.packages")...)"
fi

# A fresh copy, AMC installed into it as onto a robot's computer.
work="$base/root"
nspawn=""
tailer=""
cleanup() {
  [ -z "$tailer" ] || kill "$tailer" 2>/dev/null || true
  if [ -n "$nspawn" ] && kill -0 "$nspawn" 2>/dev/null; then
    say "powering the container off"
    kill -TERM "$nspawn" 2>/dev/null || true
    for _ in $(seq 150); do kill -0 "$nspawn" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$nspawn" 2>/dev/null || true
  fi
  return 0
}
trap cleanup EXIT
grep -q " $work" /proc/self/mountinfo && fail "something of an earlier run is still mounted under $work"
rm -rf "$work" "$out"
mkdir -p "$out"
cp -a "$rootfs" "$work"
"$root/deploy/amc" install-units --root "$work" --build-dir "$build" 2>"$out/install.log" ||
  { cat "$out/install.log" >&2; fail "install-units failed"; }
robot="$(sed -n 's/^robot = "\([a-z0-9_]*\)"/\1/p' "$root/config/system.toml")"
# The faults want a robot at rest: the installed system without the demo's pushes.
system="$work/etc/amc/$robot/system.toml"
sed -i -e 's#, "--scenario", "{config_dir}/scenarios/[a-z_]*\.toml"##' \
  -e 's#"--scenario", "{config_dir}/scenarios/[a-z_]*\.toml"##' "$system"
sed -i -e 's# --scenario [^ ]*##' "$work/etc/systemd/system/amc-sim@.service"
! grep -q -- "--scenario" "$system" "$work/etc/systemd/system/amc-sim@.service" ||
  fail "the scenario was not removed from the installed system.toml and amc-sim@.service"
install -d "$work/opt/amc-test"
install -m 0755 "$root/test/systemd/check_in_container.sh" "$root/test/systemd/faults.sh" "$work/opt/amc-test/"
install -m 0644 "$root/test/system/log_lib.sh" "$work/opt/amc-test/"
install -m 0644 "$root/test/systemd/amc-systemd-check.service" "$work/etc/systemd/system/"
ln -s ../amc-systemd-check.service "$work/etc/systemd/system/multi-user.target.wants/amc-systemd-check.service"

# Boot. No systemd on this host to register with: --register=no --keep-unit.
say "booting $work (systemd-nspawn --boot --private-network); the checks' log: $out/check.log"
: >"$out/check.log"
tail -n +1 -F "$out/check.log" 2>/dev/null &
tailer=$!
systemd-nspawn -D "$work" --machine=amc-systemd-test --private-network --register=no --keep-unit --boot \
  --console=passive --bind="$out:/amc-test-out" >"$out/console.log" 2>&1 &
nspawn=$!
deadline=$(( $(date +%s) + 480 ))
while kill -0 "$nspawn" 2>/dev/null && [ "$(date +%s)" -lt "$deadline" ]; do sleep 0.5; done
kill -0 "$nspawn" 2>/dev/null && { cleanup; fail "the container ran past 480 s"; }
status=0
wait "$nspawn" || status=$?
nspawn=""
sleep 0.3
kill "$tailer" 2>/dev/null || true
tailer=""
[ "$status" -eq 0 ] || { tail -n 20 "$out/console.log" >&2; fail "systemd-nspawn exited with status $status"; }

# Nothing of it left: no process inside its root, nothing mounted below it.
left_mounts=$(grep -F " $work" /proc/self/mountinfo || true)
[ -z "$left_mounts" ] || fail "mounted after the container's end: $left_mounts"
left_procs=""
for p in /proc/[0-9]*; do
  r=$(readlink "$p/root" 2>/dev/null || true)
  [[ "$r" == "$work"* ]] && left_procs+=" ${p#/proc/}($(cat "$p/comm" 2>/dev/null))"
done
[ -z "$left_procs" ] || fail "processes left in the container's root:$left_procs"

result="$(cat "$out/result" 2>/dev/null || echo "no result written")"
[ "$result" = PASS ] || fail "$result (logs in $out)"
/usr/bin/python3 "$root/test/systemd/report.py" "$out" || fail "the report"
say "PASS in $(( $(date +%s) - started )) s; container powered off, nothing left running or mounted"
