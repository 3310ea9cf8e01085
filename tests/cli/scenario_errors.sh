#!/usr/bin/env bash
# The scenario runner rejects bad scenario files with one clear error naming the file and key, and
# a non-zero exit. Usage: scenario_errors.sh PATH_TO_hov_scenario REPO_ROOT
set -u
runner="$1"
root="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
failures=0
passed=0
base="$root/deploy/scenarios/a_qpso_mpc_hybrid.yaml"

expect_error() {  # name, file, pattern...
  local name="$1" file="$2"
  shift 2
  local out status
  out="$("$runner" "$file" --no-progress 2>&1)"
  status=$?
  if [ "$status" -ne 1 ]; then
    echo "FAIL $name: exit status $status, expected 1"; echo "$out"; failures=$((failures + 1)); return
  fi
  for pattern in "$@"; do
    if ! grep -qF -- "$pattern" <<<"$out"; then
      echo "FAIL $name: message lacks '$pattern':"; echo "$out"; failures=$((failures + 1)); return
    fi
  done
  if [ "$(grep -c '^error:' <<<"$out")" -ne 1 ]; then
    echo "FAIL $name: expected exactly one error line"; echo "$out"; failures=$((failures + 1)); return
  fi
  echo "ok   $name: $out"
  passed=$((passed + 1))
}

variant() {  # name, sed expression -> path of a copy of scenario (a) next to the deploy files
  local f="$root/deploy/scenarios/.test_$$_$1.yaml"
  sed -e "$2" "$base" > "$f"
  echo "$f"
}

f=$(variant unknown_key 's/^duration: 200.0/duraton: 200.0/'); expect_error "unknown top-level key" "$f" "$f" "duraton" "unknown key"; rm -f "$f"
f=$(variant wrong_type 's/^duration: 200.0/duration: long/'); expect_error "wrong type" "$f" "$f: duration" "expected a number"; rm -f "$f"
f=$(variant out_of_range 's/^  kd: 100.0/  kd: -3/'); expect_error "out of range" "$f" "$f: dynamics.kd" "out of range"; rm -f "$f"
f=$(variant bad_choice 's/^  method: hybrid_qpso/  method: magic/'); expect_error "unknown allocator" "$f" "allocator.method" "magic" "expected one of"; rm -f "$f"
f=$(variant nested_key 's/^  type: adaptive_pi/  type: adaptive_pi\n  gain: 3/'); expect_error "unknown nested key" "$f" "observer.gain" "unknown key"; rm -f "$f"
f=$(variant fault_size 's/efficiency: \[0.6, 0.6, 1.0, 1.0, 1.0, 1.0\]/efficiency: [0.6, 0.6]/'); expect_error "fault vector size" "$f" "faults[0].efficiency" "expected 6 numbers"; rm -f "$f"
f=$(variant fault_range 's/efficiency: \[0.6, 0.6,/efficiency: [1.6, 0.6,/'); expect_error "fault value range" "$f" "faults[0].efficiency" "[0, 1]"; rm -f "$f"
f=$(variant missing_model 's|model: ../vehicles/deep_sea_warrior.yaml|model: ../vehicles/nope.yaml|'); expect_error "missing vehicle file" "$f" "nope.yaml" "no such file"; rm -f "$f"
f=$(variant empty_value 's/^  kd: 100.0.*/  kd:/'); expect_error "empty value" "$f" "dynamics.kd" "empty value"; rm -f "$f"
f=$(variant matrix_thrusters 's|thrusters_default.yaml|thrusters_paper_bbar.yaml|'); expect_error "6-DOF matrix as vehicle thrusters" "$f" "vehicle.thrusters" "dofs X Y Z N"; rm -f "$f"
f=$(variant short_duration 's/^duration: 200.0/duration: 0.05/'); expect_error "duration too short" "$f" "duration" "out of range"; rm -f "$f"
f=$(variant scalar_windows 's/^  settle_windows: .*/  settle_windows: 5/'); expect_error "scalar settle windows" "$f" "metrics.settle_windows" "expected a list"; rm -f "$f"
f=$(variant duplicate_key 's/^seed: 1/seed: 1\nseed: 2/'); expect_error "duplicate key" "$f" "seed" "duplicate key"; rm -f "$f"
expect_error "missing scenario file" "$tmp/absent.yaml" "$tmp/absent.yaml" "no such file"
printf 'name: [unclosed\n' > "$tmp/syntax.yaml"; expect_error "YAML syntax" "$tmp/syntax.yaml" "$tmp/syntax.yaml" "YAML syntax error"

