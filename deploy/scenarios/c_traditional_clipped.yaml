# Paper section 4.2/4.3 comparison: traditional adaptive (Kd 25000) with the thrust clipped to [-1, 1]
name: c_traditional_clipped
description: "traditional adaptive (Kd 25000) with the thrust clipped to [-1, 1]"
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
  type: traditional
  traditional_gain: 1.0                      # k of Table 1: v_c = J^-1 (eta_d' - k eta~) - current
  speed_min: [-1.6, -1.6, -2.0, -1.0]        # only used to count violations: the law has no limits
  speed_max: [1.6, 1.6, 2.0, 1.0]
dynamics:
  kd: 25000.0                                # traditional adaptive baseline (section 4.1)
  anti_windup: false                         # the paper's baseline law has none
allocator:
  method: pseudo_inverse_truncate
metrics:
  settle_windows: [[25, 50], [75, 100], [125, 150], [175, 200]]
