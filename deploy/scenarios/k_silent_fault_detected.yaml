# Issue 17: scenario (a) with the paper's fault (thrusters 1 and 2 lose 40 % at 50 s) silent, so
# that nothing tells the allocator; the fault detector in the loop diagnoses it from the motion and
# its diagnosis is what the allocator handles. Compare k_silent_fault_undetected (no detector) and
# a_qpso_mpc_hybrid (the fault told: the oracle). In process (hov_scenario, hov_batch) or with the
# detector stage hov_fdi on the stack; over 30 seeds: deploy/study/diagnosis.yaml.
name: k_silent_fault_detected
description: "scenario (a) with the paper fault silent (nobody tells the allocator) and the fault detector in the loop"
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
diagnosis:                                   # the fault detector (common/fdi/thruster_diagnosis.hpp)
  enabled: true
  forgetting: 0.99                           # memory 1 / (1 - lambda) = 100 periods (10 s)
  min_loss: 0.15                             # smallest loss 1 - e diagnosed
  max_std: 0.1                               # above this standard error: unknown
  false_alarms_per_hour: 0.01                # whole vehicle: the alarm threshold (z = 4.43)
  confirm_time: 1.0                          # s a suspicion or a recovery must last
  report_step: 0.02                          # a diagnosed efficiency is re-reported when it moves this much
  thrust_noise: 0.1                          # relative disturbance of each thruster's force
  model_uncertainty: 0.05                    # relative error of the nominal inertia and damping
