#!/usr/bin/env bash
# deploy/firewall/hov_nft.sh on test hosts (issue 21): host 1 runs a secured participant (the
# reference node, bound to its address), host 2 a secured tool of the deployment, host 3 is not
# in the deployment. Host 3 floods host 1 with copies of a captured announcement (new GUIDs,
# locators at host 3: a third address inside the subnet, which Fast DDS keeps) and counts what
# comes back. Without the rules host 1 answers the copies; with the rules on host 1 nothing comes
# back, the input rule counts the copies it dropped, and host 2 still discovers host 1's writer.
# With --user, the stack's UDP to outside the deployment is dropped too. Needs root and nft;
# skipped (exit 0 with a message) otherwise.
# Usage: firewall_test.sh BIN_DIR REPO_ROOT DOMAIN
set -u
bin="$1"; root="$2"; domain="$3"
hosts="$root/deploy/netns/test_hosts.sh"
nft_rules="$root/deploy/firewall/hov_nft.sh"
prefix="hovfw"      # its own prefix and subnet: runs at the same time as the other netns tests
subnet="10.77.82"
if [ "$(id -u)" != 0 ]; then echo "skip: needs root"; exit 0; fi
if ! command -v nft >/dev/null; then echo "skip: needs nft (apt-get install nftables)"; exit 0; fi
work="$(mktemp -d)"
cleanup() {
  pkill -f "hov_reference.*--domain $domain " 2>/dev/null
  "$hosts" down "$prefix" >/dev/null 2>&1
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL $*"; exit 1; }
export SKIP_DEFAULT_XML_FILE=1

"$hosts" up 3 "$prefix" "$subnet" >/dev/null || fail "up"
"$bin/hov_pki" init "$work/pki" >/dev/null 2>&1 || fail "hov_pki init"
ids="$work/pki/identities"
on() { local h="$1"; shift; "$hosts" run "$prefix$h" "$@"; }

# Host 2 captures an announcement of host 1's participant (it announces itself to its peers).
on 2 "$bin/hov_spdp_flood" capture --domain "$domain" --address "$subnet.2" --timeout 60 --out "$work/announcement.bin" \
  >"$work/capture.out" 2>&1 &
capture=$!
on 1 "$bin/hov_reference" --scenario "$root/deploy/scenarios/a_qpso_mpc_hybrid.yaml" --domain "$domain" \
  --security "$ids/reference" --interface "$subnet.1" --peer "$subnet.2" >"$work/reference.log" 2>&1 &
wait "$capture" || fail "no announcement captured: $(cat "$work/capture.out") $(tail -3 "$work/reference.log")"
cat "$work/capture.out"

flood() {  # FLOOD_NAME SEED VICTIM_PORT: prints the victim's packet count; the flood's lines go to $work/flood_NAME.out
  # (each flood its own victim port: the copies of an earlier one are answered until their lease
  # of 20 s runs out, at the earlier port)
  on 3 "$bin/hov_spdp_flood" flood --in "$work/announcement.bin" --domain "$domain" --target "$subnet.1" --ports all \
    --victim "$subnet.3:$3" --rate 100 --count 300 --listen 5 --seed "$2" >"$work/flood_$1.out" 2>/dev/null ||
    fail "flood $1: $(cat "$work/flood_$1.out")"
  sed -n 's/^victim \([0-9]*\) packets.*/\1/p' "$work/flood_$1.out"
}
topic_list() {
  on 2 "$bin/hov_topic" --domain "$domain" --security "$ids/topic_tool" --interface "$subnet.2" --peer "$subnet.1" \
    list --wait 6 2>/dev/null
}

# 1. No rules: host 1 answers the copies (handshake requests, announcements) at host 3.
open_packets="$(flood open 1 41001)"
echo "without the rules: host 3 got $open_packets packets for 300 copies ($(head -1 "$work/flood_open.out"))"
[ "${open_packets:-0}" -gt 0 ] || fail "without the rules nothing came back: the flood did not reach host 1"

# 2. The rules on host 1 (the deployment: hosts 1 and 2): nothing comes back, the copies are dropped.
on 1 "$nft_rules" apply --domain "$domain" --allow "$subnet.1" --allow "$subnet.2" >/dev/null || fail "apply"
walled_packets="$(flood walled 2 41002)"
dropped="$(on 1 nft list table inet "hov_dds_$domain" | sed -n 's/.*counter packets \([0-9]*\) .*outside the deployment.*/\1/p')"
echo "with the rules: host 3 got $walled_packets packets, host 1 dropped $dropped datagrams of domain $domain"
[ "$walled_packets" = 0 ] || fail "with the rules host 3 still got $walled_packets packets"
[ "${dropped:-0}" -ge 9600 ] || fail "the input rule dropped ${dropped:-0} datagrams, expected the 300 copies x 32 ports"
# The deployment still discovers itself: a new tool on host 2 finds host 1's writer once the copies
# of step 1 (which took host 1's free places before the rules) have outlived their lease (20 s)
# and the tool's re-announcement (every 5 s) is read: within 30 s, as docs/DEPLOYMENT.md states.
start=$SECONDS
until out="$(topic_list)"; grep -qE "^hov/reference +hov::msg::Reference +1 " <<<"$out"; do
  [ $((SECONDS - start)) -lt 40 ] || fail "host 2 did not discover host 1's writer with the rules on within 40 s: $out"
done
echo "with the rules: host 2's tool discovered host 1's writer within $((SECONDS - start)) s of starting to look"

# 3. --user: the stack's UDP goes only to the deployment (a copy sent from an allowed address still
# cannot reflect traffic at host 3). Host 2 is allowed in; the copies point at host 3.
on 1 "$nft_rules" apply --domain "$domain" --allow "$subnet.1" --allow "$subnet.2" --user root >/dev/null || fail "apply --user"
on 2 "$bin/hov_spdp_flood" flood --in "$work/announcement.bin" --domain "$domain" --target "$subnet.1" --ports all \
  --victim "$subnet.3:41003" --rate 100 --count 300 >/dev/null 2>&1 || fail "flood from host 2"
sleep 3
reflected="$(on 1 nft list table inet "hov_dds_$domain" | sed -n 's/.*counter packets \([0-9]*\) .*stack UDP to outside.*/\1/p')"
echo "with --user: host 1 dropped $reflected datagrams its programs sent outside the deployment"
[ "${reflected:-0}" -gt 0 ] || fail "no reflected datagram was dropped"

on 1 "$nft_rules" remove --domain "$domain" >/dev/null || fail "remove"
! on 1 nft list table inet "hov_dds_$domain" >/dev/null 2>&1 || fail "the table is still there after remove"
echo "ok   firewall rules: the flood has no effect with them, the deployment still discovers itself"
