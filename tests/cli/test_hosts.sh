#!/usr/bin/env bash
# deploy/netns/test_hosts.sh: three test hosts come up (twice: idempotent), a node on one host is
# discovered over UDP from another, and down removes every namespace and link (also when this test
# fails: trap). Needs root; skipped (exit 0 with a message) otherwise.
# Usage: test_hosts.sh BIN_DIR REPO_ROOT DOMAIN
set -u
bin="$1"; root="$2"; domain="$3"
hosts="$root/deploy/netns/test_hosts.sh"
prefix="hovtst"   # its own prefix and subnet: runs at the same time as the multihost tests
subnet="10.77.1"
if [ "$(id -u)" != 0 ]; then echo "skip: needs root"; exit 0; fi
trap '"$hosts" down "$prefix" >/dev/null 2>&1; pkill -f "hov_reference.*--domain $domain" 2>/dev/null' EXIT
fail() { echo "FAIL $*"; exit 1; }

"$hosts" up 3 "$prefix" "$subnet" >/dev/null || fail "up"
"$hosts" up 3 "$prefix" "$subnet" >/dev/null || fail "up again"
[ "$("$hosts" list "$prefix" | wc -l)" = 3 ] || fail "expected 3 hosts: $("$hosts" list "$prefix")"
"$hosts" run "${prefix}1" ip -4 addr show | grep -q "$subnet.1/24" || fail "host 1 has no $subnet.1"

"$hosts" run "${prefix}2" "$bin/hov_reference" --scenario "$root/deploy/scenarios/a_qpso_mpc_hybrid.yaml" \
  --domain "$domain" >/dev/null 2>&1 &
out="$("$hosts" run "${prefix}1" "$bin/hov_topic" --domain "$domain" list --wait 4)"
echo "$out"
grep -qE "^hov/reference +hov::msg::Reference +1 " <<<"$out" || fail "host 1 did not discover the reference node of host 2"

"$hosts" down "$prefix" >/dev/null || fail "down"
[ -z "$("$hosts" list "$prefix")" ] || fail "namespaces left after down"
! ip link show | grep -q "$prefix" || fail "links left after down"
echo "ok   test hosts up, discovery across hosts, down"
