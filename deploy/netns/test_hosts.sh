#!/usr/bin/env bash
# Test hosts on one machine: N Linux network namespaces ("hosts") joined by a bridge, for multi-host
# tests of the stack (issue 5). Needs root. Idempotent: `up` again recreates nothing that exists,
# `down` removes only what this script made.
#
#   deploy/netns/test_hosts.sh up N [PREFIX [SUBNET]]   create hosts PREFIX1..PREFIXN (default hovh, 10.77.0)
#   deploy/netns/test_hosts.sh down [PREFIX]            remove them and the bridge
#   deploy/netns/test_hosts.sh multicast on|off [PREFIX] allow or forbid multicast on every host
#   deploy/netns/test_hosts.sh run PREFIXk CMD          run CMD on host k (ip netns exec)
#   deploy/netns/test_hosts.sh list [PREFIX]
#
# Addresses: the documented test subnet 10.77.0.0/24 (host k is 10.77.0.k, the bridge 10.77.0.254
# in the root namespace, so tools there can reach every host). Tests that run at the same time use
# their own PREFIX and SUBNET (10.77.S.0/24, S = 0..255: see tests/cli/test_hosts.sh and
# tests/dds/multihost_*). Each host gets loopback up and a multicast route on its veth, so Fast DDS
# discovery by multicast works between hosts; `multicast off` removes the route and the
# interface's MULTICAST flag (networks where multicast is not allowed: the Discovery Server case).
# Nothing is routed beyond the bridge. Host k's link is PREFIXk-eth (inside) / PREFIXk-br (on the
# bridge): `ip link set PREFIXk-br down` cuts host k off.
set -euo pipefail

cmd="${1:-}"
shift || true

bridge_name() { echo "${1}-bridge" | cut -c1-15; }

up() {
  local n="$1" prefix="${2:-hovh}" subnet="${3:-10.77.0}" br
  [[ "$n" =~ ^[0-9]+$ ]] && [ "$n" -ge 1 ] && [ "$n" -le 200 ] || { echo "error: N must be 1..200, got '$n'" >&2; exit 1; }
  [[ "$subnet" =~ ^10\.77\.([0-9]{1,3})$ ]] && [ "${BASH_REMATCH[1]}" -le 255 ] ||
    { echo "error: SUBNET must be 10.77.S with S in 0..255 (the test network), got '$subnet'" >&2; exit 1; }
  # Letters only: host names are PREFIX + number, so no prefix can be another's plus digits.
  [[ "$prefix" =~ ^[a-z]{1,8}$ ]] || { echo "error: PREFIX must be 1-8 lower-case letters, got '$prefix'" >&2; exit 1; }
  br="$(bridge_name "$prefix")"
  if ! ip link show "$br" >/dev/null 2>&1; then
    ip link add "$br" type bridge
    ip addr add "$subnet.254/24" dev "$br"
  fi
  ip link set "$br" up
  for k in $(seq 1 "$n"); do
    local host="$prefix$k"
    ip netns list | grep -qw "^$host" || ip netns add "$host"
    if ! ip link show "$host-br" >/dev/null 2>&1; then
      ip link add "$host-br" type veth peer name "$host-eth"
      ip link set "$host-eth" netns "$host"
      ip link set "$host-br" master "$br"
    fi
    ip link set "$host-br" up
    ip netns exec "$host" ip link set lo up
    ip netns exec "$host" ip addr replace "$subnet.$k/24" dev "$host-eth"
    ip netns exec "$host" ip link set "$host-eth" up multicast on
    ip netns exec "$host" ip route replace 224.0.0.0/4 dev "$host-eth"
  done
  echo "test hosts ${prefix}1..${prefix}${n} up on $subnet.0/24 (bridge $br)"
}

multicast() {
  local state="$1" prefix="${2:-hovh}"
  case "$state" in on | off) ;; *) echo "error: multicast on|off, got '$state'" >&2; exit 1 ;; esac
  for host in $(ip netns list | awk '{print $1}' | grep -E "^${prefix}[0-9]+$" || true); do
    if [ "$state" = on ]; then
      ip netns exec "$host" ip link set "$host-eth" multicast on
      ip netns exec "$host" ip route replace 224.0.0.0/4 dev "$host-eth"
    else
      ip netns exec "$host" ip route del 224.0.0.0/4 2>/dev/null || true
      ip netns exec "$host" ip link set "$host-eth" multicast off
    fi
  done
  echo "multicast $state on test hosts ${prefix}*"
}

down() {
  local prefix="${1:-hovh}" br
  br="$(bridge_name "$prefix")"
  for host in $(ip netns list | awk '{print $1}' | grep -E "^${prefix}[0-9]+$" || true); do
    ip link del "$host-br" 2>/dev/null || true
    ip netns del "$host"
  done
  ip link del "$br" 2>/dev/null || true
  echo "test hosts ${prefix}* removed"
}

case "$cmd" in
  up) up "${1:?usage: test_hosts.sh up N [PREFIX [SUBNET]]}" "${2:-hovh}" "${3:-10.77.0}" ;;
  multicast) multicast "${1:?usage: test_hosts.sh multicast on|off [PREFIX]}" "${2:-hovh}" ;;
  down) down "${1:-hovh}" ;;
  run)
    host="${1:?usage: test_hosts.sh run HOST CMD...}"
    shift
    exec ip netns exec "$host" "$@"
    ;;
  list) ip netns list | awk '{print $1}' | grep -E "^${1:-hovh}[0-9]+$" || true ;;
  -h | --help | "")
    sed -n '2,25p' "$0" | sed 's/^# \{0,1\}//'
    ;;
  *)
    echo "error: unknown command '$cmd' (up, down, run, list)" >&2
    exit 1
    ;;
esac
