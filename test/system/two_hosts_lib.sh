# What the two-host system tests share (sourced, bash, after root and bin are
# set): deploy/two_hosts.sh (in_robot, in_planner, two_hosts_down), a
# temporary folder $tmp, $demo for the pid of a running deploy/amc demo, and
# at exit the demo stopped, both namespaces removed and $tmp deleted, also
# when the test fails; fail prints the hosts' last log lines and exits 1.
# two_hosts_test_start NAME
two_hosts_test_start() {
  # shellcheck source=../../deploy/two_hosts.sh
  source "$root/deploy/two_hosts.sh"
  py=/usr/bin/python3
  tmp="$(mktemp -d "/tmp/amc_$1.XXXXXX")"
  demo=""
  logs="$(dirname "$bin")/demo"
  trap two_hosts_test_cleanup EXIT
  [ "$(id -u)" -eq 0 ] || fail "network namespaces need root"
}
two_hosts_test_cleanup() {
  [ -z "$demo" ] || kill -INT "$demo" 2>/dev/null || true
  [ -z "$demo" ] || wait "$demo" 2>/dev/null || true
  two_hosts_down
  rm -rf "$tmp"
}
fail() {
  echo "FAIL: $*" >&2
  tail -n 30 "$logs/robot.log" "$logs/planner.log" >&2 || true
  exit 1
}
