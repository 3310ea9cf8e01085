name: fuzz
seeds: 2
runs:
  - {label: a, scenario: a_qpso_mpc_hybrid.yaml, set: {duration: 1}}
  - label: h
    scenario: f_qp_mpc_exact.yaml
    vary: {vehicle.thrust_disturbance: [0.05, 0.1]}
comparisons:
  - {a: a, b: h_0.05, metric: after_fault.rms_position}
figures:
  - {id: f1, kind: track3d, runs: [a], time_range: [0, 1]}
claims:
  - {claim: x, test: better, runs: [a, h_0.1], metric: m}
