#!/usr/bin/env bash
# The main job: set up, build, and run the paper's main experiment (scenario (a): QPSO-MPC +
# adaptive + hybrid allocation, constant current, 40 % loss of thrusters 1 and 2 at t = 50 s) on the
# distributed stack: six processes over Fast DDS in lockstep, started by hov_launch from
# deploy/stacks/paper_a_lockstep.yaml, and the monitor, which prints the metrics table (the same
# table as the in-process runner, which HOV_IN_PROCESS=1 runs instead). The time series goes to
# build/a_qpso_mpc_hybrid.csv. Extra arguments go to hov_launch (e.g. --mode realtime, --domain 7).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${HOV_BUILD_DIR:-$root/build}"
bash "$root/tools/build.sh"
csv="$build_dir/a_qpso_mpc_hybrid.csv"
if [ "${HOV_IN_PROCESS:-0}" = 1 ]; then
  exec "$build_dir/bin/hov_scenario" "$root/deploy/scenarios/a_qpso_mpc_hybrid.yaml" --csv "$csv"
fi
"$build_dir/bin/hov_launch" "$root/deploy/stacks/paper_a_lockstep.yaml" --log-level warn --arg "monitor=--csv=$csv" "$@"
echo "time series: $csv"
