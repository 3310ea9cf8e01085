# Paper section 4.2/4.3 comparison: exact QP-MPC + adaptive + hybrid exact l-infinity allocation
name: f_qp_mpc_exact
description: "exact QP-MPC + adaptive + hybrid exact l-infinity allocation"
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
dynamics:
  kd: 100.0
allocator:
  method: hybrid_exact
metrics:
  settle_windows: [[25, 50], [75, 100], [125, 150], [175, 200]]
