# The project's recommended controller (issue 31), on the paper's scenario (a): the polygon, the
# constant current [0.2 0.2 0.2] m/s, thrusters 1 and 2 lose 40 % at t = 50 s, the default model
# error. What it changes against a_qpso_mpc_hybrid.yaml, each part switchable here:
#  - dynamics.bandwidth: Kd and Lambda per axis from a 1 rad/s, critically damped speed loop and the
#    nominal inertia with added mass (Table 1's Kd = 100 gives 0.002-0.004 rad/s: a steady offset);
#    the adaptive law frozen only on saturated axes.
#  - kinematics: the exact QP-MPC with a 0.5 s model step over 20 steps (10 s: it sees the polygon's
#    corners coming and meets them within the same increment limits), a drift estimate for
#    offset-free tracking, and speed/increment limits narrowed to the allocator's attainable wrench.
#  - path_governor: the reference re-timed and re-headed when the limits cannot carry it.
#  - allocator: exact l-infinity re-allocation, and the least weighted wrench error (not scaling)
#    for a demand beyond capacity.
name: recommended_a
description: "recommended: bandwidth-designed adaptive loop, 10 s exact QP-MPC, offset-free, fault-aware; paper (a) scenario"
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
  - {time: 50.0, efficiency: [0.6, 0.6, 1.0, 1.0, 1.0, 1.0]}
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