# ---- issue 13: nonsense that ran to exit 0 with NaN results, now refused at configure -----------
vehicles="$root/deploy/vehicles"
vehicle_variant() {  # name, sed expression -> a copy of the vehicle model next to it
  local v="$vehicles/.test_$$_$1.yaml"
  sed -e "$2" "$vehicles/deep_sea_warrior.yaml" > "$v"
  echo "$v"
}
with_vehicle() {  # name, vehicle file -> scenario (a) using it
  variant "$1" "s|model: ../vehicles/deep_sea_warrior.yaml|model: ../vehicles/$(basename "$2")|"
}
f=$(variant helix_slow 's/^  type: polygon/  type: helix\n  radius: 5\n  angular_rate: 1e-100/'); expect_error "helix slower than a straight line" "$f" "reference.angular_rate" "at least"; rm -f "$f"
f=$(variant helix_fast 's/^  type: polygon/  type: helix\n  radius: 100\n  angular_rate: 0.5/'); expect_error "helix faster than a vehicle" "$f" "reference.angular_rate" "faster than"; rm -f "$f"
v=$(vehicle_variant damping 's/^  X_uu: -31.17 /  X_uu: -1e12 /'); f=$(with_vehicle damping "$v"); expect_error "damping 1e12" "$f" "$(basename "$v"): damping.X_uu" "out of range"; rm -f "$f" "$v"
v=$(vehicle_variant added 's/^  Z_wdot: -116.125/  Z_wdot: -1e100/'); f=$(with_vehicle added "$v"); expect_error "added mass 1e100" "$f" "$(basename "$v"): added_mass.Z_wdot" "out of range"; rm -f "$f" "$v"
f=$(variant initial_speed 's/^  substeps: 10/  substeps: 10\n  initial_speed_through_water: [1000, 0, 0, 0]/'); expect_error "initial speed 1e3" "$f" "vehicle.initial_speed_through_water[0]" "out of range"; rm -f "$f"
f=$(variant initial_yaw_rate 's/^  substeps: 10/  substeps: 10\n  initial_speed_through_water: [0, 0, 0, 2.5]/'); expect_error "initial yaw rate" "$f" "vehicle.initial_speed_through_water" "yaw rate"; rm -f "$f"
f=$(variant current_huge 's/^  velocity: \[0.2, 0.2, 0.2\]/  velocity: [1e300, 0.2, 0.2]/'); expect_error "current 1e300" "$f" "current.velocity[0]" "out of range"; rm -f "$f"
f=$(variant origin_huge 's/^  type: polygon/  type: polygon\n  origin: [1e308, 0, 0]/'); expect_error "polygon origin 1e308" "$f" "reference.origin[0]" "out of range"; rm -f "$f"
f=$(variant weight_huge 's/^  pose_weight: \[1.0,/  pose_weight: [1e308,/'); expect_error "MPC weight 1e308" "$f" "kinematics.pose_weight[0]" "out of range"; rm -f "$f"
f=$(variant substep_long 's/^control_period: 0.1/control_period: 10/; s/^  substeps: 10/  substeps: 1/; s/^duration: 200.0/duration: 2000.0/'); expect_error "RK4 substep of 10 s" "$f" "vehicle.substeps" "per RK4 substep"; rm -f "$f"
f=$(variant observer_gain 's/^  type: adaptive_pi/  type: adaptive_pi\n  fast_pole: 1e200/'); expect_error "observer gain 1e200" "$f" "observer.fast_pole" "out of range"; rm -f "$f"
f=$(variant step_overflow 's/^control_period: 0.1/control_period: 0.0001/; s/^duration: 200.0/duration: 300000/'); expect_error "step count overflow" "$f" "duration" "steps: at most"; rm -f "$f"
for body in "" "# only a comment" "~" "[1, 2]"; do
  v="$vehicles/.test_$$_empty.yaml"; printf '%s\n' "$body" > "$v"; f=$(with_vehicle empty "$v")
  expect_error "vehicle file '$body'" "$f" "$(basename "$v")" "expected a mapping"; rm -f "$f" "$v"
done
t="$vehicles/.test_$$_tied.yaml"
cat > "$t" <<'YAML'
name: yaw_tied_to_sway
dofs: X Y Z N
thrusters:
  - {name: main_a,   position: [-4.0, 0.0, 0.0], direction: [1, 0, 0], max_thrust: 6000.0}
  - {name: main_b,   position: [-4.0, 0.0, 0.5], direction: [1, 0, 0], max_thrust: 6000.0}
  - {name: vert_a,   position: [ 2.5, 0.0, 0.0], direction: [0, 0, 1], max_thrust: 8000.0}
  - {name: vert_b,   position: [-2.5, 0.0, 0.0], direction: [0, 0, 1], max_thrust: 8000.0}
  - {name: tunnel_a, position: [ 3.5, 0.0, 0.0], direction: [0, 1, 0], max_thrust: 10000.0}
  - {name: tunnel_b, position: [ 3.5, 0.0, 0.5], direction: [0, 1, 0], max_thrust: 10000.0}
YAML
f=$(variant tied "s|thrusters: ../vehicles/thrusters_default.yaml|thrusters: ../vehicles/$(basename "$t")|"); expect_error "rank-deficient thrusters" "$f" "vehicle.thrusters" "rank deficient"; rm -f "$f" "$t"
f=$(variant second_document 's/^seed: 1/seed: 1\n---\nname: other/'); expect_error "second YAML document" "$f" "$f" "second YAML document"; rm -f "$f"
f=$(variant list_key 's/^seed: 1/seed: 1\n? [a, b]\n: 1/'); expect_error "non-scalar key" "$f" "$f" "plain name"; rm -f "$f"
f=$(variant non_utf8 "s/^duration: 200.0/duration: $(printf '\xff\xfe')/"); expect_error "non-UTF-8 value" "$f" "$f: duration" '\xff\xfe'; rm -f "$f"
python3 -c "print('name: ' + '[' * 1000 + ']' * 1000)" > "$tmp/deep.yaml"; expect_error "1000 levels of nesting" "$tmp/deep.yaml" "$tmp/deep.yaml: line 1: nesting deeper than"
mkdir "$tmp/dir.yaml"; expect_error "a directory" "$tmp/dir.yaml" "$tmp/dir.yaml" "is a directory"
mkfifo "$tmp/fifo.yaml"; expect_error "a FIFO" "$tmp/fifo.yaml" "$tmp/fifo.yaml" "not a regular file"
expect_error "/dev/null" /dev/null /dev/null "not a regular file"
ln -s "$tmp/loop.yaml" "$tmp/loop.yaml"; expect_error "a symbolic link loop" "$tmp/loop.yaml" "$tmp/loop.yaml" "loop of symbolic links"

echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
