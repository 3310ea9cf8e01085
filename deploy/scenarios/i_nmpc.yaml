# Paper section 4.2 (Fig. 13), the NMPC baseline: a nonlinear MPC of the full 4-DOF dynamics whose
# decisions are the thrusts, |T_i| <= 1 its only constraint (no speed, no increment limits), on the
# proposed method's scenario (a): constant current [0.2 0.2 0.2] m/s, thrusters 1 and 2 lose 40 %
# at t = 50 s (reported: the NMPC's model weighs them). Compare with a_qpso_mpc_hybrid.yaml.
name: i_nmpc
description: "NMPC (thrust constraints only); current [0.2 0.2 0.2] m/s; thrusters 1,2 lose 40 % at t = 50 s"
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
