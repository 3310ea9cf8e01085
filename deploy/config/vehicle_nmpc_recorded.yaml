# Vehicle simulator node for the recorded NMPC stack (deploy/stacks/nmpc_i_realtime_resilient.yaml):
# as vehicle_recorded.yaml, with the NMPC in the place of kinematics and dynamics (five hov/state readers).
vehicle_id: 1
status_period: 1.0
deadline_periods: 2.5
lockstep_timeout: 10.0
lockstep_retry: 0.5
startup_timeout: 20.0
startup_readers: 5       # observer, reference, nmpc, monitor, recorder
startup_components: [monitor, recorder]
freshness_periods: 2        # an input must derive from a state at most 2 periods older than the newest seen
source_timeout_periods: 2.5 # a followed writer silent this long is gone: another may take over (a restart)
sequence_slack: 10          # sequences an input may run ahead of what its source's rate allows
