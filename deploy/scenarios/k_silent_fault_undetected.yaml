# Issue 17: the baseline of k_silent_fault_detected: the same silent fault, no detector (the
# allocator keeps weighting thrusters 1 and 2 as healthy; the adaptive dynamics controller alone
# absorbs the loss).
name: k_silent_fault_undetected
description: "scenario (a) with the paper fault silent and no fault detector: the adaptive controller alone absorbs it"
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
  - {time: 50.0, efficiency: [0.6, 0.6, 1.0, 1.0, 1.0, 1.0], reported: false}   # silent: nobody tells the allocator
observer:
  type: adaptive_pi
kinematics:
  type: qpso_mpc
  prediction_horizon: 10                     # Np (Table 1)
  control_horizon: 10                        # Nc (Table 1)
  pose_weight: [1.0, 1.0, 1.0, 1.0]          # Q on [x y z psi] error
  speed_error_weight: [10.0, 10.0, 10.0, 3.0]  # S on v - v_d (damping of the 1 s horizon)
  increment_weight: [1.0, 1.0, 1.0, 1.0]     # R on the increments
  terminal_weight: 10.0                      # rho of the softened terminal constraint (eq. 17)
  speed_min: [-1.6, -1.6, -2.0, -1.0]        # section 4.2 (m/s, rad/s)
  speed_max: [1.6, 1.6, 2.0, 1.0]
  increment_max: [0.01, 0.005, 0.01, 0.01]   # per 0.1 s: 0.1 m/s^2 surge/heave, 0.05 sway, 0.1 rad/s^2 yaw
  qpso: {population: 50, iterations: 50}     # section 4.1
dynamics:
  kd: 100.0                                  # Table 1
  lambda: 1.0
  adaptation_rate: 0.05                      # gamma_i (1/s), every parameter, normalised (docs/MODEL.md)
  model_error: exact                         # the detector's scenarios (issue 17) are measured on the true model
allocator:
  method: hybrid_qpso
metrics:
  settle_windows: [[25, 50], [75, 100], [125, 150], [175, 200]]
