# Allocator node (components/allocator). The thruster layout and the allocation method come from
# the scenario file (--scenario); these are the node's own parameters.
vehicle_id: 1
status_period: 1.0       # s between ComponentStatus samples
deadline_periods: 2.5    # deadline of hov/wrench = 2.5 control periods; missed: zero thrust
lockstep_timeout: 10.0   # s lockstep with the fault detector: wait this long for the diagnosis of the wrench's state
limits:
  max_wrench: 1.0e7      # N, N m: larger demands are rejected as garbage
freshness_periods: 2        # an input must derive from a state at most 2 periods older than the newest seen
source_timeout_periods: 2.5 # a followed writer silent this long is gone: another may take over (a restart)
sequence_slack: 10          # sequences an input may run ahead of what its source's rate allows
