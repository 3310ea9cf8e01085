#!/usr/bin/env bash
# The deployment's PKI tool (hov_pki, tools/pki/hov_pki): init creates every file of the contract,
# the certificates' subjects are the permissions' subject names, verify passes and names a
# tampered file, a re-run keeps the CA and the keys, --force replaces them, the permissions give
# each identity what the policy says, `identity` adds a restricted identity, and a bad policy
# is an error naming file, key and line (read by hov_pki_policy, which hov_pki finds next to
# itself or by $HOV_PKI_POLICY). Everything happens in a temporary directory.
# Usage: pki_test.sh PATH_TO_hov_pki REPO_ROOT
set -u
pki="$1"
root="$2"
policy_tool="$(dirname "$pki")/hov_pki_policy"
unset HOV_PKI_POLICY
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
failures=0
passed=0
ok() { echo "ok   $*"; passed=$((passed + 1)); }
bad() { echo "FAIL $*"; failures=$((failures + 1)); }
check() {  # DESCRIPTION COMMAND...: the command must succeed
  local what="$1"; shift
  if "$@"; then ok "$what"; else bad "$what"; fi
}

policy="$root/deploy/security/policy.yaml"
names=(vehicle reference observer kinematics dynamics allocator monitor recorder fault_tool detector topic_tool player)
# A PKI for live stacks (the default) issues all but the replay-only player (issue 21).
live_names=(vehicle reference observer kinematics dynamics allocator monitor recorder fault_tool detector topic_tool)
files=(identity_ca.pem permissions_ca.pem governance.p7s cert.pem key.pem permissions.xml permissions.p7s)
dir="$tmp/pki"

