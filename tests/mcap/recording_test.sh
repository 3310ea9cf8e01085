#!/usr/bin/env bash
# A lockstep run of scenario (a) (30 s) recorded by hov_record in the stack
# (deploy/stacks/paper_a_lockstep_recorded.yaml), then read by independent readers from the npm
# registry (tests/mcap/package.json, installed once into the build tree).
# Usage: recording_test.sh BIN_DIR REPO_ROOT NODE_DIR DOMAIN
set -euo pipefail
bin="$1"; root="$2"; node_dir="$3"; domain="$4"
command -v node >/dev/null && command -v npm >/dev/null || { echo "FAIL: node and npm are needed (tools/setup.sh installs them)"; exit 1; }
mkdir -p "$node_dir"
cp "$root/tests/mcap/package.json" "$root/tests/mcap/check_recording.mjs" "$root/tests/mcap/check_killed.mjs" "$node_dir/"
if [ ! -d "$node_dir/node_modules/@mcap/core" ]; then
  (cd "$node_dir" && npm install --no-audit --no-fund --loglevel=error)
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
steps=300
"$bin/hov_launch" "$root/deploy/stacks/paper_a_lockstep_recorded.yaml" --domain "$domain" --log-level warn \
  --arg "recorder=--output=$tmp/run.mcap" --arg "monitor=--csv=$tmp/monitor.csv" \
  --arg vehicle=--duration=30 --arg monitor=--duration=30 >"$tmp/out.txt" 2>"$tmp/err.txt" \
  || { echo "FAIL: the stack failed"; cat "$tmp/err.txt"; exit 1; }
node "$node_dir/check_recording.mjs" "$tmp/run.mcap" "$tmp/monitor.csv" "$steps"
# The recorder said "ready" without a writer of hov/diagnosis (no fault detector in this stack), so
# the vehicle did not wait out its start-up timeout for it.
if grep -q "starting anyway" "$tmp/err.txt"; then
  echo "FAIL: the vehicle started on its start-up timeout:"; grep "starting anyway" "$tmp/err.txt"; exit 1
fi
echo "ok   the vehicle started without waiting out its start-up timeout"

# SIGKILL a recorder of a real-time run after 3 s: the file is readable up to the last flush (at
# most a second lost: 10 Hz x 7 control topics, so at least 2 s of messages must be there).
"$bin/hov_launch" "$root/deploy/stacks/paper_a_realtime.yaml" --domain "$domain" --log-level warn \
  --arg vehicle=--duration=8 --arg monitor=--duration=8 >"$tmp/rt_out.txt" 2>"$tmp/rt_err.txt" &
launch_pid=$!
"$bin/hov_record" --domain "$domain" --output "$tmp/killed.mcap" >"$tmp/rec_out.txt" 2>&1 &
record_pid=$!
# Until the file the recorder is writing already reads as at least 100 messages (the reader is
# the independent one the check uses; the file only grows): on a loaded or sanitized machine the
# stack takes seconds to start and runs slower, so neither a fixed sleep (0 messages, once, under
# ASan) nor a fixed amount of data beyond the header (37 messages, under ThreadSanitizer) measured
# what the kill leaves.
for _ in $(seq 240); do
  node "$node_dir/check_killed.mjs" "$tmp/killed.mcap" 100 >/dev/null 2>&1 && break
  sleep 0.5
done
kill -KILL "$record_pid"
wait "$record_pid" || true
node "$node_dir/check_killed.mjs" "$tmp/killed.mcap" 100
wait "$launch_pid"
