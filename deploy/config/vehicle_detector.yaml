# Vehicle simulator node (components/vehicle) in a stack with the fault detector (hov_fdi): one more
# hov/state reader to wait for before the first state; otherwise as vehicle.yaml.
vehicle_id: 1
status_period: 1.0       # s between ComponentStatus samples
deadline_periods: 2.5    # real time: no valid thruster command for 2.5 periods -> zero thrust
lockstep_timeout: 10.0   # s lockstep: no command for the state -> missed deadline, zero thrust for the step
lockstep_retry: 0.5      # s lockstep: re-publish the state when its command has not come back
startup_timeout: 10.0    # s to wait for the stack before the first state
startup_readers: 6       # hov/state readers to wait for: observer, reference, kinematics, dynamics, fdi, monitor
startup_components: [monitor]   # ComponentStatus "ready" (all readers matched) before step 0
freshness_periods: 2        # an input must derive from a state at most 2 periods older than the newest seen
source_timeout_periods: 2.5 # a followed writer silent this long is gone: another may take over (a restart)
sequence_slack: 10          # sequences an input may run ahead of what its source's rate allows
