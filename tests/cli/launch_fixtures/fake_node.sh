#!/usr/bin/env bash
# A fake component for tests/cli/launch_test.sh: it takes the arguments the launcher gives every
# component (--scenario, --config, --domain, --vehicle-id, --mode, --log-level, and on multi-host
# stacks --interface, --discovery-server, --security), then these from the stack file's `args:`:
#   --name NAME        marker files are $LAUNCH_TEST_DIR/<kind>_NAME
#   --behave KIND      what to do:
#      argv      write the whole argv, one per line, to argv_NAME, exit 0
#      lines     print 1000 numbered lines on stdout and on stderr, then a partial line on each, exit 0
#      quiet     exit 0 at once
#      service   run until SIGTERM; on SIGTERM write "TERM" to term_NAME and exit 0
#      stubborn  on SIGTERM write "TERM" to term_NAME and keep running (needs SIGKILL)
#      vehicle   wait until ready_X exists for every X of --wait-for, print a line, touch
#                done_NAME, exit --status
#      monitor   like service, but once the launcher's log file ($LAUNCH_TEST_DIR/launch.log, from
#                --log-file) has its line "launch | waiting up to ... to finish" (the run is over),
#                print a results line on stdout and exit 0
#      flaky     count runs in count_NAME; exit 1 on the first --fail-times runs, then be a service
#      fail      wait like vehicle, then print an error on stderr and exit --status
#      once      exit 0 every time, counting runs in count_NAME
#      escape    start a helper in a new session (out of the component's process group) that keeps
#                stdout and stderr open, write its pid to pid_NAME, print a line, exit 0
#      where     write the argv to argv_NAME, its network namespace (readlink /proc/self/ns/net)
#                to netns_NAME and its pid to pid_NAME, then like vehicle
#      watched   a component with a `watchdog:` (keep-alives by systemd-notify to NOTIFY_SOCKET),
#                counting runs in count_NAME. Run 1: READY=1 and 5 keep-alives 50 ms apart, touch
#                silent_NAME, then no keep-alive: --then hang (sleep on) or --then stubborn (ignore
#                SIGTERM and SIGABRT as well: only SIGKILL ends it) or --then never (no READY=1
#                at all, from the start). Later runs: touch ready_NAME and send keep-alives every
#                50 ms until SIGTERM
# Every kind except argv/lines/quiet touches ready_NAME once its SIGTERM handling is in place.
# Waits poll every 20 ms and give up after about 30 s (exit 99): a safety net, never the expected path.
set -u
dir="${LAUNCH_TEST_DIR:?LAUNCH_TEST_DIR must be set}"
all=("$0" "$@")
name=unnamed behave=quiet wait_for="" status=0 fail_times=0 then=hang
while [ $# -gt 0 ]; do
  case "$1" in
    --name) name=$2; shift 2 ;;
    --behave) behave=$2; shift 2 ;;
    --wait-for) wait_for=$2; shift 2 ;;
    --status) status=$2; shift 2 ;;
    --fail-times) fail_times=$2; shift 2 ;;
    --then) then=$2; shift 2 ;;
    --scenario | --config | --domain | --vehicle-id | --mode | --log-level) shift 2 ;;
    --interface | --discovery-server | --security) shift 2 ;;
    *) shift ;;
  esac
done

wait_files() {  # prefix, comma-separated names
  local prefix=$1 n i
  for n in ${2//,/ }; do
    for ((i = 0; i < 1500; ++i)); do
      [ -e "$dir/${prefix}_$n" ] && break
      sleep 0.02
    done
    [ -e "$dir/${prefix}_$n" ] || { echo "$name: gave up waiting for ${prefix}_$n" >&2; exit 99; }
  done
}

serve() {
  trap 'echo TERM > "$dir/term_$name"; exit 0' TERM
  touch "$dir/ready_$name"
  while :; do
    sleep 5 &
    wait $!
  done
}

case "$behave" in
  argv) printf '%s\n' "${all[@]}" > "$dir/argv_$name" ;;
  lines)
    for ((i = 1; i <= 1000; ++i)); do
      echo "out $i"
      echo "err $i" >&2
    done
    printf 'out tail'
    printf 'err tail' >&2
    ;;
  quiet) ;;
  service) serve ;;
  stubborn)
    trap 'echo TERM > "$dir/term_$name"' TERM
    touch "$dir/ready_$name"
    while :; do sleep 5; done
    ;;
  vehicle)
    touch "$dir/ready_$name"
    wait_files ready "$wait_for"
    echo "$name: final line"
    touch "$dir/done_$name"
    exit "$status"
    ;;
  monitor)
    trap 'echo TERM > "$dir/term_$name"; exit 0' TERM
    touch "$dir/ready_$name"
    over='^launch +\| waiting up to .* to finish$'
    for ((i = 0; i < 1500; ++i)); do
      grep -qE -- "$over" "$dir/launch.log" 2>/dev/null && break
      sleep 0.02
    done
    grep -qE -- "$over" "$dir/launch.log" || { echo "$name: gave up waiting for the end of the run" >&2; exit 99; }
    echo "results: rms 0.354 m"
    echo "$name: wrote the results" >&2
    ;;
  flaky)
    count=$(($(cat "$dir/count_$name" 2>/dev/null || echo 0) + 1))
    echo "$count" > "$dir/count_$name"
    if [ "$count" -le "$fail_times" ]; then
      echo "$name: failing on run $count" >&2
      exit 1
    fi
    serve
    ;;
  fail)
    touch "$dir/ready_$name"
    wait_files ready "$wait_for"
    echo "$name: giving up" >&2
    exit "$status"
    ;;
  once)
    count=$(($(cat "$dir/count_$name" 2>/dev/null || echo 0) + 1))
    echo "$count" > "$dir/count_$name"
    ;;
  where)
    printf '%s\n' "${all[@]}" > "$dir/argv_$name"
    readlink /proc/self/ns/net > "$dir/netns_$name"
    echo $$ > "$dir/pid_$name"
    touch "$dir/ready_$name"
    wait_files ready "$wait_for"
    exit "$status"
    ;;
  watched)
    count=$(($(cat "$dir/count_$name" 2>/dev/null || echo 0) + 1))
    echo "$count" > "$dir/count_$name"
    pet() { systemd-notify --no-block "$@" || echo "$name: systemd-notify failed" >&2; }
    if [ "$count" -eq 1 ]; then
      if [ "$then" != never ]; then
        for ((i = 0; i < 5; ++i)); do
          pet --ready WATCHDOG=1
          sleep 0.05
        done
      fi
      [ "$then" = stubborn ] && trap '' TERM ABRT
      touch "$dir/silent_$name"
      while :; do sleep 5; done
    fi
    trap 'echo TERM > "$dir/term_$name"; exit 0' TERM
    pet --ready WATCHDOG=1  # before ready_NAME: the launcher has READY=1 before the run can end
    touch "$dir/ready_$name"
    while :; do
      pet --ready WATCHDOG=1
      sleep 0.05 &
      wait $!
    done
    ;;
  escape)
    # The helper says when it is in its own session (before that, it is still in our group).
    setsid bash -c 'touch "$0"; exec sleep 300' "$dir/helper_$name" &
    echo $! > "$dir/pid_$name"
    wait_files helper "$name"
    echo "$name: left a helper behind"
    ;;
  *) echo "fake_node.sh: unknown --behave $behave" >&2; exit 98 ;;
esac
exit 0
