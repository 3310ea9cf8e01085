#!/usr/bin/env bash
# The main job: set up, build, and run the paper's main experiment (scenario (a): QPSO-MPC +
# adaptive + hybrid allocation, constant current, 40 % loss of thrusters 1 and 2 at t = 50 s),
# printing its metrics table. The time series goes to build/a_qpso_mpc_hybrid.csv.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${HOV_BUILD_DIR:-$root/build}"
bash "$root/tools/build.sh"
scenario="${1:-$root/deploy/scenarios/a_qpso_mpc_hybrid.yaml}"
name="$(basename "$scenario" .yaml)"
"$build_dir/bin/hov_scenario" "$scenario" --csv "$build_dir/$name.csv"
