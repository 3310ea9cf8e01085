#!/usr/bin/env bash
# Host firewall rules (nftables) for one DDS domain of the HOV stack (issue 21): what Fast DDS 2.9.1
# cannot refuse by itself, the host does. One table per domain, `inet hov_dds_D`, so the rules of
# one deployment never touch another's or the host's own. Needs root and nft (Debian: nftables).
#
#   deploy/firewall/hov_nft.sh rules  --domain D --allow ADDR... [--port P]... [--user NAME]...   print the ruleset
#   deploy/firewall/hov_nft.sh apply  --domain D --allow ADDR... [--port P]... [--user NAME]...   load it (replaces the table)
#   deploy/firewall/hov_nft.sh remove --domain D                                    delete the table
#   deploy/firewall/hov_nft.sh counters --domain D                                  packets dropped per rule
#
#   --allow ADDR   an IPv4 address of the deployment: every host of the stack file (`address:`) and
#                  every computer that runs its tools. 127.0.0.1 is always allowed.
#   --port P       another UDP port of the deployment treated the same (a Discovery Server's, e.g.
#                  11811: its clients read announcements only from their servers, but a server
#                  takes any client).
#   --user NAME    the user(s) the stack's programs run as (systemd units: User=). With it, only
#                  they may send to the domain's ports over loopback (another local user cannot
#                  flood them), and they may send UDP only to the deployment's addresses (a
#                  forged announcement cannot point them at a third address).
#
# Ports: Fast DDS's default mapping (RTPS 2.3, 9.6.1.1): domain D uses UDP 7400 + 250 D .. + 249
# (discovery and user traffic, multicast and unicast, every participant id).
# What remains possible with these rules: docs/DEPLOYMENT.md, "Announcement floods".
set -euo pipefail

usage() { sed -n '2,25p' "$0" | sed 's/^# \{0,1\}//'; }
fail() { echo "hov_nft.sh: $*" >&2; exit 2; }

cmd="${1:-}"
[ -n "$cmd" ] || { usage; exit 2; }
shift
domain="" allow=() users=() ports=()
while [ $# -gt 0 ]; do
  case "$1" in
    --domain) domain="${2:-}"; shift 2 ;;
    --allow) allow+=("${2:-}"); shift 2 ;;
    --user) users+=("${2:-}"); shift 2 ;;
    --port) ports+=("${2:-}"); shift 2 ;;
    -h | --help) usage; exit 0 ;;
    *) fail "unknown option '$1' (see --help)" ;;
  esac
done
case "$cmd" in rules | apply | remove | counters) ;; -h | --help) usage; exit 0 ;; *) fail "unknown command '$cmd' (rules, apply, remove, counters)" ;; esac
[[ "$domain" =~ ^[0-9]+$ ]] && [ "$domain" -le 232 ] || fail "--domain: expected 0..232 (the DDS domain of the stack), got '$domain'"
table="hov_dds_$domain"
first=$((7400 + 250 * domain))
last=$((first + 249))
dports="$first-$last"
for p in "${ports[@]}"; do
  [[ "$p" =~ ^[0-9]+$ ]] && [ "$p" -ge 1 ] && [ "$p" -le 65535 ] || fail "--port: expected 1..65535, got '$p'"
  dports+=", $p"
done
dports="{ $dports }"

ruleset() {
  local addresses="127.0.0.1" a uids="" u uid
  for a in "${allow[@]}"; do
    [[ "$a" =~ ^([0-9]{1,3})\.([0-9]{1,3})\.([0-9]{1,3})\.([0-9]{1,3})$ ]] &&
      [ "${BASH_REMATCH[1]}" -le 255 ] && [ "${BASH_REMATCH[2]}" -le 255 ] && [ "${BASH_REMATCH[3]}" -le 255 ] &&
      [ "${BASH_REMATCH[4]}" -le 255 ] || fail "--allow: not an IPv4 address: '$a'"
    addresses+=", $a"
  done
  for u in "${users[@]}"; do
    uid="$(id -u "$u" 2>/dev/null)" || fail "--user: no such user: '$u'"
    uids+="${uids:+, }$uid"
  done
  cat <<EOF
table inet $table {
  # The deployment: its hosts and the computers of its tools.
  set deployment {
    type ipv4_addr
    elements = { $addresses }
  }
  chain input {
    type filter hook input priority filter; policy accept;
    # DDS traffic of domain $domain from anywhere else is dropped before Fast DDS reads it.
    udp dport $dports ip saddr != @deployment counter drop comment "domain $domain from outside the deployment"
    meta nfproto ipv6 udp dport $dports counter drop comment "domain $domain over IPv6 (the stack uses UDPv4)"
  }
EOF
  if [ -n "$uids" ]; then
    cat <<EOF
  chain output {
    type filter hook output priority filter; policy accept;
    # Over loopback only the stack's users reach the domain's ports (another local user's flood).
    oifname "lo" udp dport $dports meta skuid != { $uids } counter drop comment "domain $domain from another local user"
    # The stack's users send UDP only to the deployment (no reflection at a third address).
    meta skuid { $uids } ip daddr != @deployment meta l4proto udp counter drop comment "stack UDP to outside the deployment"
  }
EOF
  fi
  echo "}"
}

command -v nft >/dev/null || fail "nft not found (apt-get install nftables)"
case "$cmd" in
  rules) ruleset ;;
  apply)
    [ "${#allow[@]}" -gt 0 ] || fail "--allow: give the address of every host of the deployment"
    rules="$(ruleset)"
    { nft list table inet "$table" >/dev/null 2>&1 && echo "delete table inet $table"; echo "$rules"; } | nft -f - ||
      fail "nft refused the rules (see above)"
    echo "table inet $table loaded: UDP $dports only from 127.0.0.1 ${allow[*]}${users:+, loopback only from ${users[*]}}"
    ;;
  remove)
    if nft list table inet "$table" >/dev/null 2>&1; then nft delete table inet "$table"; fi
    echo "table inet $table removed"
    ;;
  counters)
    nft list table inet "$table" | grep -E "counter|chain" | sed 's/^[[:space:]]*//'
    ;;
esac