fingerprint() { openssl x509 -in "$1" -noout -fingerprint -sha256; }
subject() { local s; s="$(openssl x509 -in "$1" -noout -subject -nameopt RFC2253)"; echo "${s#subject=}"; }
subject_name() { sed -n 's/^ *<subject_name>\(.*\)<\/subject_name>$/\1/p' "$1"; }
published() {  # PERMISSIONS_XML -> the topics of <publish>, one a line
  awk '/<publish>/ { p = 1 } /<\/publish>/ { p = 0 } p && /<topic>/ { gsub(/.*<topic>|<\/topic>.*/, ""); print }' "$1"
}
subscribed() {
  awk '/<subscribe>/ { p = 1 } /<\/subscribe>/ { p = 0 } p && /<topic>/ { gsub(/.*<topic>|<\/topic>.*/, ""); print }' "$1"
}
signed_content() {  # P7S CA -> the content (as Fast DDS reads it: S/MIME, text/plain)
  openssl smime -verify -text -in "$1" -CAfile "$2" 2>/dev/null | tr -d '\r'
}
chains() { openssl verify -CAfile "$2" "$1" >/dev/null 2>&1; }  # CERT CA
key_sums() { (cd "$dir" && sha256sum ca/ca.key.pem identities/*/key.pem); }

# --- help ---
out="$("$pki" --help)"; check "--help: exit 0, names the commands" grep -q "init DIR" <<<"$out"
for c in init identity list verify; do
  out="$("$pki" "$c" --help)"; st=$?
  if [ "$st" = 0 ] && grep -q "^Usage: hov_pki $c" <<<"$out"; then ok "$c --help"; else bad "$c --help (exit $st): $out"; fi
done
check "init --help names the default policy of the repository" grep -qF "$policy" <<<"$("$pki" init --help)"
# The unconfigured script in the source tree finds the repository relative to itself.
check "tools/pki/hov_pki (source) finds the default policy" grep -qF "$(cd "$root" && pwd)/deploy/security/policy.yaml" \
  <<<"$(bash "$root/tools/pki/hov_pki" init --help)"
# HOV_DATA_DIR names the data directory (an installed hov_pki finds ../share/hov_ftc itself, tests/cli/package_test.sh).
check "HOV_DATA_DIR: its security/policy.yaml is the default" grep -qF "$(cd "$root/deploy" && pwd -P)/security/policy.yaml" \
  <<<"$(HOV_DATA_DIR="$root/deploy" "$pki" init --help)"
out="$(HOV_DATA_DIR="$tmp/nowhere" "$pki" init "$tmp/nodata" 2>&1)"; st=$?
check "HOV_DATA_DIR without a policy: exit 1, what was tried" test "$st" = 1 -a \
  "$out" = "hov_pki: cannot find the data directory (tried $tmp/nowhere; set HOV_DATA_DIR) for security/policy.yaml; give --policy FILE"
"$pki" frobnicate >/dev/null 2>&1; st=$?; check "unknown command: exit 2" test "$st" = 2
check "--help names the policy reader" grep -qF 'hov_pki_policy' <<<"$("$pki" --help)"

# --- hov_pki_policy: the policy reader (the system's topics from common/middleware/topics.hpp) ---
all_topics="hov/state, hov/reference, hov/current_estimate, hov/speed_command, hov/wrench, hov/thruster_command, hov/thruster_health, hov/diagnosis, hov/allocation_status, hov/component_status"
out="$("$policy_tool" --help)"; st=$?
check "hov_pki_policy --help: exit 0, usage, the topic table's topics" \
  test "$st" = 0 -a -n "$(grep '^Usage: hov_pki_policy' <<<"$out")" -a -n "$(grep -F "  $all_topics" <<<"$out")"
"$policy_tool" >/dev/null 2>&1; st=$?; check "hov_pki_policy without a file: exit 2" test "$st" = 2
out="$("$policy_tool" "$policy")"; st=$?
check "hov_pki_policy prints the project's policy: one line per identity, in order" \
  test "$st" = 0 -a "$(cut -d' ' -f1 <<<"$out" | tr '\n' ' ')" = "${names[*]} "
check "... NAME LINE DOMAINS TOPIC...: allocator" \
  test "$(grep '^allocator ' <<<"$out")" = "allocator $(grep -n '^allocator:' "$policy" | cut -d: -f1) all hov/thruster_command hov/allocation_status"
check "... the player is for replay PKIs only" \
  test "$(grep '^player ' <<<"$out")" = "player $(grep -n '^player:' "$policy" | cut -d: -f1) replay hov/state hov/reference hov/current_estimate hov/speed_command hov/wrench"
expect_policy_output() {  # NAME EXPECTED_OUTPUT CONTENT: hov_pki_policy accepts it, silently, printing exactly that
  local f="$tmp/good_$1.yaml" out st
  printf '%s' "$3" >"$f"
  out="$("$policy_tool" "$f" 2>"$tmp/stderr")"; st=$?
  if [ "$st" = 0 ] && [ "$out" = "$2" ] && [ ! -s "$tmp/stderr" ]; then ok "policy ($1) read as: ${out//$'\n'/; }"
  else bad "policy ($1): exit $st, expected 0, '$2', nothing on stderr; got '$out', stderr: $(cat "$tmp/stderr")"; fi
}
expect_policy_output flow $'vehicle 1 all hov/state hov/thruster_health\nmonitor 3 all' \
  $'vehicle: [hov/state, hov/thruster_health]   # comment\n\nmonitor: []\n'
# YAML's other spellings of the same list (block style, quotes) and the long form {publish: [...]}.
expect_policy_output block $'vehicle 1 all hov/state hov/thruster_health\nmonitor 4 all' \
  $'vehicle:\n  - hov/state\n  - "hov/thruster_health"\nmonitor: []\n'
expect_policy_output long_form $'vehicle 1 all hov/state\nmonitor 2 all\nplayer 3 replay hov/state' \
  $'vehicle: {publish: [hov/state]}\nmonitor: {}\nplayer: {publish: [hov/state], domains: replay}\n'
expect_policy_output empty '' $'# nobody\n'
out="$("$policy_tool" "$root/deploy/security/governance.xml.in" 2>&1)"; st=$?
check "hov_pki_policy refuses a file that is not a policy (exit 1)" test "$st" = 1
out="$("$policy_tool" --identity x --publish 'hov/wrench,hov/state,hov/wrench' 2>&1)"; st=$?
check "hov_pki_policy --identity: the topics once each ($out)" test "$st|$out" = "0|x - all hov/wrench hov/state"
out="$("$policy_tool" --identity x --publish '' 2>&1)"; st=$?
check "hov_pki_policy --identity --publish '': no topics ($out)" test "$st|$out" = "0|x - all"
printf 'player: {publish: [hov/state], domains: live}\n' >"$tmp/bad_scope.yaml"
out="$("$policy_tool" "$tmp/bad_scope.yaml" 2>&1)"; st=$?
check "a domains value other than all or replay is an error naming file, key and line ($out)" \
  test "$st|$out" = "1|error: $tmp/bad_scope.yaml: player.domains (line 1): unknown value 'live'; expected one of: all, replay"

# --- init (default policy) ---
out="$("$pki" init "$dir" 2>&1)"; st=$?
if [ "$st" = 0 ]; then ok "init exit 0"; else bad "init exit $st: $out"; fi
missing=""
for f in ca/ca.key.pem ca/ca.cert.pem governance.xml governance.p7s; do [ -f "$dir/$f" ] || missing="$missing $f"; done
for n in "${live_names[@]}"; do for f in "${files[@]}"; do [ -f "$dir/identities/$n/$f" ] || missing="$missing $n/$f"; done; done
check "init created all files (11 identities x 7 + CA + governance)${missing:+; missing:$missing}" test -z "$missing"
check "exactly the policy's 11 identities for live stacks" test "$(ls "$dir/identities" | sort | tr '\n' ' ')" = \
  "$(printf '%s\n' "${live_names[@]}" | sort | tr '\n' ' ')"
check "the player is not issued, and init says why" \
  test -n "$(grep -x 'player       not issued: replay only (hov_pki init OTHER_DIR --purpose replay)' <<<"$out")" -a ! -e "$dir/identities/player"
check "init says what it made" grep -q "^done: $dir (11 of the 12 identities of $policy, 0 added; domains 0-232; for live stacks)$" <<<"$out"
# The deployment's name: the directory's and a random suffix, recorded (issue 21: two PKIs made in
# directories of the same name had identical CA and OU names).
dep="$(sed -n 's/^deployment=//p' "$dir/hov_pki.conf")"
check "the deployment is recorded as pki-XXXXXXXX (got '$dep')" grep -qxE 'pki-[0-9a-f]{8}' <<<"$dep"
check "CA subject is CN=HOV $dep CA,O=HOV" test "$(subject "$dir/ca/ca.cert.pem")" = "CN=HOV $dep CA,O=HOV"
mkdir -p "$tmp/other"
"$pki" init "$tmp/other/pki" >/dev/null 2>&1
dep2="$(sed -n 's/^deployment=//p' "$tmp/other/pki/hov_pki.conf")"
check "a second PKI in a directory of the same name: other CA and OU names ($dep2)" \
  test -n "$dep2" -a "$dep2" != "$dep" -a "$(subject "$tmp/other/pki/ca/ca.cert.pem")" != "$(subject "$dir/ca/ca.cert.pem")" \
  -a "$(subject "$tmp/other/pki/identities/vehicle/cert.pem")" = "CN=vehicle,OU=$dep2,O=HOV"
rm -rf "$tmp/other"
check "CA key is ECDSA P-256" grep -q 'ASN1 OID: prime256v1' <<<"$(openssl pkey -in "$dir/ca/ca.key.pem" -noout -text)"
check "CA certificate is a CA" grep -q 'CA:TRUE' <<<"$(openssl x509 -in "$dir/ca/ca.cert.pem" -noout -text)"
check "vehicle key is ECDSA P-256" grep -q 'ASN1 OID: prime256v1' <<<"$(openssl pkey -in "$dir/identities/vehicle/key.pem" -noout -text)"
check "vehicle certificate signed with ecdsa-with-SHA256" \
  grep -q 'Signature Algorithm: ecdsa-with-SHA256' <<<"$(openssl x509 -in "$dir/identities/vehicle/cert.pem" -noout -text)"
check "key.pem is private (mode 600)" test "$(stat -c %a "$dir/identities/vehicle/key.pem")" = 600

# Certificates and their permissions.
bad_subjects=""
for n in "${live_names[@]}"; do
  d="$dir/identities/$n"
  s="$(subject "$d/cert.pem")"
  [ "$s" = "CN=$n,OU=$dep,O=HOV" ] && [ "$(subject_name "$d/permissions.xml")" = "$s" ] &&
    [ "$(signed_content "$d/permissions.p7s" "$d/permissions_ca.pem" | subject_name /dev/stdin)" = "$s" ] ||
    bad_subjects="$bad_subjects $n(cert '$s', permissions '$(subject_name "$d/permissions.xml")')"
done
check "every certificate's subject is CN=NAME,OU=$dep,O=HOV and its permissions' subject_name${bad_subjects:+:$bad_subjects}" \
  test -z "$bad_subjects"
bad_chain=""
for n in "${live_names[@]}"; do
  openssl verify -CAfile "$dir/identities/$n/identity_ca.pem" "$dir/identities/$n/cert.pem" >/dev/null 2>&1 || bad_chain="$bad_chain $n"
done
check "every certificate chains to its identity_ca.pem (openssl verify)${bad_chain:+:$bad_chain}" test -z "$bad_chain"

# Governance: the values of the contract, signed.
g="$dir/governance.xml"
missing=""
for v in '<min>0</min>' '<max>232</max>' '<allow_unauthenticated_participants>false</allow_unauthenticated_participants>' \
         '<enable_join_access_control>true</enable_join_access_control>' \
         '<discovery_protection_kind>ENCRYPT</discovery_protection_kind>' \
         '<liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>' '<rtps_protection_kind>ENCRYPT</rtps_protection_kind>' \
         '<topic_expression>*</topic_expression>' '<enable_discovery_protection>true</enable_discovery_protection>' \
         '<enable_liveliness_protection>true</enable_liveliness_protection>' \
         '<enable_read_access_control>true</enable_read_access_control>' \
         '<enable_write_access_control>true</enable_write_access_control>' \
         '<metadata_protection_kind>ENCRYPT</metadata_protection_kind>' '<data_protection_kind>ENCRYPT</data_protection_kind>'; do
  grep -qF -- "$v" "$g" || missing="$missing $v"
done
check "governance.xml has the contract's values (domains 0-232, no unauthenticated, ENCRYPT, topic \"*\")${missing:+; lacks:$missing}" \
  test -z "$missing"
check "governance has one domain_rule and one topic_rule" test "$(grep -c '<domain_rule>' "$g")$(grep -c '<topic_rule>' "$g")" = 11
check "governance.p7s holds governance.xml (verified against the CA)" \
  cmp -s <(signed_content "$dir/governance.p7s" "$dir/ca/ca.cert.pem") "$g"
check "each identity's governance.p7s is the CA-signed governance" cmp -s "$dir/identities/topic_tool/governance.p7s" "$dir/governance.p7s"
if command -v xmllint >/dev/null; then
  check "governance.xml and permissions.xml are well-formed XML" xmllint --noout "$g" "$dir"/identities/*/permissions.xml
fi

# Permissions: what the policy says.
p="$dir/identities/allocator/permissions.xml"
check "allocator may publish hov/thruster_command, hov/allocation_status, hov/component_status" \
  test "$(published "$p" | sort | tr '\n' ' ')" = "hov/allocation_status hov/component_status hov/thruster_command "
p="$dir/identities/kinematics/permissions.xml"
check "kinematics may not publish hov/thruster_command" test -z "$(published "$p" | grep -x 'hov/thruster_command')"
check "kinematics publishes exactly hov/speed_command and hov/component_status" \
  test "$(published "$p" | sort | tr '\n' ' ')" = "hov/component_status hov/speed_command "
check "monitor publishes only hov/component_status" test "$(published "$dir/identities/monitor/permissions.xml")" = "hov/component_status"
check "vehicle publishes hov/state and hov/thruster_health" \
  test "$(published "$dir/identities/vehicle/permissions.xml" | sort | tr '\n' ' ')" = "hov/component_status hov/state hov/thruster_health "
check "every identity subscribes to hov/* and only that" \
  test "$(for n in "${live_names[@]}"; do subscribed "$dir/identities/$n/permissions.xml"; done | sort -u)" = "hov/*"
check "permissions default DENY" grep -q '<default>DENY</default>' "$p"
check "permissions domains 0-232" grep -q '<max>232</max>' "$p"
nb="$(sed -n 's/^ *<not_before>\(.*\)<\/not_before>$/\1/p' "$p")"; na="$(sed -n 's/^ *<not_after>\(.*\)<\/not_after>$/\1/p' "$p")"
now="$(date -u +%s)"
check "permissions validity covers now, until about now + 3650 days ($nb .. $na)" \
  test "$(date -u -d "${nb/T/ } UTC" +%s)" -le "$now" -a "$(( ($(date -u -d "${na/T/ } UTC" +%s) - now) / 86400 ))" -ge 3648

# verify, list.
out="$("$pki" verify "$dir" 2>&1)"; st=$?
if [ "$st" = 0 ]; then ok "verify passes: $out"; else bad "verify exit $st: $out"; fi
out="$("$pki" list "$dir")"
check "list: allocator's line" grep -qx 'allocator: \[hov/thruster_command, hov/allocation_status, hov/component_status\]' <<<"$out"
check "list: 11 identities" test "$(grep -vc '^#' <<<"$out")" = 11

# --- a PKI for replay: the player too, with a CA of its own; the purpose is the CA's ---
out="$("$pki" init "$tmp/replay" --purpose replay --domains 200-232 2>&1)"; st=$?
check "init --purpose replay: exit 0, all 12 identities" \
  test "$st|$(ls "$tmp/replay/identities" | wc -l)|$(sed -n 's/^purpose=//p' "$tmp/replay/hov_pki.conf")" = "0|12|replay"
check "... the player publishes the recorded topics" \
  test "$(published "$tmp/replay/identities/player/permissions.xml" | tr '\n' ' ')" = "hov/state hov/reference hov/current_estimate hov/speed_command hov/wrench hov/component_status "
check "... its CA is not the live PKI's" bash -c "! openssl verify -CAfile '$dir/ca/ca.cert.pem' '$tmp/replay/identities/player/cert.pem' >/dev/null 2>&1"
out="$("$pki" init "$tmp/replay" 2>&1)"; st=$?
check "... a re-run keeps the purpose" test "$st|$(grep -c '^player       kept' <<<"$out")" = "0|1"
out="$("$pki" init "$dir" --purpose replay 2>&1)"; st=$?
check "a live PKI does not become one for replay without a new CA ($out)" \
  test "$st|$out" = "1|hov_pki: $dir: a PKI for live stacks; one for replay needs its own CA: another DIR, or --force (a new CA, every identity redeployed)"
# A live PKI made before the purpose existed may hold a player: init says it must be revoked.
cp -r "$tmp/replay/identities/player" "$dir/identities/player"
out="$("$pki" init "$dir" 2>&1)"; st=$?
check "a player left in a live PKI is named, with how to revoke it" \
  test "$st" = 0 -a -n "$(grep -F "warning: $dir/identities/player: 'player' is for replay only" <<<"$out" | grep -F 'revoke it with --force (a new CA)')"
rm -rf "$dir/identities/player" "$tmp/replay"

# --- a second init keeps the CA and the keys, and everything else ---
fp1="$(fingerprint "$dir/ca/ca.cert.pem")"; keys1="$(key_sums)"
sums1="$(cd "$dir" && sha256sum governance.p7s identities/*/cert.pem identities/*/permissions.p7s)"
out="$("$pki" init "$dir" 2>&1)"; st=$?
check "second init exit 0" test "$st" = 0
check "second init keeps the CA (same fingerprint)" test "$(fingerprint "$dir/ca/ca.cert.pem")" = "$fp1"
check "second init keeps every key" test "$(key_sums)" = "$keys1"
check "second init keeps certificates and signatures" \
  test "$(cd "$dir" && sha256sum governance.p7s identities/*/cert.pem identities/*/permissions.p7s)" = "$sums1"
check "second init says what it kept" grep -q '^kept    ca/ca.key.pem, kept ca/ca.cert.pem' <<<"$out"
check "second init keeps the deployment name" test "$(sed -n 's/^deployment=//p' "$dir/hov_pki.conf")" = "$dep"
check "second init created nothing" test -z "$(grep 'created' <<<"$out")"

# --- a changed policy regenerates only the permissions that changed ---
sed 's/^monitor: \[\]/monitor: [hov\/wrench]/' "$policy" >"$tmp/policy_changed.yaml"
sum_alloc="$(sha256sum <"$dir/identities/allocator/permissions.p7s")"
out="$("$pki" init "$dir" --policy "$tmp/policy_changed.yaml" 2>&1)"; st=$?
check "init with a changed policy: exit 0" test "$st" = 0
check "changed policy: monitor may publish hov/wrench" grep -qx 'hov/wrench' <<<"$(published "$dir/identities/monitor/permissions.xml")"
check "changed policy: monitor's permissions.p7s signs it" grep -q '<topic>hov/wrench</topic>' \
  <<<"$(signed_content "$dir/identities/monitor/permissions.p7s" "$dir/ca/ca.cert.pem")"
check "changed policy: allocator's permissions kept" test "$(sha256sum <"$dir/identities/allocator/permissions.p7s")" = "$sum_alloc"
check "changed policy: CA and keys kept" test "$(fingerprint "$dir/ca/ca.cert.pem")$(key_sums)" = "$fp1$keys1"
"$pki" init "$dir" >/dev/null 2>&1
check "back to the default policy: monitor publishes only hov/component_status" \
  test "$(published "$dir/identities/monitor/permissions.xml")" = "hov/component_status"

# --- a changed governance template regenerates the governance, and only it ---
sed 's|<!-- DDS Security governance|<!-- (changed) DDS Security governance|' "$root/deploy/security/governance.xml.in" >"$tmp/template.xml.in"
gov1="$(sha256sum <"$dir/governance.p7s")"
out="$("$pki" init "$dir" --template "$tmp/template.xml.in" 2>&1)"; st=$?
check "changed template: exit 0, says so" test "$st" = 0 -a -n "$(grep '^regenerated governance' <<<"$out")"
check "changed template: governance.p7s re-signed and copied to the identities" \
  test "$(sha256sum <"$dir/governance.p7s")" != "$gov1" -a -n "$(cmp "$dir/governance.p7s" "$dir/identities/observer/governance.p7s" && echo same)"
check "changed template: permissions kept" test "$(sha256sum <"$dir/identities/allocator/permissions.p7s")" = "$sum_alloc"
out="$("$pki" init "$dir" 2>&1)"
check "back to the repository's template" test -n "$(grep '^regenerated governance' <<<"$out")" -a -z "$(grep -F '(changed)' "$dir/governance.xml")"
printf '<dds/>\n' >"$tmp/template_bad.xml.in"
out="$("$pki" init "$dir" --template "$tmp/template_bad.xml.in" 2>&1)"; st=$?
check "a template without the placeholders is refused, naming it" test "$st" = 1 -a -n "$(grep -F "$tmp/template_bad.xml.in" <<<"$out")"

# --- domains: regenerate governance and permissions; kept by a re-run without --domains ---
out="$("$pki" init "$dir" --domains 150-152 2>&1)"; st=$?
check "init --domains 150-152: exit 0" test "$st" = 0
check "--domains: governance range 150-152" test "$(grep -c -e '<min>150</min>' -e '<max>152</max>' "$dir/governance.xml")" = 2
check "--domains: permissions range 150-152" test "$(grep -c -e '<min>150</min>' -e '<max>152</max>' "$dir/identities/vehicle/permissions.xml")" = 2
check "--domains: identities carry the new governance.p7s" cmp -s "$dir/governance.p7s" "$dir/identities/vehicle/governance.p7s"
"$pki" init "$dir" >/dev/null 2>&1
check "a re-run without --domains keeps 150-152" grep -q '<min>150</min>' "$dir/governance.xml"
"$pki" init "$dir" --domains 0-232 >/dev/null 2>&1
check "--domains 0-232 again" grep -q '<max>232</max>' "$dir/identities/vehicle/permissions.xml"
"$pki" init "$dir" --domains 7-300 >/dev/null 2>&1; st=$?
check "--domains 7-300 refused (exit 2)" test "$st" = 2

# --- identity: an authenticated identity with restricted rights ---
out="$("$pki" identity "$dir" intruder --publish hov/wrench 2>&1)"; st=$?
if [ "$st" = 0 ]; then ok "identity intruder --publish hov/wrench: exit 0"; else bad "identity exit $st: $out"; fi
d="$dir/identities/intruder"
missing=""; for f in "${files[@]}"; do [ -f "$d/$f" ] || missing="$missing $f"; done
check "intruder has all files${missing:+; missing:$missing}" test -z "$missing"
check "intruder publishes exactly hov/wrench and hov/component_status" \
  test "$(published "$d/permissions.xml" | tr '\n' ' ')" = "hov/wrench hov/component_status "
check "intruder subject CN=intruder,OU=$dep,O=HOV = its subject_name" \
  test "$(subject "$d/cert.pem")|$(subject_name "$d/permissions.xml")" = "CN=intruder,OU=$dep,O=HOV|CN=intruder,OU=$dep,O=HOV"
check "intruder chains to the CA" chains "$d/cert.pem" "$dir/ca/ca.cert.pem"
check "list marks intruder" grep -qx 'intruder: \[hov/wrench, hov/component_status\]   # added with hov_pki identity' <<<"$("$pki" list "$dir")"
ikey="$(sha256sum <"$d/key.pem")"
out="$("$pki" identity "$dir" intruder --publish hov/wrench,hov/future 2>"$tmp/stderr")"; st=$?
check "identity with a topic outside the topic table: a warning, exit 0 ($st)" test "$st" = 0 -a \
  "$(cat "$tmp/stderr")" = "hov_pki: warning: --publish: topic 'hov/future' is not one of the system's topics ($all_topics)"
check "... and the topic is granted" grep -qx 'hov/future' <<<"$(published "$d/permissions.xml")"
"$pki" identity "$dir" intruder --publish hov/wrench,hov/state >/dev/null 2>&1
check "identity again updates the rights, keeps the key" \
  test "$(published "$d/permissions.xml" | tr '\n' ' ')|$(sha256sum <"$d/key.pem")" = "hov/wrench hov/state hov/component_status |$ikey"
"$pki" init "$dir" >/dev/null 2>&1
check "init keeps the added identity (key and rights)" \
  test "$(published "$d/permissions.xml" | tr '\n' ' ')|$(sha256sum <"$d/key.pem")" = "hov/wrench hov/state hov/component_status |$ikey"
out="$("$pki" identity "$dir" allocator --publish hov/wrench 2>&1)"; st=$?
line="$(grep -n '^allocator:' "$policy" | cut -d: -f1)"
check "identity refuses a name of the policy, naming file, key and line (exit $st: $out)" test "$st" = 1 -a \
  "$out" = "hov_pki: $dir/policy.yaml: allocator (line $line): 'allocator' is an identity of the policy: change the policy and run hov_pki init"
out="$("$pki" identity "$tmp/nowhere" x --publish hov/wrench 2>&1)"; st=$?
check "identity in an uninitialised DIR names the missing file" test "$st" = 1 -a -n "$(grep -F "$tmp/nowhere/ca/ca.key.pem" <<<"$out")"
out="$("$pki" identity "$dir" x --publish 'hov/wrench,,hov/state' 2>&1)"; st=$?
check "identity with an empty topic is refused ($out)" test "$st|$out" = "1|hov_pki: --publish: empty topic in 'hov/wrench,,hov/state'"
out="$("$pki" identity "$dir" x --publish 'hov/wrench,hov state' 2>&1)"; st=$?
check "identity with a malformed topic is refused ($out)" test "$st|$out" = \
  "1|hov_pki: --publish: topic 'hov state': expected a topic name (letters, digits, _ and /, e.g. hov/state)"
out="$("$pki" identity "$dir" 1x --publish hov/wrench 2>&1)"; st=$?
check "identity with a bad name is refused ($out)" test "$st|$out" = \
  "1|hov_pki: identity name '1x': expected a letter, then letters, digits, _ or - (at most 63)"
check "... and nothing was made for them" test ! -e "$dir/identities/x" -a ! -e "$dir/identities/1x"

# --- verify names a tampered file ---
out="$("$pki" verify "$dir" 2>&1)"; st=$?
check "verify passes with 12 identities (11 and the one added)" test "$st" = 0 -a -n "$(grep -F "12 identities" <<<"$out")"
t="$dir/identities/allocator/permissions.p7s"
cp "$t" "$tmp/saved.p7s"
sed -i 's|<topic>hov/thruster_command</topic>|<topic>hov/thruster_commanx</topic>|' "$t"
check "tampering changed the file" test -n "$(cmp "$t" "$tmp/saved.p7s" 2>&1)"
out="$("$pki" verify "$dir" 2>&1)"; st=$?
check "verify of a tampered permissions.p7s: exit 1 ($st)" test "$st" = 1
check "verify names the tampered file" grep -qF "FAIL $t:" <<<"$out"
check "verify names only that file" test "$(grep -c '^FAIL' <<<"$out")" = 1
cp "$tmp/saved.p7s" "$t"
cp "$dir/ca/ca.cert.pem" "$tmp/ca.saved"
rm "$dir/identities/recorder/key.pem"
out="$("$pki" verify "$dir" 2>&1)"; st=$?
check "verify names a missing key.pem" test "$st" = 1 -a -n "$(grep -F "FAIL $dir/identities/recorder/key.pem: missing" <<<"$out")"
"$pki" init "$dir" >/dev/null 2>&1
out="$("$pki" verify "$dir" 2>&1)"; st=$?
check "init repairs it (new key, reissued certificate): verify passes" test "$st" = 0
# A certificate of another CA (self-signed, same subject, same key) in place of one of ours.
openssl req -x509 -new -key "$dir/identities/dynamics/key.pem" -subj "/O=HOV/OU=$dep/CN=dynamics" -days 10 \
  -out "$dir/identities/dynamics/cert.pem" >/dev/null 2>&1
out="$("$pki" verify "$dir" 2>&1)"; st=$?
check "verify names a certificate of another CA" test "$st" = 1 -a -n "$(grep -F "FAIL $dir/identities/dynamics/cert.pem: does not chain" <<<"$out")"
"$pki" init "$dir" >/dev/null 2>&1
check "init reissues it" chains "$dir/identities/dynamics/cert.pem" "$dir/ca/ca.cert.pem"

# --- --force replaces the CA and every key ---
fp1="$(fingerprint "$dir/ca/ca.cert.pem")"; keys1="$(key_sums)"
out="$("$pki" init "$dir" --force 2>&1)"; st=$?
check "init --force: exit 0" test "$st" = 0
check "--force: a new CA (fingerprint changed)" test "$(fingerprint "$dir/ca/ca.cert.pem")" != "$fp1"
check "--force: a new deployment name" test "$(sed -n 's/^deployment=//p' "$dir/hov_pki.conf")" != "$dep"
check "--force: every key changed" test -z "$(comm -12 <(sort <<<"$keys1" | cut -c1-64) <(key_sums | sort | cut -c1-64))"
check "--force: the added identity is regenerated too" chains "$dir/identities/intruder/cert.pem" "$dir/ca/ca.cert.pem"
out="$("$pki" verify "$dir" 2>&1)"; st=$?
check "verify after --force passes" test "$st" = 0

# --- an identity of the extra identities that is in the policy now leaves the extras ---
{ cat "$policy"; printf 'intruder: [hov/wrench]\n'; } >"$tmp/policy_intruder.yaml"
out="$("$pki" init "$dir" --policy "$tmp/policy_intruder.yaml" 2>"$tmp/stderr")"; st=$?
check "init with a policy that has an added identity: exit 0 ($st), a warning naming both files, keys and lines" test "$st" = 0 -a \
  "$(cat "$tmp/stderr")" = "hov_pki: warning: $dir/extra_identities.yaml: intruder (line 2): identity 'intruder' is in the policy now ($tmp/policy_intruder.yaml: intruder (line $(wc -l <"$tmp/policy_intruder.yaml"))); its entry here is dropped"
check "... intruder is the policy's now" grep -qx 'intruder: \[hov/wrench, hov/component_status\]' <<<"$("$pki" list "$dir")"

# --- hov_pki finds hov_pki_policy next to itself, or by $HOV_PKI_POLICY ---
mkdir -p "$tmp/lonely"
cp "$pki" "$tmp/lonely/hov_pki"
# (HOV_DATA_DIR: a copy on its own has no data directory beside it either.)
out="$(HOV_DATA_DIR="$root/deploy" "$tmp/lonely/hov_pki" init "$tmp/fresh" 2>&1)"; st=$?
check "without hov_pki_policy next to it, init says where it looked and how to build it (exit $st)" test "$st" = 1 -a \
  "$out" = "hov_pki: $tmp/lonely/hov_pki_policy: not found: hov_pki reads its policy files with this program (build it: ninja -C BUILD hov_pki_policy, which puts it next to BUILD/bin/hov_pki), or set HOV_PKI_POLICY to its path"
check "... and creates nothing" test ! -e "$tmp/fresh"
out="$(HOV_PKI_POLICY="$tmp/lonely/none" "$tmp/lonely/hov_pki" list "$dir" 2>&1)"; st=$?
check "HOV_PKI_POLICY naming no program is an error naming it" test "$st|$out" = \
  "1|hov_pki: HOV_PKI_POLICY=$tmp/lonely/none: not an executable file (it names hov_pki_policy, the policy reader)"
check "HOV_PKI_POLICY names the program" test "$(HOV_PKI_POLICY="$policy_tool" "$tmp/lonely/hov_pki" list "$dir" 2>&1)" = "$("$pki" list "$dir")"
check "HOV_PKI_POLICY for the script in the source tree" \
  test "$(HOV_PKI_POLICY="$policy_tool" bash "$root/tools/pki/hov_pki" list "$dir" 2>&1)" = "$("$pki" list "$dir")"
check "verify needs no policy reader" "$tmp/lonely/hov_pki" verify "$dir" >/dev/null

# --- a bad policy is an error naming file, key and line, and changes nothing ---
expect_policy_error() {  # NAME EXPECTED_STDERR CONTENT: @F@ in EXPECTED_STDERR is the policy file
  local f="$tmp/bad_$1.yaml" out st expected
  printf '%s' "$3" >"$f"
  expected="${2//@F@/$f}"
  out="$("$pki" init "$tmp/fresh" --policy "$f" 2>&1)"; st=$?
  if [ "$st" = 1 ] && [ "$out" = "$expected" ] && [ ! -e "$tmp/fresh" ]; then
    ok "bad policy ($1): $out"
  else
    bad "bad policy ($1): exit $st, expected 1 with exactly '$expected', nothing created; got: $out"
  fi
}
expect_policy_error indented "hov_pki: @F@: line 3: YAML syntax error: end of map not found" \
  $'# c\nvehicle: [hov/state]\n  reference: [hov/reference]\n'
expect_policy_error unclosed "hov_pki: @F@: line 3: YAML syntax error: end of sequence flow not found" \
  $'vehicle: []\nreference: [hov/reference\n'
expect_policy_error not_a_mapping "hov_pki: @F@: <top level> (line 1): expected a mapping, one identity per line: name: [topic, ...]" \
  $'- vehicle: [hov/state]\n'
expect_policy_error unknown_key "hov_pki: @F@: vehicle.subscribe (line 2): unknown key; known keys here: domains, publish" \
  $'reference: [hov/reference]\nvehicle: {publish: [hov/state], subscribe: [hov/wrench]}\n'
expect_policy_error wrong_type "hov_pki: @F@: vehicle (line 2): expected the list of topics it may publish, [topic, ...], got 'hov/state'" \
  $'\nvehicle: hov/state\n'
expect_policy_error wrong_type_long "hov_pki: @F@: vehicle.publish (line 1): expected the list of topics it may publish, [topic, ...], got 'hov/state'" \
  $'vehicle: {publish: hov/state}\n'
expect_policy_error wrong_type_item "hov_pki: @F@: vehicle[1] (line 3): expected a topic name, got a list or mapping" \
  $'vehicle:\n  - hov/state\n  - [hov/wrench]\n'
expect_policy_error no_value "hov_pki: @F@: vehicle (line 1): no list of topics; write 'vehicle: []' for an identity that publishes only its status" \
  $'vehicle:\nreference: []\n'
expect_policy_error empty_item "hov_pki: @F@: vehicle[1] (line 1): empty topic in the list" $'vehicle: [hov/state, , hov/wrench]\n'
expect_policy_error bad_topic "hov_pki: @F@: vehicle[0] (line 1): topic 'hov state': expected a topic name (letters, digits, _ and /, e.g. hov/state)" \
  $'vehicle: ["hov state"]\n'
expect_policy_error topic_twice "hov_pki: @F@: vehicle[2] (line 1): topic 'hov/state' listed twice" \
  $'vehicle: [hov/state, hov/wrench, hov/state]\n'
expect_policy_error duplicate "hov_pki: @F@: vehicle (line 3): identity 'vehicle' is already defined at line 1" \
  $'vehicle: [hov/state]\nreference: []\nvehicle: [hov/wrench]\n'
expect_policy_error bad_name "hov_pki: @F@: 1st (line 1): identity name '1st': expected a letter, then letters, digits, _ or - (at most 63)" \
  $'1st: [hov/state]\n'
expect_policy_error empty "hov_pki: @F@: no identities" $'# nobody\n'
# An unknown topic is a warning (most likely a typo); the warnings come before an error.
expect_policy_error warning_then_error $'hov_pki: warning: @F@: vehicle[0] (line 1): topic \'hov/stat\' is not one of the system\'s topics ('"$all_topics"$')\nhov_pki: @F@: vehicle (line 2): identity \'vehicle\' is already defined at line 1' \
  $'vehicle: [hov/stat]\nvehicle: []\n'
printf 'vehicle: [hov/state, hov/stat]\n' >"$tmp/typo.yaml"
out="$("$pki" init "$tmp/typo" --policy "$tmp/typo.yaml" 2>"$tmp/stderr")"; st=$?
check "a policy with a topic outside the topic table: exit 0 ($st), one warning naming file, key and line" test "$st" = 0 -a \
  "$(cat "$tmp/stderr")" = "hov_pki: warning: $tmp/typo.yaml: vehicle[1] (line 1): topic 'hov/stat' is not one of the system's topics ($all_topics)"
check "... and the topic is granted" grep -qx 'hov/stat' <<<"$(published "$tmp/typo/identities/vehicle/permissions.xml")"
out="$("$pki" init "$tmp/fresh" --policy "$tmp/absent.yaml" 2>&1)"; st=$?
check "a missing policy file is named ($out)" test "$st|$out" = "1|hov_pki: $tmp/absent.yaml: cannot open file (no such file)"
mkdir -p "$tmp/with space"
out="$("$pki" init "$tmp/with space/a b" 2>&1)"; st=$?
check "a directory name unfit for a certificate is refused" test "$st" = 1 -a -n "$(grep -F "a b" <<<"$out")"

echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
