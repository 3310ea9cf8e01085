# Issue 31 (honest metrics, per-event detector figures): a told fault and a later silent one, the
# detector in the loop. Thrusters 1 and 2 lose 40 % at 50 s, told to the allocator; the bow tunnel
# thruster (5) loses half at 100 s, silent (only the detector can find it). Each event's figures are
# measured from its own time and about its own thrusters: event 2's diagnosis delay is thruster 5's,
# from 100 s (tests/unit/closed_loop_test.cpp, ClosedLoop.EachFaultEventIsMeasuredFromItsOwnTime).
# The exact MPC, the exact allocator and the true model: fast and without randomness.
name: mixed_told_silent_faults
description: "told loss of thrusters 1 and 2 at 50 s, silent loss of half of thruster 5 at 100 s, the detector in the loop"
duration: 200.0
control_period: 0.1
seed: 1
vehicle:
  model: ../../deploy/vehicles/deep_sea_warrior.yaml
  thrusters: ../../deploy/vehicles/thrusters_default.yaml
  substeps: 10
  thrust_limit: 1.0
current:
  model: constant
  velocity: [0.2, 0.2, 0.2]
reference:
  type: polygon
faults:
  - {time: 50.0, efficiency: [0.6, 0.6, 1.0, 1.0, 1.0, 1.0]}                    # told
  - {time: 100.0, efficiency: [0.6, 0.6, 1.0, 1.0, 0.5, 1.0], reported: false}  # silent: thruster 5 loses half
observer:
  type: adaptive_pi
kinematics:
  type: qp_mpc
  prediction_horizon: 10
  control_horizon: 10
  pose_weight: [1.0, 1.0, 1.0, 1.0]
  speed_error_weight: [10.0, 10.0, 10.0, 3.0]
  increment_weight: [1.0, 1.0, 1.0, 1.0]
  terminal_weight: 10.0
  speed_min: [-1.6, -1.6, -2.0, -1.0]
  speed_max: [1.6, 1.6, 2.0, 1.0]
  increment_max: [0.01, 0.005, 0.01, 0.01]
dynamics:
  kd: 100.0
  lambda: 1.0
  adaptation_rate: 0.05
  model_error: exact
allocator:
  method: hybrid_exact
metrics:
  settle_windows: [[25, 50], [75, 100], [125, 150], [175, 200]]
diagnosis:
  enabled: true
