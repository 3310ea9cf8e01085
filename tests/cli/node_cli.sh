#!/usr/bin/env bash
# Command line of the stack's programs: --help on each, one clear error (file, key, line) and exit 1
# for a bad config file or a missing scenario, and real-time options that degrade with a warning
# when not permitted. Usage: node_cli.sh BIN_DIR REPO_ROOT DOMAIN
set -u
bin="$1"
root="$2"
domain="$3"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
failures=0
scenario="$root/deploy/scenarios/a_qpso_mpc_hybrid.yaml"
fail() { echo "FAIL $1"; shift; printf '%s\n' "$@"; failures=$((failures + 1)); }

for node in vehicle reference observer kinematics dynamics allocator nmpc monitor; do
  out="$("$bin/hov_$node" --help 2>&1)"; status=$?
  if [ $status -ne 0 ] || ! grep -q -- "--scenario" <<<"$out" || ! grep -q -- "--domain" <<<"$out"; then
    fail "hov_$node --help (status $status)" "$out"
  else
    echo "ok   hov_$node --help"
  fi
done

# A typo in a node config: exit 1, the file, the key and the line.
printf 'vehicle_id: 1\nstatus_period: 1.0\ndeadline_period: 2.5\n' >"$tmp/typo.yaml"
out="$("$bin/hov_kinematics" --scenario "$scenario" --config "$tmp/typo.yaml" --domain "$domain" 2>&1)"; status=$?
if [ $status -ne 1 ] || ! grep -qF "typo.yaml" <<<"$out" || ! grep -qF "deadline_period" <<<"$out" || ! grep -qF "line 3" <<<"$out"; then
  fail "config typo (status $status)" "$out"
else
  echo "ok   config typo: $out"
fi
# A stage of the cascade given the NMPC's scenario, and the NMPC given the cascade's: exit 1, the
# scenario file and both controllers named.
nmpc_scenario="$root/deploy/scenarios/i_nmpc.yaml"
for pair in "kinematics:$nmpc_scenario:nmpc" "allocator:$nmpc_scenario:nmpc" "nmpc:$scenario:cascade"; do
  node="${pair%%:*}"; rest="${pair#*:}"; file="${rest%:*}"; kind="${rest##*:}"
  out="$("$bin/hov_$node" --scenario "$file" --domain "$domain" --check 2>&1)"; status=$?
  if [ $status -ne 1 ] || ! grep -qF "$(basename "$file")" <<<"$out" || ! grep -qF "controller.type is $kind" <<<"$out"; then
    fail "hov_$node with a $kind scenario (status $status)" "$out"
  else
    echo "ok   hov_$node with a $kind scenario: $out"
  fi
done
# Out of range.
printf 'deadline_periods: 0.1\n' >"$tmp/range.yaml"
out="$("$bin/hov_vehicle" --scenario "$scenario" --config "$tmp/range.yaml" --domain "$domain" 2>&1)"; status=$?
if [ $status -ne 1 ] || ! grep -qF "deadline_periods" <<<"$out"; then
  fail "config out of range (status $status)" "$out"
else
  echo "ok   config out of range: $out"
fi
# No profiles file given and none in the data directory (HOV_DATA_DIR pointing nowhere): exit 2
# (a middleware error), the path it looked for and how to give one.
out="$(env -u FASTRTPS_DEFAULT_PROFILES_FILE HOV_DATA_DIR="$tmp/nowhere" "$bin/hov_observer" --scenario "$scenario" --domain "$domain" 2>&1)"; status=$?
if [ $status -ne 2 ] || ! grep -qF "$tmp/nowhere/qos/hov_profiles.xml: the QoS profiles: cannot open file (no such file) (give --profiles FILE or set FASTRTPS_DEFAULT_PROFILES_FILE; the default is qos/hov_profiles.xml in the data directory $tmp/nowhere, \$HOV_DATA_DIR)" <<<"$out"; then
  fail "no profiles in the data directory (status $status)" "$out"
else
  echo "ok   no profiles in the data directory: $out"
fi
# --rate is a real-time option: refused in lockstep, with the reason.
out="$("$bin/hov_observer" --scenario "$scenario" --rate 100 --domain "$domain" 2>&1)"; status=$?
if [ $status -ne 1 ] || ! grep -qF -- "--rate needs --mode realtime" <<<"$out"; then
  fail "--rate in lockstep (status $status)" "$out"
