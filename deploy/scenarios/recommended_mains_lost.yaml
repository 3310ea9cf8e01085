# The project's recommended controller (issue 31) with both main thrusters lost: recommended_a.yaml
# (the paper's scenario (a): the polygon, the constant current [0.2 0.2 0.2] m/s, the default model
# error) with one change, the fault: thrusters 1 and 2 (the stern main thrusters, surge) fail
# completely at t = 50 s. The fault-aware limits then lose surge (kin::kMinSpeedLimit), so the path
# governor's governed heading and the MPC's lost-axis branch run. Every other key is
# recommended_a.yaml's, not yet tuned for this fault (its tracking after the fault is poor: RMS
# 2.4 m). The lockstep stack runs it bit for bit as in process (tests/dds/stack_lockstep_test.cpp).
name: recommended_mains_lost
description: "recommended: bandwidth-designed adaptive loop, 10 s exact QP-MPC, offset-free, fault-aware; paper (a) scenario with both main thrusters lost at 50 s"
duration: 200.0
control_period: 0.1
seed: 1
vehicle:
  model: ../vehicles/deep_sea_warrior.yaml
  thrusters: ../vehicles/thrusters_default.yaml
  substeps: 10
  thrust_limit: 1.0
current:
  model: constant
  velocity: [0.2, 0.2, 0.2]
reference:
  type: polygon
faults:
  - {time: 50.0, efficiency: [0.0, 0.0, 1.0, 1.0, 1.0, 1.0]}   # both main thrusters lost
observer:
  type: adaptive_pi
kinematics:
  type: qp_mpc
  prediction_step: 0.5                       # T_p (s): 5 control periods
  prediction_horizon: 20                     # Np T_p = 10 s
  control_horizon: 20
  linearise_along_prediction: true           # node i at the heading the last plan predicts for it
  # Q: position; the heading held hard (with both mains lost, turning while swaying builds a surge
  # the vehicle cannot stop: the heading must follow the governor's, not serve the position)
  pose_weight: [10.0, 10.0, 10.0, 1000.0]
  speed_error_weight: [10.0, 10.0, 10.0, 3.0]
  increment_weight: [1.0, 1.0, 1.0, 1.0]
  terminal_weight: 0.0                       # 10 s of horizon need no terminal weight (with 10 it turned 10 s early)
  # Within section 4.2's limits; yaw rate 0.05 rad/s, not 1: the heave-yaw coupling Z'_rr r^2 at the
  # 0.4 rad/s the MPC otherwise takes in a pi/2 step saturates the vertical thrusters (0.6 m of
  # depth), and a slow turn keeps the surge a lost main pair cannot stop small.
  speed_min: [-1.6, -1.6, -2.0, -0.05]
  speed_max: [1.6, 1.6, 2.0, 0.05]
  increment_max: [0.01, 0.005, 0.01, 0.01]   # per 0.1 s, as (a)
  disturbance: {enabled: true, time_constant: 5.0, max: 0.2}
  fault_aware: {enabled: true, speed_fraction: 0.6, acceleration_fraction: 0.5}
path_governor: {enabled: true, margin: 0.8, wait_distance: 2.0, position_gain: 0.2}
dynamics:
  bandwidth: [1.0, 1.0, 1.0, 1.0]            # omega_n (rad/s) per axis u v w r
  damping: 1.0
  anti_windup_per_axis: true
  adaptation_rate: 0.05
allocator:
  method: hybrid_exact
  beyond_capacity: least_error
metrics:
  # Each leg settled: from 20 s after its corner (30 s for the first, from rest) to 10 s before the
  # next, where the 10 s horizon starts to see it (the paper's windows, 25-50 s ..., include that).
  settle_windows: [[30, 45], [70, 90], [120, 140], [170, 190]]
