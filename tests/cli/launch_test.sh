#!/usr/bin/env bash
# Behaviour of the launcher (hov_launch) with fake components (launch_fixtures/fake_node.sh, shell
# scripts that take the components' arguments): what needs real processes (supervision, streams,
# restarts, signals, start failures, discovery servers and a network namespace at run time), one
# dry run with the exit statuses of errors, and one --emit-systemd run. Stack files and their
# errors, command lines, hosts, discovery, security, the dry run's text and the systemd units'
# contents are tested on the library (hov_launch_lib) in tests/unit/launch_test.cpp. Usage:
#   launch_test.sh PATH_TO_hov_launch REPO_ROOT [CASE]
# CASE is one of the case_* functions below without the prefix; without it every case runs.
# No assertion depends on timing: the fakes signal readiness with marker files, and the only
# waits are generous safety nets (a timeout that fires makes the case fail, never pass).
set -u
launcher="$1"
root="$2"
only_case="${3:-}"
fixtures="$root/tests/cli/launch_fixtures"

tmp="$(mktemp -d)"
bg_pid=""
netns_made=""  # a network namespace a case made (deleted on exit)
cleanup() {
  [ -n "$netns_made" ] && ip netns del "$netns_made" 2>/dev/null
  # Safety net for a case that failed half-way: kill the launcher we started in the background and
  # the process group of every component it reported starting (each component has its own).
  [ -n "$bg_pid" ] && kill -KILL "$bg_pid" 2>/dev/null
  local pid
  for pid in $(sed -nE 's/.*\| started [a-z0-9_]+ \(pid ([0-9]+)\).*/\1/p' "$tmp/err" 2>/dev/null); do
    kill -KILL -- "-$pid" 2>/dev/null
  done
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

failures=0
passed=0
case_name=""
case_failed=0

fail() {
  echo "FAIL [$case_name]: $*"
  case_failed=1
}

# Copies of the fixtures (so the scripts are executable whatever the checkout did) and a fresh
# marker directory for every case.
fresh() {
  rm -rf "$tmp/fx" "$tmp/run"
  cp -r "$fixtures" "$tmp/fx"
  chmod +x "$tmp/fx"/*.sh
  mkdir -p "$tmp/run"
  export LAUNCH_TEST_DIR="$tmp/run"
  fx="$tmp/fx"
  run_dir="$tmp/run"
}

# The launcher's own lines and the components' stderr lines are padded to the longest name;
# most checks compare against the unpadded form "name | text".
normalise() { sed -E 's/^([a-z0-9_]+) +\| /\1 | /' "$1"; }

# Runs the launcher in the foreground: $status, $tmp/out, $tmp/err, $tmp/errn (normalised).
launch() {
  timeout -s KILL 60 "$launcher" "$@" >"$tmp/out" 2>"$tmp/err"
  status=$?
  normalise "$tmp/err" >"$tmp/errn"
}

expect_status() {
  [ "$status" -eq "$1" ] || fail "exit status $status, expected $1"
}
expect_line() {  # exact line, file
  grep -qxF -- "$1" "$2" || fail "no line '$1' in $(basename "$2")"
}
expect_no_line_matching() {  # fixed substring, file
  if grep -qF -- "$1" "$2"; then fail "unexpected '$1' in $(basename "$2")"; fi
}
expect_count() {  # n, fixed substring, file
  local n
  n=$(grep -cF -- "$2" "$3")
  [ "$n" -eq "$1" ] || fail "'$2' appears $n times in $(basename "$3"), expected $1"
}
line_no() { grep -nxF -- "$1" "$2" | head -1 | cut -d: -f1; }
expect_before() {  # line a, line b, file: a appears, b appears, a first
  local a b
  a=$(line_no "$1" "$3")
  b=$(line_no "$2" "$3")
  if [ -z "$a" ] || [ -z "$b" ] || [ "$a" -ge "$b" ]; then
    fail "expected '$1' (line ${a:-none}) before '$2' (line ${b:-none})"
  fi
}
expect_file() {  # path, exact content
  if [ ! -e "$1" ]; then
    fail "missing file $(basename "$1")"
  elif [ "$(cat "$1")" != "$2" ]; then
    fail "$(basename "$1") is '$(cat "$1")', expected '$2'"
  fi
}
expect_no_file() {
  [ ! -e "$1" ] || fail "file $(basename "$1") should not exist"
}
expect_same() {  # what, expected file, actual file
  if ! diff -u "$2" "$3" >"$tmp/diff"; then
    fail "$1 differs:"
    head -20 "$tmp/diff"
  fi
}
# Waits (safety net 20 s) until a line of the launcher's stderr contains the text.
wait_for_log() {
  local i
  for ((i = 0; i < 1000; ++i)); do
    grep -qF -- "$1" "$tmp/err" && return 0
    sleep 0.02
  done
  fail "timed out waiting for '$1' on the launcher's stderr"
  return 1
}
# Every pid the launcher started, and every member of their process groups, is gone.
expect_no_orphans() {
  local pid
  for pid in $(sed -nE 's/.*\| started [a-z0-9_]+ \(pid ([0-9]+)\).*/\1/p' "$tmp/err"); do
    if kill -0 "$pid" 2>/dev/null; then fail "pid $pid is still running"; fi
    members=$(ps -e -o pgid=,pid=,ppid=,stat=,args= | awk -v g="$pid" '$1 == g')
    if [ -n "$members" ]; then fail "process group $pid still has members: $members"; fi
  done
}

# ---- 1. the argument list every component receives -------------------------------------------
case_argv() {
  fresh
  # The launcher looks a bare program name up in its own directory first, then in $PATH.
  mkdir -p "$tmp/own" "$tmp/path"
  cp "$launcher" "$tmp/own/hov_launch"
  ln -s "$fx/fake_node.sh" "$tmp/own/hov_fake_tool"
  printf '#!/bin/sh\necho "wrong hov_fake_tool (from PATH)" > "$LAUNCH_TEST_DIR/argv_own"\n' >"$tmp/path/hov_fake_tool"
  chmod +x "$tmp/path/hov_fake_tool"
  ln -s "$fx/fake_node.sh" "$tmp/path/hov_fake_path_tool"
  launcher_saved="$launcher"
  launcher="$tmp/own/hov_launch"
  PATH="$tmp/path:$PATH" launch "$fx/argv.yaml" --domain 9 --arg ctl=--csv=/tmp/x.csv --arg "ctl=a b" --arg ctl=--last
  launcher="$launcher_saved"
  expect_status 0
  common="--scenario
$fx/scenario.yaml"
  rest="--domain
9
--vehicle-id
3
--mode
realtime
--log-level
debug"
  expect_file "$run_dir/argv_vehicle" "$fx/fake_node.sh
$common
--config
$fx/node.yaml
$rest
--name
vehicle
--behave
argv
two words"
  expect_file "$run_dir/argv_ctl" "$fx/fake_node.sh
$common
$rest
--name
ctl
--behave
argv
--csv=/tmp/x.csv
a b
--last"
  expect_file "$run_dir/argv_own" "$tmp/own/hov_fake_tool
$common
$rest
--name
own
--behave
argv"
  expect_file "$run_dir/argv_pathy" "$tmp/path/hov_fake_path_tool
$common
$rest
--name
pathy
--behave
argv"
  expect_no_file "$run_dir/argv_spare"  # enabled: false
  expect_line "launch | started ctl (pid $(sed -nE 's/.*started ctl \(pid ([0-9]+)\).*/\1/p' "$tmp/err")): $fx/fake_node.sh --scenario $fx/scenario.yaml --domain 9 --vehicle-id 3 --mode realtime --log-level debug --name ctl --behave argv --csv=/tmp/x.csv 'a b' --last" "$tmp/errn"
  expect_line "launch | summary: vehicle exited 0, ctl exited 0, own exited 0, pathy exited 0; exit status 0" "$tmp/errn"
}

# ---- 2. stdout passthrough, stderr prefixing, nothing lost, --log-file -------------------------
case_streams() {
  fresh
  launch "$fx/streams.yaml" --log-file "$tmp/log"
  expect_status 0
  { for ((i = 1; i <= 1000; ++i)); do echo "out $i"; done; echo "out tail"; } >"$tmp/expected_out"
  { for ((i = 1; i <= 1000; ++i)); do echo "err $i"; done; echo "err tail"; } >"$tmp/expected_err"
  expect_same "stdout" "$tmp/expected_out" "$tmp/out"
  # stderr lines prefixed with the name padded to the longest name (longer_name: 11 characters).
  grep '^lines       | ' "$tmp/err" | sed 's/^lines       | //' >"$tmp/got_err"
  expect_same "prefixed stderr" "$tmp/expected_err" "$tmp/got_err"
  [ "$(grep -vc -e '^lines       | ' -e '^launch      | ' "$tmp/err")" -eq 0 ] || fail "stderr has unprefixed lines"
  # The exit is reported only after the output is drained.
  expect_before "lines       | err tail" "launch      | lines exited with status 0" "$tmp/err"
  expect_line "launch      | summary: lines exited 0, longer_name exited 0; exit status 0" "$tmp/err"
  # The log file has both streams, prefixed, and the launcher's lines.
  grep '^lines       | out ' "$tmp/log" | sed 's/^lines       | //' >"$tmp/log_out"
  grep '^lines       | err ' "$tmp/log" | sed 's/^lines       | //' >"$tmp/log_err"
  expect_same "stdout in the log" "$tmp/expected_out" "$tmp/log_out"
  expect_same "stderr in the log" "$tmp/expected_err" "$tmp/log_err"
  grep '^launch      | ' "$tmp/err" >"$tmp/launch_err"
  grep '^launch      | ' "$tmp/log" >"$tmp/launch_log"
  expect_same "launcher lines in the log" "$tmp/launch_err" "$tmp/launch_log"
  [ "$(wc -l <"$tmp/log")" -eq $((2002 + $(wc -l <"$tmp/launch_err"))) ] || fail "log file has extra lines"
}

# ---- 3. ends_stack, finish: wait ---------------------------------------------------------------
case_ends_stack() {
  fresh
  launch "$fx/ends_stack.yaml" --log-file "$run_dir/launch.log"
  expect_status 0
  expect_file "$run_dir/term_ctl_a" TERM
  expect_file "$run_dir/term_ctl_b" TERM
  expect_no_file "$run_dir/term_monitor"  # finished by itself, never signalled
  printf 'results: rms 0.354 m\nvehicle: final line\n' >"$tmp/expected_out"
  sort "$tmp/out" >"$tmp/sorted_out"
  expect_same "stdout" "$tmp/expected_out" "$tmp/sorted_out"
  expect_before "launch | vehicle exited with status 0" "launch | run over: vehicle ended the stack" "$tmp/errn"
  expect_before "launch | run over: vehicle ended the stack" "launch | waiting up to 20.0 s for monitor to finish" "$tmp/errn"
  expect_before "monitor | monitor: wrote the results" "launch | monitor exited with status 0" "$tmp/errn"
  expect_before "launch | monitor exited with status 0" "launch | stopping: SIGTERM to ctl_b, ctl_a (stop_timeout 10.0 s)" "$tmp/errn"
  expect_line "launch | summary: ctl_a stopped (exited 0), monitor exited 0, ctl_b stopped (exited 0), vehicle exited 0; exit status 0" "$tmp/errn"
  expect_no_orphans
}

# ---- 4. restart on-failure ---------------------------------------------------------------------
case_restart() {
  fresh
  launch "$fx/restart.yaml"
  expect_status 0
  expect_file "$run_dir/count_flaky" 3
  expect_count 3 "launch | started flaky (pid" "$tmp/errn"
  expect_count 2 "launch | flaky exited with status 1" "$tmp/errn"
  expect_count 2 "flaky | flaky: failing on run " "$tmp/errn"
  expect_before "launch | restarting flaky in 0.05 s (restart 1 of 3)" "launch | restarting flaky in 0.05 s (restart 2 of 3)" "$tmp/errn"
  expect_no_line_matching "restart 3 of 3" "$tmp/errn"
  expect_file "$run_dir/term_flaky" TERM
  expect_line "launch | summary: flaky restarted 2 times then stopped (exited 0), vehicle exited 0; exit status 0" "$tmp/errn"
}

case_restart_limit() {
  fresh
  launch "$fx/restart_limit.yaml"
  expect_status 2
  expect_file "$run_dir/count_flaky" 2
  expect_line "launch | restarting flaky in 0.05 s (restart 1 of 1)" "$tmp/errn"
  expect_count 1 "launch | restarting flaky" "$tmp/errn"
  expect_line "launch | run over: flaky failed" "$tmp/errn"
  expect_line "launch | summary: flaky restarted 1 time then FAILED: exited 1 (no restart left after 1), vehicle stopped (SIGTERM); exit status 2" "$tmp/errn"
}

case_restart_always() {
  fresh
  launch "$fx/restart_always.yaml"
  expect_status 0
  expect_file "$run_dir/count_once" 3
  expect_before "launch | restarting once in 0.0 s (restart 1 of 2)" "launch | restarting once in 0.0 s (restart 2 of 2)" "$tmp/errn"
  expect_before "launch | once has no restart left" "launch | run over: every component has exited" "$tmp/errn"
  expect_line "launch | summary: once restarted 2 times then exited 0; exit status 0" "$tmp/errn"
}

# ---- 5. restart never + failure ----------------------------------------------------------------
case_failure() {
  fresh
  launch "$fx/failure.yaml"
  expect_status 2
  expect_file "$run_dir/term_ctl_a" TERM
  expect_file "$run_dir/term_ctl_b" TERM
  expect_before "allocator | allocator: giving up" "launch | allocator exited with status 3" "$tmp/errn"
  expect_before "launch | run over: allocator failed" "launch | stopping: SIGTERM to ctl_b, ctl_a (stop_timeout 10.0 s)" "$tmp/errn"
  expect_line "launch | summary: ctl_a stopped (exited 0), allocator FAILED: exited 3 (restart never), ctl_b stopped (exited 0); exit status 2" "$tmp/errn"
  expect_no_orphans
}

# ---- 6. SIGTERM to the launcher; a child that ignores SIGTERM is SIGKILLed after stop_timeout --
start_background() {  # stack file: starts the launcher, waits until all three fakes are ready
  "$launcher" "$1" >"$tmp/out" 2>"$tmp/err" &
  bg_pid=$!
  # Safety net: SIGKILL the launcher after 40 s (the case then fails with status 137). Its
  # output goes to /dev/null and its sleep is killed with it, so it holds no pipe of ctest's.
  (
    trap 'kill "$sleeper" 2>/dev/null; exit 0' TERM
    sleep 40 &
    sleeper=$!
    wait "$sleeper" && kill -KILL "$bg_pid"
  ) >/dev/null 2>&1 &
  watchdog=$!
  local i
  for ((i = 0; i < 1000; ++i)); do
    [ -e "$run_dir/ready_ctl_a" ] && [ -e "$run_dir/ready_ctl_b" ] && [ -e "$run_dir/ready_stubborn" ] && return 0
    sleep 0.02
  done
  fail "the fakes did not become ready"
}
finish_background() {
  wait "$bg_pid"
  status=$?
  kill "$watchdog" 2>/dev/null
  wait "$watchdog" 2>/dev/null
  normalise "$tmp/err" >"$tmp/errn"
}

case_sigterm() {
  fresh
  start_background "$fx/sigterm.yaml"
  kill -TERM "$bg_pid"
  finish_background
  expect_status 143
  expect_file "$run_dir/term_ctl_a" TERM
  expect_file "$run_dir/term_ctl_b" TERM
  expect_file "$run_dir/term_stubborn" TERM  # got SIGTERM too, and went on running
  expect_before "launch | received SIGTERM" "launch | stopping: SIGTERM to stubborn, ctl_b, ctl_a (stop_timeout 1.0 s)" "$tmp/errn"
  expect_before "launch | stop_timeout 1.0 s expired: SIGKILL to stubborn" "launch | stubborn killed by signal SIGKILL" "$tmp/errn"
  expect_line "launch | summary: ctl_a stopped (exited 0), ctl_b stopped (exited 0), stubborn killed (SIGKILL); exit status 143" "$tmp/errn"
  expect_no_orphans
}

# ---- 6b. `watchdog:`: a component that falls silent is aborted, killed if it must be, restarted --
case_watchdog() {
  fresh
  ulimit -c 0  # the SIGABRTs below leave no core files
  mkdir -p "$tmp/tmpdir"
  TMPDIR="$tmp/tmpdir" launch "$fx/watchdog.yaml"
  expect_status 0
  local name
  for name in hung stubborn never_ready; do
    expect_file "$run_dir/count_$name" 2
    expect_count 2 "launch | started $name (pid" "$tmp/errn"
    expect_line "launch | restarting $name in 0.05 s (restart 1 of 3)" "$tmp/errn"
    expect_file "$run_dir/term_$name" TERM  # the healthy second run, stopped at the end
  done
  # Each gets its own NOTIFY_SOCKET and WATCHDOG_USEC; READY=1 arms the watchdog.
  expect_count 2 "launch | hung is ready: watchdog 2.0 s armed" "$tmp/errn"
  expect_count 1 "launch | never_ready is ready: watchdog 2.0 s armed" "$tmp/errn"
  # Frozen: SIGABRT ends it.
  expect_before "launch | hung: no keep-alive for 2.0 s (watchdog): frozen or stuck; SIGABRT, SIGKILL after stop_timeout 0.5 s" \
    "launch | hung killed by signal SIGABRT" "$tmp/errn"
  # Ignores SIGTERM and SIGABRT: SIGKILL after stop_timeout, and the run goes on.
  expect_before "launch | stubborn: no keep-alive for 2.0 s (watchdog): frozen or stuck; SIGABRT, SIGKILL after stop_timeout 0.5 s" \
    "launch | stubborn: still running stop_timeout 0.5 s after its watchdog expired: SIGKILL" "$tmp/errn"
  expect_before "launch | stubborn: still running stop_timeout 0.5 s after its watchdog expired: SIGKILL" \
    "launch | stubborn killed by signal SIGKILL" "$tmp/errn"
  # No READY=1 within startup_timeout.
  expect_before "launch | never_ready: not ready within startup_timeout 4.0 s: frozen or stuck; SIGABRT, SIGKILL after stop_timeout 0.5 s" \
    "launch | never_ready killed by signal SIGABRT" "$tmp/errn"
  expect_line "launch | summary: hung restarted 1 time then stopped (exited 0), stubborn restarted 1 time then stopped (exited 0), never_ready restarted 1 time then stopped (exited 0), vehicle exited 0; exit status 0" "$tmp/errn"
  expect_no_line_matching "systemd-notify failed" "$tmp/errn"
  expect_no_orphans
  # The keep-alive sockets were in a directory of $TMPDIR, gone with the launcher.
  [ -z "$(ls -A "$tmp/tmpdir")" ] || fail "left in TMPDIR: $(ls -A "$tmp/tmpdir")"
}

case_second_signal() {  # SIGINT (which a shell makes background jobs ignore: the launcher must still see it)
  fresh
  start_background "$fx/second_signal.yaml"
  kill -INT "$bg_pid"
  wait_for_log "ctl_a exited with status 0" && wait_for_log "ctl_b exited with status 0"
  kill -INT "$bg_pid"
  finish_background
  expect_status 130
  expect_file "$run_dir/term_stubborn" TERM
  expect_count 2 "launch | received SIGINT" "$tmp/errn"
  expect_before "launch | stopping: SIGTERM to stubborn, ctl_b, ctl_a (stop_timeout 60.0 s)" "launch | SIGINT while stopping: SIGKILL to stubborn" "$tmp/errn"
  expect_no_line_matching "expired" "$tmp/errn"
  expect_line "launch | summary: ctl_a stopped (exited 0), ctl_b stopped (exited 0), stubborn killed (SIGKILL); exit status 130" "$tmp/errn"
  expect_no_orphans
}

# A helper that escaped the component's process group: output closed after the grace period, the
# helper (re-parented to the launcher, a subreaper) killed at the end.
case_escaped_helper() {
  fresh
  launch "$fx/escape.yaml"
  expect_status 0
  expect_file "$tmp/out" "esc: left a helper behind"
  expect_before "launch | esc: output still open 2 s after it exited (a process outside its group holds it); closing it" "launch | esc exited with status 0" "$tmp/errn"
  expect_line "launch | killed 1 leftover descendant process(es)" "$tmp/errn"
  expect_line "launch | summary: esc exited 0; exit status 0" "$tmp/errn"
  helper=$(cat "$run_dir/pid_esc")
  if kill -0 "$helper" 2>/dev/null; then
    fail "helper $helper still running"
    kill -KILL "$helper"
  fi
}

# ---- 7. a program that cannot be executed ----------------------------------------------------
case_start_failure() {  # executable, but exec fails: the components already started are stopped
  fresh
  launch "$fx/start_failure.yaml"
  expect_status 2
  expect_line "launch | cannot start broken: $fx/bad_interpreter.sh: No such file or directory" "$tmp/errn"
  expect_line "launch | run over: broken could not be started" "$tmp/errn"
  expect_line "launch | stopping: SIGTERM to ctl_a (stop_timeout 10.0 s)" "$tmp/errn"
  expect_no_line_matching "started never" "$tmp/errn"
  # ctl_a may be stopped before or after its SIGTERM trap is installed: both are a clean stop.
  grep -qxE "launch \| summary: ctl_a stopped \((SIGTERM|exited 0)\), broken FAILED: could not be started \(No such file or directory\), never not started; exit status 2" "$tmp/errn" ||
    fail "summary line: $(grep summary "$tmp/errn")"
  expect_no_orphans
}

# ---- 8. the command line: --dry-run, and the exit statuses of errors -------------------------
# The options reach the command lines, the dry run prints on stdout and starts nothing; a bad stack
# file or option exits 1 and a missing program 2, each with its one error line on stderr (the text
# of every error and of the dry run: tests/unit/launch_test.cpp).
case_dry_run() {
  fresh
  launch "$fx/argv.yaml" --dry-run --only vehicle,spare --mode lockstep --vehicle-id 4 --log-level warn --arg "vehicle=--csv=/tmp/a b.csv"
  expect_status 0
  cat >"$tmp/expected_out" <<EOF
# stack argv_test ($fx/argv.yaml): domain 7, mode lockstep, vehicle_id 4, log_level warn
# vehicle: restart never
$fx/fake_node.sh --scenario $fx/scenario.yaml --config $fx/node.yaml --domain 7 --vehicle-id 4 --mode lockstep --log-level warn --name vehicle --behave argv 'two words' '--csv=/tmp/a b.csv'
# ctl: not started (not in --only)
# own: not started (not in --only)
# pathy: not started (not in --only)
# spare: restart never
$fx/fake_node.sh --scenario $fx/scenario.yaml --domain 7 --vehicle-id 4 --mode lockstep --log-level warn --name spare --behave argv
EOF
  expect_same "dry-run output" "$tmp/expected_out" "$tmp/out"
  [ ! -s "$tmp/err" ] || fail "stderr not empty: $(cat "$tmp/err")"
  [ -z "$(ls -A "$run_dir")" ] || fail "dry run started something: $(ls "$run_dir")"
  # --scenario replaces the stack file's scenario in every command line.
  cp "$fx/scenario.yaml" "$tmp/other_scenario.yaml"
  launch "$fx/argv.yaml" --dry-run --only spare --scenario "$tmp/other_scenario.yaml"
  expect_status 0
  expect_line "$fx/fake_node.sh --scenario $tmp/other_scenario.yaml --domain 7 --vehicle-id 3 --mode realtime --log-level debug --name spare --behave argv" "$tmp/out"
  # Errors, with and without --dry-run: one line on stderr, nothing on stdout, nothing started.
  printf 'name: x\nscenario: scenario.yaml\nmode: fast\ncomponents: []\n' >"$fx/bad_mode.yaml"
  printf 'name: x\nscenario: scenario.yaml\ncomponents:\n  - name: a\n    program: ./nope.sh\n' >"$fx/missing.yaml"
  local extra
  for extra in "" --dry-run; do
    launch "$fx/bad_mode.yaml" $extra
    expect_status 1
    expect_file "$tmp/err" "error: $fx/bad_mode.yaml: mode (line 3): unknown value 'fast'; expected one of: lockstep, realtime"
    launch "$fx/argv.yaml" $extra --arg ctl
    expect_status 1
    expect_file "$tmp/err" "error: --arg ctl: expected NAME=ARG, e.g. --arg monitor=--csv=out.csv"
    launch "$fx/missing.yaml" $extra
    expect_status 2
    expect_file "$tmp/err" "error: $fx/missing.yaml: components[0].program (line 5): program not found: $fx/nope.sh"
    [ ! -s "$tmp/out" ] || fail "stdout not empty${extra:+ with $extra}: $(cat "$tmp/out")"
  done
  # Command-line values are checked by CLI11 (its own wording): exit 1.
  launch "$fx/argv.yaml" --mode fast
  expect_status 1
  [ -z "$(ls -A "$run_dir")" ] || fail "a failed start started something: $(ls "$run_dir")"
}

# ---- 9. discovery servers at run time ---------------------------------------------------------
# A directory with a fake fast-discovery-server (launch_fixtures/fake_discovery_server.sh), to put
# first in $PATH: the launcher looks the servers' program up like any bare program name.
fake_discovery_path() {
  mkdir -p "$tmp/dsbin"
  ln -sf "$fx/fake_discovery_server.sh" "$tmp/dsbin/fast-discovery-server"
  ds="$tmp/dsbin/fast-discovery-server"
}
ip_path() { command -v ip; }
pid_of() { sed -nE "s/.*started $1 \(pid ([0-9]+)\).*/\1/p" "$tmp/errn" | head -1; }

# A real run: the servers start first, the vehicle ends the run although the servers still run,
# and they are stopped last.
case_discovery_run() {
  fresh
  fake_discovery_path
  PATH="$tmp/dsbin:$PATH" launch "$fx/discovery_run.yaml"
  expect_status 0
  expect_file "$run_dir/argv_discovery_server_0" "$ds
-i
0
-l
127.0.0.1
-p
14520"
  expect_file "$run_dir/argv_discovery_server_1" "$ds
-i
1
-l
127.0.0.1
-p
14521"
  # After the node options, both servers in id order, then the file's args.
  [ "$(sed -n 10,16p "$run_dir/argv_vehicle" | tr '\n' ' ')" = "--log-level info --discovery-server 127.0.0.1:14520 --discovery-server 127.0.0.1:14521 --name " ] ||
    fail "vehicle's argv: $(tr '\n' ' ' <"$run_dir/argv_vehicle")"
  expect_file "$run_dir/term_discovery_server_0" TERM
  expect_file "$run_dir/term_discovery_server_1" TERM
  # A server's stdout (its banner) is relayed prefixed on stderr: stdout stays the components'.
  [ ! -s "$tmp/out" ] || fail "stdout not empty: $(cat "$tmp/out")"
  expect_line "discovery_server_1 | ### fake server 1 is running ###" "$tmp/errn"
  expect_before "launch | started discovery_server_0 (pid $(pid_of discovery_server_0)): $ds -i 0 -l 127.0.0.1 -p 14520" \
    "launch | started discovery_server_1 (pid $(pid_of discovery_server_1)): $ds -i 1 -l 127.0.0.1 -p 14521" "$tmp/errn"
  expect_before "launch | started discovery_server_1 (pid $(pid_of discovery_server_1)): $ds -i 1 -l 127.0.0.1 -p 14521" \
    "launch | started ctl (pid $(pid_of ctl)): $fx/fake_node.sh --scenario $fx/scenario.yaml --domain 0 --vehicle-id 1 --mode lockstep --log-level info --discovery-server 127.0.0.1:14520 --discovery-server 127.0.0.1:14521 --name ctl --behave service" "$tmp/errn"
  expect_line "launch | stopping: SIGTERM to ctl, discovery_server_1, discovery_server_0 (stop_timeout 10.0 s)" "$tmp/errn"
  expect_line "launch | summary: discovery_server_0 stopped (exited 0), discovery_server_1 stopped (exited 0), ctl stopped (exited 0), vehicle exited 0; exit status 0" "$tmp/errn"
  expect_no_orphans
  # Nor does a server keep a run going by itself: once the components (here with DDS Security,
  # which the fakes accept) have exited, the run is over and the server is stopped (before or
  # after its SIGTERM trap is in place).
  mkdir -p "$fx/sec/identities/vehicle" "$fx/sec/identities/ctl_id"
  PATH="$tmp/dsbin:$PATH" launch "$fx/security.yaml"
  expect_status 0
  expect_line "launch | run over: every component has exited" "$tmp/errn"
  grep -qxE "launch \| summary: discovery_server_0 stopped \((SIGTERM|exited 0)\), vehicle exited 0, ctl exited 0; exit status 0" "$tmp/errn" ||
    fail "summary line: $(grep summary "$tmp/errn")"
  expect_no_orphans
}

# ---- 10. a run in a network namespace ---------------------------------------------------------
# A real run on a network namespace made for the test: the component runs inside it, as the very
# process the launcher started (ip netns exec execs), and gets the launcher's SIGTERM.
case_netns_run() {
  fresh
  local ns="hovl_test$$"
  cat >"$fx/netns_run.yaml" <<EOF
name: netns_test
scenario: scenario.yaml
stop_timeout: 10
hosts:
  box: {netns: $ns, address: 10.77.0.9}
components:
  - name: svc
    host: box
    program: ./fake_node.sh
    args: [--name, svc, --behave, service]
  - name: inside
    host: box
    program: ./fake_node.sh
    args: [--name, inside, --behave, where, --wait-for, "svc,outside"]
    ends_stack: true
  - name: outside
    program: ./fake_node.sh
    args: [--name, outside, --behave, where]
EOF
  # Before the namespace exists: exit 2 naming the key, nothing started.
  launch "$fx/netns_run.yaml"
  expect_status 2
  expect_file "$tmp/err" "error: $fx/netns_run.yaml: hosts.box.netns (line 5): network namespace '$ns' does not exist (no /run/netns/$ns); create it first (ip netns add NAME; test hosts: deploy/netns/test_hosts.sh up N)"
  if [ "$(id -u)" -ne 0 ] || ! command -v ip >/dev/null || ! ip netns add "$ns"; then
    echo "SKIP [netns_run]: the real run needs root and ip netns (ip netns add failed)"
    return
  fi
  netns_made="$ns"
  launch "$fx/netns_run.yaml"
  expect_status 0
  local inside_ns own_ns
  inside_ns=$(ip netns exec "$ns" readlink /proc/self/ns/net)
  own_ns=$(readlink /proc/self/ns/net)
  [ "$inside_ns" != "$own_ns" ] || fail "the test namespace is the test's own"
  expect_file "$run_dir/netns_inside" "$inside_ns"
  expect_file "$run_dir/netns_outside" "$own_ns"
  expect_file "$run_dir/pid_inside" "$(pid_of inside)"
  expect_file "$run_dir/term_svc" TERM
  grep -qxF -- "--interface" "$run_dir/argv_inside" || fail "inside got no --interface"
  grep -qxF -- "10.77.0.9" "$run_dir/argv_inside" || fail "inside got no 10.77.0.9"
  grep -qxF -- "--interface" "$run_dir/argv_outside" && fail "outside (local host) got --interface"
  expect_line "launch | started svc (pid $(pid_of svc)): $(ip_path) netns exec $ns $fx/fake_node.sh --scenario $fx/scenario.yaml --domain 0 --vehicle-id 1 --mode lockstep --log-level info --interface 10.77.0.9 --name svc --behave service" "$tmp/errn"
  # outside may or may not have exited by itself when inside ends the run.
  grep -qxE "launch \| summary: svc stopped \(exited 0\), inside exited 0, outside (exited 0|stopped \((SIGTERM|exited 0)\)); exit status 0" "$tmp/errn" ||
    fail "summary line: $(grep summary "$tmp/errn")"
  expect_no_orphans
  ip netns del "$ns" && netns_made=""
}

# ---- 11. --emit-systemd: the files and install commands (their contents: tests/unit/launch_test.cpp)
case_emit_systemd() {
  fresh
  fake_discovery_path
  local out="$tmp/units"
  PATH="$tmp/dsbin:$PATH" FASTRTPS_DEFAULT_PROFILES_FILE="$fx/qos.xml" launch "$fx/systemd.yaml" --emit-systemd "$out"
  expect_status 0
  [ ! -s "$tmp/err" ] || fail "stderr not empty: $(cat "$tmp/err")"
  (cd "$out" && find . -type f | sort) >"$tmp/got_tree"
  printf '%s\n' ./control_pc/hov-sysd_test-ctl.service ./control_pc/hov-sysd_test.target ./local/hov-sysd_test-monitor.service \
    ./local/hov-sysd_test.target ./vehicle_pc/hov-sysd_test-discovery_server_0.service ./vehicle_pc/hov-sysd_test-vehicle.service \
    ./vehicle_pc/hov-sysd_test.target >"$tmp/expected_tree"
  expect_same "files on disk (none for spare: enabled: false)" "$tmp/expected_tree" "$tmp/got_tree"
  expect_count 7 "wrote $out/" "$tmp/out"
  expect_line "#   this computer (vehicle_pc, local): cp $out/vehicle_pc/hov-* $out/local/hov-* /etc/systemd/system/ && systemctl daemon-reload && systemctl enable --now hov-sysd_test.target" "$tmp/out"
  # The programs are resolved as for a run (the server in $PATH); the environment is passed on.
  expect_line "ExecStart=$ds -i 0 -l 10.77.0.1 -p 11811" "$out/vehicle_pc/hov-sysd_test-discovery_server_0.service"
  expect_line "Environment=FASTRTPS_DEFAULT_PROFILES_FILE=$fx/qos.xml" "$out/local/hov-sysd_test-monitor.service"
  [ -z "$(ls -A "$run_dir")" ] || fail "--emit-systemd started something: $(ls "$run_dir")"
  # systemd's own check, where it works in this environment (it needs no running systemd, but an
  # ssh host's ExecStart is a path on the other computer: checked for content only, above).
  if [ -x /usr/bin/systemd-analyze ] && systemd-analyze verify "$out/local/hov-sysd_test.target" >/dev/null 2>&1; then
    local dir
    for dir in vehicle_pc local; do
      if ! systemd-analyze verify "$out/$dir"/* >"$tmp/verify" 2>&1 || [ -s "$tmp/verify" ]; then
        fail "systemd-analyze verify $dir:"
        cat "$tmp/verify"
      fi
    done
  else
    echo "note [emit_systemd]: systemd-analyze verify does not work here; checked the unit contents only"
  fi
  # --emit-systemd and --dry-run exclude each other.
  launch "$fx/systemd.yaml" --emit-systemd "$out" --dry-run
  expect_status 1
}

# A dry run checks what a real launch would read: the project's own programs (here the real
# observer and vehicle, next to the launcher) run with --check; a scenario that is not one fails
# the dry run naming the component, its place in the stack file and the program's own error.
case_dry_run_checks() {
  local dir
  dir="$(dirname "$launcher")"
  if [ ! -x "$dir/hov_observer" ]; then fail "no hov_observer next to the launcher"; return; fi
  cat >"$tmp/checked.yaml" <<YAML
name: checked
scenario: $root/deploy/scenarios/a_qpso_mpc_hybrid.yaml
components:
  - name: observer
    program: hov_observer
    config: $root/deploy/config/observer.yaml
  - name: vehicle
    program: hov_vehicle
    config: $root/deploy/config/vehicle.yaml
    ends_stack: true
YAML
  launch "$tmp/checked.yaml" --dry-run
  expect_status 0
  expect_line "# checked observer: observer: $root/deploy/scenarios/a_qpso_mpc_hybrid.yaml and $root/deploy/config/observer.yaml: valid" "$tmp/err"
  sed "s|scenario: .*|scenario: $root/README.md|" "$tmp/checked.yaml" >"$tmp/not_a_scenario.yaml"
  launch "$tmp/not_a_scenario.yaml" --dry-run
  expect_status 1
  expect_line "error: $tmp/not_a_scenario.yaml: components[0] (line 4): observer would not start:" "$tmp/err"
  grep -qF "$root/README.md: line" "$tmp/err" || fail "the program's own error (naming README.md) is not shown"
}

# ctest registers one test per case name (tests/CMakeLists.txt), all but dry_run_checks (which
# needs the real hov_observer and hov_vehicle next to the launcher): it runs when every case does.
cases="dry_run_checks argv streams ends_stack restart restart_limit restart_always failure sigterm watchdog second_signal escaped_helper start_failure dry_run discovery_run netns_run emit_systemd"
[ -n "$only_case" ] && cases="$only_case"
for c in $cases; do
  if ! declare -F "case_$c" >/dev/null; then
    echo "unknown case '$c'; cases: $cases"
    exit 2
  fi
  case_name="$c"
  case_failed=0
  "case_$c"
  if [ "$case_failed" -eq 0 ]; then
    echo "ok   $c"
    passed=$((passed + 1))
  else
    echo "---- launcher stderr of the last run in $c:"
    cat "$tmp/err" 2>/dev/null | head -60
    failures=$((failures + 1))
  fi
done
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