else
  echo "ok   --rate in lockstep: $out"
fi
# --starved-exit below two input deadlines would end a node on one late sample: refused (real
# time at 10 Hz: deadline 0.25 s, so at least 0.5 s).
out="$("$bin/hov_kinematics" --scenario "$scenario" --mode realtime --starved-exit 0.4 --domain "$domain" 2>&1)"; status=$?
if [ $status -ne 1 ] || ! grep -qF -- "--starved-exit 0.4 s is shorter than two input deadlines (0.5 s in realtime mode): one late sample would end the node" <<<"$out"; then
  fail "--starved-exit too short (status $status)" "$out"
else
  echo "ok   --starved-exit too short: $out"
fi
# Every latency program has --help.
for program in hov_latency hov_latency_probe hov_pingpong; do
  out="$("$bin/$program" --help 2>&1)"; status=$?
  if [ $status -ne 0 ] || ! grep -q -- "--" <<<"$out"; then fail "$program --help (status $status)" "$out"; else echo "ok   $program --help"; fi
done
# Missing scenario file.
out="$("$bin/hov_allocator" --scenario "$tmp/nope.yaml" --domain "$domain" 2>&1)"; status=$?
if [ $status -ne 1 ] || ! grep -qF "nope.yaml" <<<"$out"; then
  fail "missing scenario (status $status)" "$out"
else
  echo "ok   missing scenario: $out"
fi

# SIGHUP (what a program on an ssh host gets when the launcher stops it) is an orderly stop too:
# exit 0 (the default action would end it with 129).
"$bin/hov_reference" --scenario "$scenario" --domain "$domain" >"$tmp/hup.txt" 2>&1 &
pid=$!
sleep 1.5
kill -HUP $pid
wait $pid
status=$?
if [ $status -ne 0 ]; then
  fail "SIGHUP stops cleanly (status $status)" "$(cat "$tmp/hup.txt")"
else
  echo "ok   SIGHUP stops the node cleanly"
fi

# Real-time options without the privileges (no CAP_SYS_NICE / CAP_IPC_LOCK, zero rlimits) and a
# CPU that does not exist: three warnings, and the node runs and stops cleanly on SIGTERM.
run_briefly() {  # prefix... -- args
  "$@" >"$tmp/out.txt" 2>&1 &
  local pid=$!
  sleep 1.5
  kill -TERM $pid
  wait $pid
}
if command -v setpriv >/dev/null && command -v prlimit >/dev/null && [ "$(id -u)" = 0 ]; then
  run_briefly prlimit --rtprio=0 --memlock=0 setpriv --bounding-set=-sys_nice,-ipc_lock --inh-caps=-sys_nice,-ipc_lock \
    "$bin/hov_reference" --scenario "$scenario" --domain "$domain" --cpu 1023 --fifo 20 --mlockall
  status=$?
  out="$(cat "$tmp/out.txt")"
  # (AddressSanitizer and ThreadSanitizer intercept mlockall and always succeed: no memory warning there.)
  memory_refused=1
  [ "${HOV_SANITIZED:-0}" = 1 ] || grep -qF "cannot lock memory" <<<"$out" || memory_refused=0
  if [ $status -ne 0 ] || ! grep -qF "cannot pin to CPU 1023" <<<"$out" || ! grep -qF "cannot use SCHED_FIFO priority 20" <<<"$out" \
     || [ $memory_refused = 0 ]; then
    fail "real-time options degrade (status $status)" "$out"
  else
    echo "ok   real-time options degrade with warnings"
  fi
  # Permitted: pinned to CPU 0 and memory locked.
  run_briefly "$bin/hov_reference" --scenario "$scenario" --domain "$domain" --cpu 0 --mlockall
  status=$?
  out="$(cat "$tmp/out.txt")"
  if [ $status -ne 0 ] || ! grep -qF "pinned to CPU 0" <<<"$out" || ! grep -qF "memory locked" <<<"$out"; then
    fail "real-time options applied (status $status)" "$out"
  else
    echo "ok   real-time options applied"
  fi
else
  echo "skip real-time privilege cases (need root, setpriv and prlimit)"
fi

[ $failures -eq 0 ] || { echo "$failures failure(s)"; exit 1; }
echo "all node command-line cases passed"
