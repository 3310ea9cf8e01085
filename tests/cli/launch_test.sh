#!/usr/bin/env bash
# Behaviour of the launcher (hov_launch) with fake components (launch_fixtures/fake_node.sh, shell
# scripts that take the components' arguments). Usage:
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

# ---- 7. bad stack files and command lines ----------------------------------------------------
expect_error() {  # description, expected stderr line, launcher arguments...
  local what="$1" message="$2"
  shift 2
  launch "$@"
  if [ "$status" -ne 1 ]; then fail "$what: exit status $status, expected 1"; fi
  if [ -s "$tmp/out" ]; then fail "$what: stdout not empty"; fi
  if [ "$(wc -l <"$tmp/err")" -ne 1 ] || [ "$(cat "$tmp/err")" != "$message" ]; then
    fail "$what: stderr is:"
    cat "$tmp/err"
    echo "expected: $message"
  fi
}

bad() {  # name, contents -> path
  printf '%s\n' "$2" >"$fx/bad_$1.yaml"
  echo "$fx/bad_$1.yaml"
}

case_bad_stack() {
  fresh
  local good='  - name: a
    program: ./fake_node.sh
  - name: b
    program: ./fake_node.sh'
  local f
  f=$(bad missing_components 'name: x
scenario: scenario.yaml')
  expect_error "missing components" "error: $f: components (line 1): missing required key" "$f"
  f=$(bad unknown_key "name: x
scenario: scenario.yaml
domian: 3
components:
$good")
  expect_error "unknown key" "error: $f: domian (line 3): unknown key; known keys here: components, discovery, domain, finish_timeout, hosts, log_level, mode, name, scenario, security, stop_timeout, vehicle_id" "$f"
  f=$(bad bad_mode "name: x
scenario: scenario.yaml
mode: fast
components:
$good")
  expect_error "bad mode" "error: $f: mode (line 3): unknown value 'fast'; expected one of: lockstep, realtime" "$f"
  f=$(bad duplicate "name: x
scenario: scenario.yaml
components:
$good
  - name: a
    program: ./fake_node.sh")
  expect_error "duplicate name" "error: $f: components[2].name (line 8): duplicate component name 'a' (also components[0])" "$f"
  f=$(bad no_scenario "name: x
scenario: nope.yaml
components:
$good")
  expect_error "missing scenario file" "error: $f: scenario (line 2): no such file: $fx/nope.yaml" "$f"
  f=$(bad good "name: x
scenario: scenario.yaml
components:
$good")
  expect_error "unknown --arg name" "error: $f: components (line 4): --arg names 'ghost', which is not a component of this stack (components: a, b)" "$f" --arg ghost=--x
  expect_error "unknown --only name" "error: $f: components (line 4): --only names 'ghost', which is not a component of this stack (components: a, b)" "$f" --only a,ghost
  expect_error "--arg without =" "error: --arg a: expected NAME=ARG, e.g. --arg monitor=--csv=out.csv" "$f" --arg a
  f=$(bad component_key "name: x
scenario: scenario.yaml
components:
$good
    restrat: always")
  expect_error "unknown component key" "error: $f: components[1].restrat (line 8): unknown key; known keys here: args, config, enabled, ends_stack, finish, host, identity, max_restarts, name, program, restart, restart_delay" "$f"
  f=$(bad restart_value "name: x
scenario: scenario.yaml
components:
$good
    restart: sometimes")
  expect_error "bad restart" "error: $f: components[1].restart (line 8): unknown value 'sometimes'; expected one of: never, on-failure, always" "$f"
  f=$(bad args_scalar "name: x
scenario: scenario.yaml
components:
$good
    args: --x 1")
  expect_error "args not a list" "error: $f: components[1].args (line 8): expected a list of strings, e.g. [\"--csv\", \"out.csv\"]" "$f"
  f=$(bad name_upper "name: x
scenario: scenario.yaml
components:
  - name: Vehicle
    program: ./fake_node.sh")
  expect_error "bad name" "error: $f: components[0].name (line 4): invalid name 'Vehicle'; use lower-case letters, digits and '_'" "$f"
  f=$(bad no_program "name: x
scenario: scenario.yaml
components:
  - name: a")
  expect_error "missing program" "error: $f: components[0].program (line 4): missing required key" "$f"
  f=$(bad empty "name: x
scenario: scenario.yaml
components: []")
  expect_error "empty components" "error: $f: components (line 3): expected at least one component" "$f"
  f=$(bad domain "name: x
scenario: scenario.yaml
domain: 300
components:
$good")
  expect_error "domain out of range" "error: $f: domain (line 3): value 300 out of range [0, 232]" "$f"
  f=$(bad config "name: x
scenario: scenario.yaml
components:
$good
    config: missing.yaml")
  expect_error "missing config file" "error: $f: components[1].config (line 8): no such file: $fx/missing.yaml" "$f"
  f=$(bad syntax 'name: [x')
  expect_error "YAML syntax" "error: $f: line 2: YAML syntax error: end of sequence flow not found" "$f"
  expect_error "missing stack file" "error: $fx/absent.yaml: cannot open file (no such file)" "$fx/absent.yaml"
  # Command-line values are checked by CLI11 (its own wording): exit 1 and nothing started.
  launch "$fx/bad_good.yaml" --mode fast
  expect_status 1
  expect_no_line_matching "started" "$tmp/err"
}

# ---- 8. programs that cannot be started --------------------------------------------------------
case_missing_program() {
  fresh
  f=$(bad programs "name: x
scenario: scenario.yaml
components:
  - name: a
    program: hov_does_not_exist_anywhere
  - name: b
    program: ./nope.sh
  - name: c
    program: ./node.yaml")
  for extra in "" --dry-run; do
    launch "$f" $extra
    expect_status 2
    printf '%s\n' \
      "error: $f: components[0].program (line 5): program 'hov_does_not_exist_anywhere' not found in $(cd "$(dirname "$launcher")" && pwd -P) or \$PATH" \
      "error: $f: components[1].program (line 7): program not found: $fx/nope.sh" \
      "error: $f: components[2].program (line 9): not an executable file: $fx/node.yaml" >"$tmp/expected_err"
    expect_same "errors${extra:+ with $extra}" "$tmp/expected_err" "$tmp/err"
    [ ! -s "$tmp/out" ] || fail "stdout not empty"
  done
}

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

# ---- 9. --dry-run ------------------------------------------------------------------------------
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
  launch "$fx/restart.yaml" --dry-run
  expect_status 0
  expect_line "# flaky: restart on-failure, max_restarts 3, restart_delay 0.05 s" "$tmp/out"
  expect_line "# vehicle: restart never, ends_stack" "$tmp/out"
  launch "$fx/ends_stack.yaml" --dry-run
  expect_line "# monitor: restart never, finish wait" "$tmp/out"
  # --scenario replaces the stack file's scenario in every command line.
  cp "$fx/scenario.yaml" "$tmp/other_scenario.yaml"
  launch "$fx/argv.yaml" --dry-run --only spare --scenario "$tmp/other_scenario.yaml"
  expect_status 0
  expect_line "$fx/fake_node.sh --scenario $tmp/other_scenario.yaml --domain 7 --vehicle-id 3 --mode realtime --log-level debug --name spare --behave argv" "$tmp/out"
}

# ---- 10. multi-host: hosts, ssh, discovery servers, security, systemd units ---------------------
# A directory with a fake fast-discovery-server (launch_fixtures/fake_discovery_server.sh), to put
# first in $PATH: the launcher looks the servers' program up like any bare program name.
fake_discovery_path() {
  mkdir -p "$tmp/dsbin"
  ln -sf "$fx/fake_discovery_server.sh" "$tmp/dsbin/fast-discovery-server"
  ds="$tmp/dsbin/fast-discovery-server"
}
ip_path() { command -v ip; }
pid_of() { sed -nE "s/.*started $1 \(pid ([0-9]+)\).*/\1/p" "$tmp/errn" | head -1; }

case_hosts_dry_run() {
  fresh
  local ip node_opts
  ip=$(ip_path)
  node_opts="--scenario $fx/scenario.yaml --domain 0 --vehicle-id 1 --mode lockstep --log-level info"
  launch "$fx/hosts.yaml" --dry-run
  expect_status 0
  cat >"$tmp/expected_out" <<EOF
# stack hosts_test ($fx/hosts.yaml): domain 0, mode lockstep, vehicle_id 1, log_level info
# host local: this computer
# host vehicle_pc: netns hovh1, address 10.77.0.1
# host ship_pc: this computer, address 127.0.0.1
# host bare_ns: netns hovh2
# vehicle on vehicle_pc
# vehicle: restart never
$ip netns exec hovh1 $fx/fake_node.sh $node_opts --interface 10.77.0.1 --name vehicle
# ship on ship_pc
# ship: restart never
$fx/fake_node.sh $node_opts --interface 127.0.0.1 --name ship
# plain on local
# plain: restart never
$fx/fake_node.sh $node_opts --name plain
# bare on bare_ns
# bare: restart never
$ip netns exec hovh2 $fx/fake_node.sh $node_opts --name bare
# explicit: not started (enabled: false)
EOF
  expect_same "dry-run output" "$tmp/expected_out" "$tmp/out"
  [ ! -s "$tmp/err" ] || fail "stderr not empty: $(cat "$tmp/err")"
  [ -z "$(ls -A "$run_dir")" ] || fail "dry run started something: $(ls "$run_dir")"
  # The dry run needs no namespace; --only and --arg work as before.
  launch "$fx/hosts.yaml" --dry-run --only explicit --arg explicit=--x
  expect_status 0
  expect_line "# explicit on local" "$tmp/out"
  expect_line "$fx/fake_node.sh $node_opts --x" "$tmp/out"
  expect_count 1 "fake_node.sh" "$tmp/out"
}

case_ssh_dry_run() {
  fresh
  # Paths: the longest matching local prefix wins ($fx under $tmp), only at a '/' boundary (so
  # ${fx}x/y falls back to $tmp), also after --opt=; relative paths and the ssh options (the local
  # ssh client's) stay; the profiles file is passed on (made absolute, rewritten) with env.
  cat >"$fx/ssh.yaml" <<EOF
name: ssh_test
scenario: scenario.yaml
hosts:
  control_pc:
    ssh: hov@192.168.10.2
    address: 192.168.10.2
    ssh_options: ["-p", "2222", "-i", "$tmp/key"]
    paths: {$tmp: /srv/tmp, $fx/: /opt/hov}
  same_paths: {ssh: pc3}
components:
  - name: ctl
    host: control_pc
    program: ./fake_node.sh
    config: node.yaml
    args: [--name, ctl, "--csv=$tmp/out.csv", "${fx}x/y", "it's", relative/path]
  - name: third
    host: same_paths
    program: ./fake_node.sh
EOF
  local ssh node_opts
  ssh=$(command -v ssh) || { fail "no ssh client in \$PATH"; return; }
  node_opts="--domain 0 --vehicle-id 1 --mode lockstep --log-level info"
  pushd "$tmp" >/dev/null || return
  FASTRTPS_DEFAULT_PROFILES_FILE=fx/qos.xml launch "$fx/ssh.yaml" --dry-run --arg "ctl=--log=$fx"
  popd >/dev/null || return
  expect_status 0
  local remote="exec env FASTRTPS_DEFAULT_PROFILES_FILE=/opt/hov/qos.xml /opt/hov/fake_node.sh --scenario /opt/hov/scenario.yaml --config /opt/hov/node.yaml $node_opts --interface 192.168.10.2 --name ctl --csv=/srv/tmp/out.csv /srv/tmp/fxx/y 'it'\\''s' relative/path --log=/opt/hov"
  expect_line "# host control_pc: ssh hov@192.168.10.2, address 192.168.10.2, path $tmp -> /srv/tmp, path $fx -> /opt/hov" "$tmp/out"
  expect_line "# ctl on control_pc" "$tmp/out"
  expect_line "$ssh -o BatchMode=yes -tt -p 2222 -i $tmp/key hov@192.168.10.2 -- $(shell_quote "$remote")" "$tmp/out"
  # Without paths: the same paths on both computers; without the variable: no env.
  launch "$fx/ssh.yaml" --dry-run --only third
  expect_status 0
  expect_line "$ssh -o BatchMode=yes -tt pc3 -- 'exec $fx/fake_node.sh --scenario $fx/scenario.yaml $node_opts'" "$tmp/out"
}
# The launcher's quoting (stack.cpp shell_quote) for one argument.
shell_quote() {
  if [[ "$1" =~ ^[A-Za-z0-9_@%+=:,./-]+$ ]]; then
    printf '%s' "$1"
  else
    printf "'%s'" "${1//\'/\'\\\'\'}"
  fi
}

case_discovery_dry_run() {
  fresh
  fake_discovery_path
  local ip node_opts servers="--discovery-server 10.77.0.1:11811 --discovery-server 10.77.0.2:11812"
  ip=$(ip_path)
  node_opts="--scenario $fx/scenario.yaml --domain 0 --vehicle-id 1 --mode lockstep --log-level info"
  PATH="$tmp/dsbin:$PATH" launch "$fx/discovery.yaml" --dry-run --only ctl
  expect_status 0
  cat >"$tmp/expected_out" <<EOF
# stack discovery_test ($fx/discovery.yaml): domain 0, mode lockstep, vehicle_id 1, log_level info
# host local: this computer
# host vehicle_pc: netns hovh1, address 10.77.0.1
# host control_pc: netns hovh2, address 10.77.0.2
# discovery_server_0 on vehicle_pc
# discovery_server_0: restart on-failure, max_restarts 3, restart_delay 1 s
$ip netns exec hovh1 $ds -i 0 -l 10.77.0.1 -p 11811
# discovery_server_1 on control_pc
# discovery_server_1: restart always, max_restarts 5, restart_delay 0.5 s
$ip netns exec hovh2 $ds -i 1 -l 10.77.0.2 -p 11812
# vehicle: not started (not in --only)
# ctl on control_pc
# ctl: restart never
$ip netns exec hovh2 $fx/fake_node.sh $node_opts --interface 10.77.0.2 $servers --name ctl
# monitor: not started (not in --only)
EOF
  expect_same "dry-run output (--only ctl: the servers still run)" "$tmp/expected_out" "$tmp/out"
  PATH="$tmp/dsbin:$PATH" launch "$fx/discovery.yaml" --dry-run
  expect_status 0
  expect_line "$ip netns exec hovh1 $fx/fake_node.sh $node_opts --interface 10.77.0.1 $servers --name vehicle" "$tmp/out"
  expect_line "$fx/fake_node.sh $node_opts $servers --name monitor" "$tmp/out"
  expect_before "$ip netns exec hovh2 $ds -i 1 -l 10.77.0.2 -p 11812" "$ip netns exec hovh1 $fx/fake_node.sh $node_opts --interface 10.77.0.1 $servers --name vehicle" "$tmp/out"
  # The server's program is looked up like any other.
  timeout -s KILL 60 env PATH=/nonexistent "$launcher" "$fx/discovery.yaml" --dry-run >"$tmp/out" 2>"$tmp/err"
  status=$?
  expect_status 2
  expect_line "error: $fx/discovery.yaml: discovery.servers[0] (line 9): program 'fast-discovery-server' not found in $(cd "$(dirname "$launcher")" && pwd -P) or \$PATH (Debian package fastdds-tools)" "$tmp/err"
}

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
}

case_security_dry_run() {
  fresh
  fake_discovery_path
  mkdir -p "$fx/sec/identities/vehicle" "$fx/sec/identities/ctl_id" "$tmp/other/identities/vehicle" "$tmp/other/identities/ctl_id"
  local node_opts="--scenario $fx/scenario.yaml --domain 0 --vehicle-id 1 --mode lockstep --log-level info --discovery-server 127.0.0.1:11811"
  PATH="$tmp/dsbin:$PATH" launch "$fx/security.yaml" --dry-run
  expect_status 0
  cat >"$tmp/expected_out" <<EOF
# stack security_test ($fx/security.yaml): domain 0, mode lockstep, vehicle_id 1, log_level info
# discovery_server_0: restart on-failure, max_restarts 3, restart_delay 1 s
$ds -i 0 -l 127.0.0.1 -p 11811
# vehicle: restart never
$fx/fake_node.sh $node_opts --security $fx/sec/identities/vehicle --name vehicle
# ctl: restart never
$fx/fake_node.sh $node_opts --security $fx/sec/identities/ctl_id --name ctl
# spare: not started (enabled: false)
EOF
  expect_same "dry-run output" "$tmp/expected_out" "$tmp/out"
  # --security overrides the file's directory (relative to the working directory).
  pushd "$tmp" >/dev/null || return
  PATH="$tmp/dsbin:$PATH" launch "$fx/security.yaml" --dry-run --security other
  popd >/dev/null || return
  expect_status 0
  expect_line "$fx/fake_node.sh $node_opts --security $tmp/other/identities/ctl_id --name ctl" "$tmp/out"
  # --security switches security on for a stack without it: spare's identity (its name) must exist.
  expect_error "identity missing under --security" "error: $fx/argv.yaml: components[4].identity (line 22): no identity 'spare' in $tmp/other (no directory $tmp/other/identities/spare; make the identities with: hov_pki init $tmp/other)" \
    "$fx/argv.yaml" --dry-run --only spare --security "$tmp/other"
  mkdir -p "$tmp/other/identities/spare"
  launch "$fx/argv.yaml" --dry-run --only spare --security "$tmp/other"
  expect_status 0
  expect_line "$fx/fake_node.sh --scenario $fx/scenario.yaml --domain 7 --vehicle-id 3 --mode realtime --log-level debug --security $tmp/other/identities/spare --name spare --behave argv" "$tmp/out"
  # A real run: the fakes accept --security; they exit at once and the run is over although the
  # discovery server still runs (it is stopped; before or after its SIGTERM trap is in place).
  PATH="$tmp/dsbin:$PATH" launch "$fx/security.yaml"
  expect_status 0
  expect_line "launch | run over: every component has exited" "$tmp/errn"
  grep -qxE "launch \| summary: discovery_server_0 stopped \((SIGTERM|exited 0)\), vehicle exited 0, ctl exited 0; exit status 0" "$tmp/errn" ||
    fail "summary line: $(grep summary "$tmp/errn")"
  expect_no_orphans
}

case_multihost_errors() {
  fresh
  fake_discovery_path
  local f head='name: x
scenario: scenario.yaml'
  f=$(bad unknown_host "$head
hosts:
  vehicle_pc: {netns: hovh1}
  control_pc: {ssh: pc2}
components:
  - name: a
    program: ./fake_node.sh
  - name: b
    host: vehicle_cp
    program: ./fake_node.sh")
  expect_error "unknown host" "error: $f: components[1].host (line 10): unknown host 'vehicle_cp'; hosts: local, vehicle_pc, control_pc" "$f"
  f=$(bad unknown_host_no_hosts "$head
components:
  - name: a
    host: pc1
    program: ./fake_node.sh")
  expect_error "unknown host, no hosts" "error: $f: components[0].host (line 5): unknown host 'pc1'; hosts: local (define others in the stack's \`hosts\` mapping)" "$f"
  f=$(bad both "$head
hosts:
  pc:
    netns: hovh1
    ssh: hov@pc
components:
  - name: a
    program: ./fake_node.sh")
  expect_error "netns and ssh" "error: $f: hosts.pc (line 5): has both netns and ssh; a host is either a network namespace on this computer (netns) or another computer (ssh)" "$f"
  f=$(bad no_address "$head
hosts:
  control_pc: {ssh: hov@192.168.10.2}
discovery:
  servers:
    - {host: control_pc, port: 11811}
components:
  - name: a
    program: ./fake_node.sh")
  expect_error "server on a host without address" "error: $f: discovery.servers[0].host (line 7): host 'control_pc' has no address; a discovery server listens on its host's address: add \`address\` to hosts.control_pc" "$f"
  f=$(bad host_key "$head
hosts:
  pc: {netns: hovh1, adress: 10.77.0.1}
components:
  - name: a
    program: ./fake_node.sh")
  expect_error "unknown host key" "error: $f: hosts.pc.adress (line 4): unknown key; known keys here: address, netns, paths, ssh, ssh_options" "$f"
  f=$(bad bad_address "$head
hosts:
  pc: {netns: hovh1, address: 10.77.0.300}
components:
  - name: a
    program: ./fake_node.sh")
  expect_error "bad address" "error: $f: hosts.pc.address (line 4): expected an IPv4 address (e.g. 10.77.0.1), got '10.77.0.300'" "$f"
  f=$(bad ssh_options_netns "$head
hosts:
  pc: {netns: hovh1, ssh_options: [-v]}
components:
  - name: a
    program: ./fake_node.sh")
  expect_error "ssh_options on a netns host" "error: $f: hosts.pc.ssh_options (line 4): only for a host reached by ssh" "$f"
  f=$(bad relative_paths "$head
hosts:
  pc: {ssh: pc, paths: {build: /opt/hov}}
components:
  - name: a
    program: ./fake_node.sh")
  expect_error "relative path prefix" "error: $f: hosts.pc.paths.build (line 4): expected an absolute local path prefix, got 'build'" "$f"
  f=$(bad local_host "$head
hosts:
  local: {address: 127.0.0.1}
components:
  - name: a
    program: ./fake_node.sh")
  expect_error "host named local" "error: $f: hosts.local (line 4): 'local' is the launcher's own computer (the host of a component without \`host\`); give this host another name" "$f"
  f=$(bad server_twice "$head
discovery:
  servers:
    - {port: 11811}
    - {host: local, port: 11811}
components:
  - name: a
    program: ./fake_node.sh")
  expect_error "two servers on one port" "error: $f: discovery.servers[1].port (line 6): discovery server 0 already listens on 127.0.0.1:11811" "$f"
  f=$(bad server_name "$head
discovery:
  servers:
    - {port: 11811}
components:
  - name: discovery_server_0
    program: ./fake_node.sh")
  expect_error "component named like a server" "error: $f: components[0] (line 7): the name 'discovery_server_0' belongs to the launcher's discovery server 0 (discovery.servers[0]); rename the component" "$f"
  # Security: the directory, then every selected component's identity.
  f=$(bad no_secdir "$head
security: nosuch
components:
  - name: a
    program: ./fake_node.sh")
  expect_error "missing SECDIR" "error: $f: security (line 3): no such directory: $fx/nosuch (make it with: hov_pki init $fx/nosuch)" "$f"
  expect_error "missing --security DIR" "error: --security: no such directory: $tmp/nosuch (make it with: hov_pki init $tmp/nosuch)" "$f" --security "$tmp/nosuch"
  mkdir -p "$fx/sec/identities/a"
  f=$(bad no_identity "$head
security: sec
components:
  - name: a
    program: ./fake_node.sh
  - name: b
    identity: b_id
    program: ./fake_node.sh
  - name: c
    program: ./fake_node.sh")
  expect_error "missing identity" "error: $f: components[1].identity (line 8): no identity 'b_id' in $fx/sec (no directory $fx/sec/identities/b_id; make the identities with: hov_pki init $fx/sec)" "$f"
  expect_error "missing default identity" "error: $f: components[2].identity (line 10): no identity 'c' in $fx/sec (no directory $fx/sec/identities/c; make the identities with: hov_pki init $fx/sec)" "$f" --only a,c
  launch "$f" --only a --dry-run
  expect_status 0
}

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

case_emit_systemd() {
  fresh
  fake_discovery_path
  local out="$tmp/units"
  PATH="$tmp/dsbin:$PATH" FASTRTPS_DEFAULT_PROFILES_FILE="$fx/qos.xml" launch "$fx/systemd.yaml" --emit-systemd "$out"
  expect_status 0
  [ ! -s "$tmp/err" ] || fail "stderr not empty: $(cat "$tmp/err")"
  printf '%s\n' "wrote $out/vehicle_pc/hov-sysd_test-discovery_server_0.service" "wrote $out/vehicle_pc/hov-sysd_test-vehicle.service" \
    "wrote $out/vehicle_pc/hov-sysd_test.target" "wrote $out/control_pc/hov-sysd_test-ctl.service" \
    "wrote $out/control_pc/hov-sysd_test.target" "wrote $out/local/hov-sysd_test-monitor.service" \
    "wrote $out/local/hov-sysd_test.target" >"$tmp/expected_files"
  grep '^wrote ' "$tmp/out" >"$tmp/got_files"
  expect_same "files written" "$tmp/expected_files" "$tmp/got_files"
  (cd "$out" && find . -type f | sort) >"$tmp/got_tree"
  printf '%s\n' ./control_pc/hov-sysd_test-ctl.service ./control_pc/hov-sysd_test.target ./local/hov-sysd_test-monitor.service \
    ./local/hov-sysd_test.target ./vehicle_pc/hov-sysd_test-discovery_server_0.service ./vehicle_pc/hov-sysd_test-vehicle.service \
    ./vehicle_pc/hov-sysd_test.target >"$tmp/expected_tree"
  expect_same "files on disk (none for spare: enabled: false)" "$tmp/expected_tree" "$tmp/got_tree"
  expect_line "#   this computer (vehicle_pc, local): cp $out/vehicle_pc/hov-* $out/local/hov-* /etc/systemd/system/ && systemctl daemon-reload && systemctl enable --now hov-sysd_test.target" "$tmp/out"
  expect_line "#   ssh hov@192.168.10.2 (control_pc): cp $out/control_pc/hov-* /etc/systemd/system/ && systemctl daemon-reload && systemctl enable --now hov-sysd_test.target" "$tmp/out"
  [ -z "$(ls -A "$run_dir")" ] || fail "--emit-systemd started something: $(ls "$run_dir")"

  local node_opts="--scenario $fx/scenario.yaml --domain 0 --vehicle-id 1 --mode lockstep --log-level info"
  cat >"$tmp/expected_unit" <<EOF
# Written by hov_launch --emit-systemd from $fx/systemd.yaml: stack sysd_test, component vehicle on host vehicle_pc (netns hovh1, address 10.77.0.1).
[Unit]
Description=HOV stack sysd_test: vehicle on vehicle_pc
PartOf=hov-sysd_test.target
Wants=network-online.target
After=network-online.target hov-sysd_test-discovery_server_0.service
StartLimitIntervalSec=600s
StartLimitBurst=3

[Service]
Type=exec
Environment=FASTRTPS_DEFAULT_PROFILES_FILE=$fx/qos.xml
NetworkNamespacePath=/run/netns/hovh1
ExecStart=$fx/fake_node.sh $node_opts --interface 10.77.0.1 --discovery-server 10.77.0.1:11811 --name vehicle --behave service
StandardInput=null
Restart=on-failure
RestartSec=0.5s
TimeoutStopSec=7s
EOF
  expect_same "vehicle unit" "$tmp/expected_unit" "$out/vehicle_pc/hov-sysd_test-vehicle.service"
  local d="$out/vehicle_pc/hov-sysd_test-discovery_server_0.service"
  expect_line "ExecStart=$ds -i 0 -l 10.77.0.1 -p 11811" "$d"
  expect_line "Before=hov-sysd_test-vehicle.service" "$d"
  expect_line "After=network-online.target" "$d"
  expect_line "Restart=on-failure" "$d"
  expect_line "RestartSec=1s" "$d"
  expect_line "StartLimitBurst=4" "$d"
  expect_line "NetworkNamespacePath=/run/netns/hovh1" "$d"
  # ssh host: paths rewritten, no wrapper, no namespace.
  local c="$out/control_pc/hov-sysd_test-ctl.service"
  expect_line "ExecStart=/opt/remote$fx/fake_node.sh --scenario /opt/remote$fx/scenario.yaml --domain 0 --vehicle-id 1 --mode lockstep --log-level info --interface 192.168.10.2 --discovery-server 10.77.0.1:11811" "$c"
  expect_line "Environment=FASTRTPS_DEFAULT_PROFILES_FILE=/opt/remote$fx/qos.xml" "$c"
  expect_line "Restart=always" "$c"
  expect_line "After=network-online.target" "$c"
  expect_no_line_matching "NetworkNamespacePath" "$c"
  expect_no_line_matching "ssh" <(grep ExecStart "$c")
  # local host: systemd quoting (a space, % and $), restart never.
  local m="$out/local/hov-sysd_test-monitor.service"
  expect_line "ExecStart=$fx/fake_node.sh $node_opts --discovery-server 10.77.0.1:11811 \"--csv=/tmp/a b.csv\" 50%% \$\$HOME" "$m"
  expect_line "Restart=no" "$m"
  expect_no_line_matching "RestartSec" "$m"
  expect_no_line_matching "StartLimit" "$m"
  # Targets: one per computer; this computer's is the same file in each of its hosts' directories.
  expect_line "Wants=hov-sysd_test-discovery_server_0.service hov-sysd_test-vehicle.service hov-sysd_test-monitor.service" "$out/vehicle_pc/hov-sysd_test.target"
  expect_same "this computer's targets" "$out/vehicle_pc/hov-sysd_test.target" "$out/local/hov-sysd_test.target"
  expect_line "Wants=hov-sysd_test-ctl.service" "$out/control_pc/hov-sysd_test.target"
  expect_line "WantedBy=multi-user.target" "$out/control_pc/hov-sysd_test.target"
  # Without the variable: no Environment=.
  env -u FASTRTPS_DEFAULT_PROFILES_FILE PATH="$tmp/dsbin:$PATH" "$launcher" "$fx/systemd.yaml" --emit-systemd "$tmp/units2" >/dev/null 2>&1 ||
    fail "second --emit-systemd failed"
  expect_no_line_matching "Environment=" "$tmp/units2/local/hov-sysd_test-monitor.service"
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
  # --emit-systemd and --dry-run exclude each other; a stack name unfit for a unit name is an error.
  launch "$fx/systemd.yaml" --emit-systemd "$out" --dry-run
  expect_status 1
  f=$(bad unit_name 'name: "my stack"
scenario: scenario.yaml
components:
  - name: a
    program: ./fake_node.sh')
  expect_error "stack name with a space" "error: $f: name (line 1): the stack name 'my stack' cannot be part of a systemd unit name (hov-NAME-COMPONENT.service); use letters, digits, '_', '.' and '-'" "$f" --emit-systemd "$out"
}

# ctest registers one test per case name (tests/CMakeLists.txt).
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

cases="dry_run_checks argv streams ends_stack restart restart_limit restart_always failure sigterm second_signal escaped_helper bad_stack missing_program start_failure dry_run hosts_dry_run ssh_dry_run discovery_dry_run discovery_run security_dry_run multihost_errors netns_run emit_systemd"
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
