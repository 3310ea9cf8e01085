#!/usr/bin/env bash
# A fake fast-discovery-server for tests/cli/launch_test.sh (the test puts it in $PATH under that
# name): takes -i ID -l ADDRESS -p PORT, writes its argv to $LAUNCH_TEST_DIR/argv_discovery_server_ID,
# prints a banner on stdout (as the real one does), touches ready_discovery_server_ID, then runs
# until SIGTERM (writes "TERM" to term_discovery_server_ID).
set -u
dir="${LAUNCH_TEST_DIR:?LAUNCH_TEST_DIR must be set}"
all=("$0" "$@")
id=unknown
while [ $# -gt 0 ]; do
  case "$1" in
    -i) id=$2; shift 2 ;;
    -l | -p) shift 2 ;;
    *) shift ;;
  esac
done
name="discovery_server_$id"
printf '%s\n' "${all[@]}" > "$dir/argv_$name"
echo "### fake server $id is running ###"
trap 'echo TERM > "$dir/term_$name"; exit 0' TERM
touch "$dir/ready_$name"
while :; do
  sleep 5 &
  wait $!
done
