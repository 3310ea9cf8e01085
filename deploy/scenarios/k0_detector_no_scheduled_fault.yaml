# Issue 17: scenario (a) with no scheduled fault and the fault detector (hov_fdi in a stack, or in
# process): faults come at run time, silent (hov_fault set 1,2 0.6 --silent), and only the
# detector's diagnosis tells the allocator. deploy/stacks/detector_realtime.yaml runs it.
name: k0_detector_no_scheduled_fault
description: "Scenario (a) with no scheduled fault and the fault detector: silent faults come at run time (hov_fault --silent)"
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
