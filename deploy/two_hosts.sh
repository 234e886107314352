# Two hosts on one machine: the robot's and the planner's network namespaces
# joined by a veth pair, for deploy/amc demo --two-hosts and the system tests.
# Sourced (bash); needs root and iproute2 (nftables for loss). Addresses are
# those of the amc_multihost_* profiles (config/dds/profiles.xml), inside the
# namespaces only: nothing is added to the machine's own interfaces.
#
#   two_hosts_up [PREFIX]        namespaces PREFIX-robot and PREFIX-planner (default prefix amc),
#                                link PREFIX-r (10.77.0.1/24) <-> PREFIX-p (10.77.0.2/24);
#                                removes what an earlier run of the same prefix left
#   two_hosts_loss PERCENT       drops PERCENT % of the frames arriving at either end (nftables,
#                                netdev ingress: every frame, IP fragments one by one)
#   two_hosts_loss_off           no more loss (removes two_hosts_loss's rules)
#   two_hosts_cut AT_S FOR_S     in the background: the robot's end down at AT_S s from now, up FOR_S s
#                                later; prints "link down at NS ns", "link up at NS ns" (CLOCK_MONOTONIC)
#   two_hosts_down               stops what runs in the namespaces and removes them (the link and
#                                the rules go with them); safe to call twice, and from a trap
#   in_robot CMD..., in_planner CMD...   run a command on that host

two_hosts_prefix="amc"
two_hosts_cutter=""
two_hosts_robot_address="10.77.0.1"
two_hosts_planner_address="10.77.0.2"

in_robot() { ip netns exec "$two_hosts_prefix-robot" "$@"; }
in_planner() { ip netns exec "$two_hosts_prefix-planner" "$@"; }

two_hosts_down() {
  [ -z "$two_hosts_cutter" ] || kill "$two_hosts_cutter" 2>/dev/null || true
  two_hosts_cutter=""
  local ns pids
  for ns in "$two_hosts_prefix-robot" "$two_hosts_prefix-planner"; do
    ip netns list 2>/dev/null | grep -q "^$ns\( \|\$\)" || continue
    pids="$(ip netns pids "$ns" 2>/dev/null || true)"
    [ -z "$pids" ] || kill -KILL $pids 2>/dev/null || true
    ip netns del "$ns" 2>/dev/null || true
  done
}

two_hosts_up() {
  two_hosts_prefix="${1:-amc}"
  [ "$(id -u)" -eq 0 ] || { echo "two hosts: network namespaces need root" >&2; return 1; }
  command -v ip >/dev/null || { echo "two hosts: ip (iproute2) is missing" >&2; return 1; }
  two_hosts_down
  local r="$two_hosts_prefix-robot" p="$two_hosts_prefix-planner"
  ip netns add "$r"
  ip netns add "$p"
  # Both ends are made inside the robot's namespace, one then moved: none ever exists on the machine itself.
  ip -n "$r" link add "$two_hosts_prefix-r" type veth peer name "$two_hosts_prefix-p"
  ip -n "$r" link set "$two_hosts_prefix-p" netns "$p"
  ip -n "$r" addr add "$two_hosts_robot_address/24" dev "$two_hosts_prefix-r"
  ip -n "$p" addr add "$two_hosts_planner_address/24" dev "$two_hosts_prefix-p"
  local ns
  for ns in "$r" "$p"; do
    ip -n "$ns" link set lo up
  done
  ip -n "$r" link set "$two_hosts_prefix-r" up
  ip -n "$p" link set "$two_hosts_prefix-p" up
}

two_hosts_loss() {
  local percent="$1" ns dev
  command -v nft >/dev/null || { echo "two hosts: nft (nftables) is missing" >&2; return 1; }
  for ns in robot planner; do
    dev="$two_hosts_prefix-${ns:0:1}"
    ip netns exec "$two_hosts_prefix-$ns" nft -f - <<NFT
table netdev amc_loss {
  chain ingress {
    type filter hook ingress device "$dev" priority 0; policy accept;
    numgen random mod 100 < $percent counter drop
  }
}
NFT
  done
}

two_hosts_loss_off() {
  local ns
  for ns in robot planner; do
    ip netns exec "$two_hosts_prefix-$ns" nft delete table netdev amc_loss 2>/dev/null || true
  done
}

# Frames dropped so far by two_hosts_loss at the robot's and the planner's end.
two_hosts_dropped() {
  local ns
  for ns in robot planner; do
    ip netns exec "$two_hosts_prefix-$ns" nft list table netdev amc_loss 2>/dev/null |
      sed -n 's/.*counter packets \([0-9]*\).*/\1/p'
  done
}

# CLOCK_MONOTONIC in ns, the clock of the messages' stamps (date has none).
monotonic_ns() { /usr/bin/python3 -c 'import time; print(time.monotonic_ns())'; }

two_hosts_cut() {
  local at="$1" for_s="$2" r="$two_hosts_prefix-robot" dev="$two_hosts_prefix-r"
  # Each stamp is read before its command: the interpreter's start would make it late.
  ( local t
    sleep "$at"; t="$(monotonic_ns)"; ip -n "$r" link set "$dev" down; echo "link down at $t ns"
    sleep "$for_s"; t="$(monotonic_ns)"; ip -n "$r" link set "$dev" up; echo "link up at $t ns" ) &
  two_hosts_cutter=$!
}
