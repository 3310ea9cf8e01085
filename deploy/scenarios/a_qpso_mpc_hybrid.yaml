# Paper section 4.2/4.3, proposed method: QPSO-MPC kinematics + adaptive dynamics + hybrid
# allocation (weighted pseudo-inverse, QPSO l-infinity re-allocation when |T| > 1).
name: a_qpso_mpc_hybrid
description: "QPSO-MPC + adaptive + hybrid QPSO allocation; current [0.2 0.2 0.2] m/s; thrusters 1,2 lose 40 % at t = 50 s"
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
  type: qpso_mpc
dynamics:
  kd: 100.0
allocator:
  method: hybrid_qpso
metrics:
  settle_windows: [[25, 50], [75, 100], [125, 150], [175, 200]]
