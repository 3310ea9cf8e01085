# Allocator node (components/allocator). Paths are relative to this file.
vehicle_id: 1
thrusters: ../vehicles/thrusters_default.yaml
allocator:
  method: hybrid_qpso
input_timeout: 0.25      # s without a wrench: missed deadline, zero thrust (= the deadline of hov/wrench)
status_period: 1.0       # s between ComponentStatus samples
control_period: 0.1      # s: a step longer than this counts as an overrun
max_wrench: 1.0e7        # N, N m: larger demands are rejected as garbage
