# The NMPC baseline of i_nmpc.yaml in the time-varying current of section 2.6 (as
# g_time_varying_current.yaml for the proposed method): thrusters 1 and 2 lose 40 % at t = 50 s.
name: i_nmpc_time_varying_current
description: "NMPC (thrust constraints only) in the time-varying current of section 2.6; thrusters 1,2 lose 40 % at t = 50 s"
duration: 200.0
control_period: 0.1
seed: 1
vehicle:
  model: ../vehicles/deep_sea_warrior.yaml
  thrusters: ../vehicles/thrusters_default.yaml
  substeps: 10
  thrust_limit: 1.0
current:
  model: time_varying          # section 2.6: long-run shares 60 % < 0.2 m/s, 35 % 0.2-0.5, 5 % > 0.5
  order: 2                     # smooth second-order process with the same speed distribution
  speed_time_constant: 120.0
  mean_direction: 0.785        # rad, toward north-east like the constant case
  direction_std: 0.5
  vertical_ratio_mean: 0.5     # w / horizontal speed
  vertical_ratio_std: 0.2
reference:
  type: polygon
faults:
  - {time: 50.0, efficiency: [0.6, 0.6, 1.0, 1.0, 1.0, 1.0]}
observer:
  type: adaptive_pi
controller:
  type: nmpc
  prediction_horizon: 10            # Np, as the kinematics MPC (Table 1): 1 s at T = 0.1 s
  substeps: 1                       # RK4 substeps per period in the prediction
  pose_weight: [1.0, 1.0, 1.0, 1.0]  # Q on [x y z psi] error
  terminal_weight: 10.0             # Q_Np = (1 + rho) Q
  thrust_weight: 0.01               # rho_T on |T|^2 (normalised thrust)
  sqp_iterations: 1                 # real-time iteration
metrics:
  settle_windows: [[25, 50], [75, 100], [125, 150], [175, 200]]
