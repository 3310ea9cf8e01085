# The paper's fault (section 4.2): thrusters 1 and 2 lose 40 % of their thrust at t = 50 s.
# Run on a live stack:  build/bin/hov_fault --domain 0 schedule deploy/faults/paper_fault.yaml
# Times are the vehicle's simulation time (source_time of hov/state). Actions: set (efficiency
# 0..1), fail, stuck (value -1..1), clear; `silent: true` makes the vehicle apply it unreported.
events:
  - {time: 50.0, action: set, thrusters: [1, 2], efficiency: 0.6}
