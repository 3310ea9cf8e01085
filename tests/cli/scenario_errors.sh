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

echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
