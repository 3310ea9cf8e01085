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
cleanup() {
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
  expect_error "unknown key" "error: $f: domian (line 3): unknown key; known keys here: components, domain, finish_timeout, log_level, mode, name, scenario, stop_timeout, vehicle_id" "$f"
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
  expect_error "unknown component key" "error: $f: components[1].restrat (line 8): unknown key; known keys here: args, config, enabled, ends_stack, finish, max_restarts, name, program, restart, restart_delay" "$f"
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

cases="argv streams ends_stack restart restart_limit restart_always failure sigterm second_signal escaped_helper bad_stack missing_program start_failure dry_run"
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
