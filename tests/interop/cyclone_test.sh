#!/usr/bin/env bash
# Interoperability with Cyclone DDS 0.10 (issue 13): the Fast DDS vehicle simulator (hov_vehicle,
# real time) and a Cyclone participant built from the same idl/hov_msgs.idl (hov_cyclone_peer).
#   Fast DDS -> Cyclone: the vehicle waits for one hov/state reader, the Cyclone one, before its
#     first state (discovery and matching work both ways); the peer decodes every state: vehicle
#     1, consecutive sequences, source_time = 0.1 s x sequence, 6 thrusters.
#   Cyclone -> Fast DDS: the peer writes a thruster-3 efficiency of 0.25 on hov/thruster_health;
#     the vehicle validates and applies it: its log says so and its states carry 0.25.
# Usage: cyclone_test.sh BIN_DIR SOURCE_DIR DOMAIN
set -euo pipefail
bin=$1
src=$2
domain=$3
dir=$(mktemp -d)
vehicle_pid=""
cleanup() {
  if [ -n "$vehicle_pid" ]; then kill "$vehicle_pid" 2>/dev/null || true; wait "$vehicle_pid" 2>/dev/null || true; fi
  rm -rf "$dir"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  echo "--- vehicle log"; cat "$dir/vehicle.err" || true
  echo "--- peer"; head -5 "$dir/peer.out" || true; cat "$dir/peer.err" || true
  exit 1
}

# The vehicle's own config, except what it waits for: one hov/state reader (the Cyclone peer's)
# and no component.
sed -e 's/^startup_readers:.*/startup_readers: 1/' -e 's/^startup_components:.*/startup_components: []/' \
  "$src/deploy/config/vehicle.yaml" > "$dir/vehicle.yaml"
grep -q '^startup_readers: 1' "$dir/vehicle.yaml" || fail "could not derive the vehicle config"

"$bin/hov_vehicle" --scenario "$src/deploy/scenarios/a_qpso_mpc_hybrid.yaml" --config "$dir/vehicle.yaml" \
  --domain "$domain" --vehicle-id 1 --mode realtime --duration 60 --log-level info \
  > "$dir/vehicle.out" 2> "$dir/vehicle.err" &
vehicle_pid=$!

# 8 s of states; thruster 3 (index 2) at 0.25.
"$bin/hov_cyclone_peer" "$domain" 8 2 0.25 > "$dir/peer.out" 2> "$dir/peer.err" || fail "the Cyclone peer read no state (exit $?)"
kill "$vehicle_pid"
wait "$vehicle_pid" || true
vehicle_pid=""

states=$(grep -c '^state ' "$dir/peer.out" || true)
[ "$states" -ge 30 ] || fail "only $states states read by Cyclone in 8 s at 10 Hz"
grep -q "starting anyway" "$dir/vehicle.err" &&
  fail "the vehicle did not see the Cyclone reader (it started without it)"
# Every state decoded: consecutive sequences, source_time = 0.1 s x sequence, 6 thrusters.
awk 'BEGIN { bad = 0 }
     { if (NR > 1 && $2 != last + 1) { print "sequence " $2 " after " last; bad = 1 }
       if (($3 - 0.1 * $2) > 1e-6 || (0.1 * $2 - $3) > 1e-6) { print "state " $2 ": source_time " $3; bad = 1 }
       if ($4 != 6) { print "state " $2 ": " $4 " thrusters"; bad = 1 }
       last = $2 }
     END { exit bad }' "$dir/peer.out" > "$dir/decode.txt" || fail "states decoded wrong: $(head -3 "$dir/decode.txt")"
# The fault from Cyclone reached the vehicle and is in its states.
grep -q "thruster 3: efficiency 0.25" "$dir/vehicle.err" || fail "the vehicle did not apply the Cyclone peer's fault"
last_efficiency=$(tail -1 "$dir/peer.out" | awk '{ print $5 }')
[ "$last_efficiency" = "0.250000" ] || fail "the last state's thruster-3 efficiency is $last_efficiency, not 0.25"
echo "cyclone_interop: $states states read by Cyclone DDS, thruster-3 fault from Cyclone applied by the vehicle"
