#!/usr/bin/env bash
# hov_record never overwrites its output (issue 12): started again with the same -o FILE (as a
# launcher restarting it does) it writes the next free name (run.mcap, run.1.mcap, run.2.mcap, ...;
# a name without .mcap gets .1, .2) and leaves the earlier files alone; two recorders started at
# once get different files; --overwrite is the old behaviour. Nothing publishes on the domain, so
# the runs record different --topics to make their files differ byte for byte.
# Usage: record_no_overwrite.sh BIN_DIR REPO_ROOT DOMAIN
set -u
bin="$1"
root="$2"
domain="$3"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
failures=0
cd "$root" || exit 1
fail() { echo "FAIL $1"; shift; printf '%s\n' "$@"; failures=$((failures + 1)); }
check() {  # check NAME COMMAND...: ok or FAIL
  local name="$1"; shift
  if "$@"; then echo "ok   $name"; else fail "$name"; fi
}
record() {  # record LOG ARGS...: one hov_record run of 1 s on the test's domain; its stdout+stderr to LOG
  local log="$1"; shift
  "$bin/hov_record" --domain "$domain" --duration 1 "$@" >"$log" 2>&1
}
valid() { "$bin/hov_bag" info "$1" >"$tmp/info.txt" 2>&1 || { cat "$tmp/info.txt"; return 1; }; }
has_topic() { "$bin/hov_bag" info "$1" 2>/dev/null | grep -q "^$2 "; }
sum() { if [ -e "$1" ]; then cksum <"$1"; else echo "missing $1"; fi; }
same() { [ -e "$1" ] && [ "$(sum "$1")" = "$2" ]; }  # same FILE CKSUM: exists, with these bytes

dir="$tmp/rec"
mkdir "$dir"
# 1. A new file: written under its own name.
record "$tmp/r1.log" -o "$dir/run.mcap"; st=$?
check "first run exits 0 (status $st)" test $st -eq 0
check "first run wrote run.mcap, a valid recording" valid "$dir/run.mcap"
check "first run names run.mcap on stderr" grep -qxF "recording 10 topics of domain $domain to $dir/run.mcap" "$tmp/r1.log"
first="$(sum "$dir/run.mcap")"

# 2. Again with the same -o (different topics, so an overwrite would change the bytes): run.1.mcap.
record "$tmp/r2.log" -o "$dir/run.mcap" --topics hov/state,hov/wrench; st=$?
check "second run exits 0 (status $st)" test $st -eq 0
check "run.mcap still valid after the second run" valid "$dir/run.mcap"
check "run.mcap unchanged by the second run (cksum)" same "$dir/run.mcap" "$first"
check "second run wrote run.1.mcap, a valid recording" valid "$dir/run.1.mcap"
second_topics() { has_topic "$dir/run.1.mcap" hov/wrench && ! has_topic "$dir/run.1.mcap" hov/reference; }
check "run.1.mcap is the second run's (hov/wrench, no hov/reference)" second_topics
check "second run says where it writes and why" \
  grep -qF "to $dir/run.1.mcap ($dir/run.mcap exists: not overwritten)" "$tmp/r2.log"
check "second run prints the file it wrote" grep -qF "messages recorded to $dir/run.1.mcap" "$tmp/r2.log"
second="$(sum "$dir/run.1.mcap")"

# 3. --overwrite: the old behaviour, run.mcap rewritten in place.
record "$tmp/r3.log" -o "$dir/run.mcap" --overwrite --topics hov/state; st=$?
check "--overwrite run exits 0 (status $st)" test $st -eq 0
rewritten() { [ -e "$dir/run.mcap" ] && [ "$(sum "$dir/run.mcap")" != "$first" ]; }
check "--overwrite rewrote run.mcap (cksum changed)" rewritten
third_topics() { valid "$dir/run.mcap" && has_topic "$dir/run.mcap" hov/state && ! has_topic "$dir/run.mcap" hov/wrench; }
check "--overwrite left a valid run.mcap with its topics (hov/state only)" third_topics
check "--overwrite created no run.2.mcap" test ! -e "$dir/run.2.mcap"
check "run.1.mcap unchanged by --overwrite" same "$dir/run.1.mcap" "$second"
in_help() { "$bin/hov_record" --help | grep -q -- --overwrite; }
check "--overwrite is in --help" in_help

# 4. Past the earlier splits: run.2.mcap.
record "$tmp/r4.log" -o "$dir/run.mcap" --topics hov/state; st=$?
check "third plain run exits 0 (status $st)" test $st -eq 0
check "third plain run wrote run.2.mcap, a valid recording" valid "$dir/run.2.mcap"
check "run.1.mcap unchanged by the third plain run" same "$dir/run.1.mcap" "$second"

# 5. A name without the .mcap extension: .1 appended.
record "$tmp/r5.log" -o "$dir/raw" --topics hov/state
record "$tmp/r6.log" -o "$dir/raw" --topics hov/state; st=$?
both_valid() { valid "$1" && valid "$2"; }
check "raw then raw.1, both valid (status $st)" both_valid "$dir/raw" "$dir/raw.1"

# 6. Two recorders started at once: two files, never the same one.
record "$tmp/p1.log" -o "$dir/par.mcap" --topics hov/state &
p1=$!
record "$tmp/p2.log" -o "$dir/par.mcap" --topics hov/state &
p2=$!
wait $p1; s1=$?
wait $p2; s2=$?
check "two recorders at once exit 0 ($s1, $s2)" test $s1 -eq 0 -a $s2 -eq 0
check "two recorders at once: par.mcap and par.1.mcap, both valid" both_valid "$dir/par.mcap" "$dir/par.1.mcap"
f1="$(grep -o "recorded to .*" "$tmp/p1.log")"; f2="$(grep -o "recorded to .*" "$tmp/p2.log")"
check "two recorders at once wrote different files ('$f1', '$f2')" test -n "$f1" -a -n "$f2" -a "$f1" != "$f2"

ls -l "$dir"
if [ $failures -ne 0 ]; then
  echo "$failures check(s) failed"
  for f in "$tmp"/*.log; do echo "--- $f"; cat "$f"; done
  exit 1
fi
echo "all checks passed"
