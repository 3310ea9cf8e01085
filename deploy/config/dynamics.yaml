# dynamics node (components/dynamics). Its algorithm's parameters come from the scenario file (--scenario).
vehicle_id: 1
status_period: 1.0       # s between ComponentStatus samples
deadline_periods: 2.5    # deadline of the control topics, in control periods
lockstep_timeout: 10.0   # s lockstep: wait for the other inputs of the step
join_periods: 0.5        # real time: wait up to 0.5 periods for the other inputs of the step
freshness_periods: 2        # an input must derive from a state at most 2 periods older than the newest seen
source_timeout_periods: 2.5 # a followed writer silent this long is gone: another may take over (a restart)
sequence_slack: 10          # sequences an input may run ahead of what its source's rate allows
# limits:                   # garbage bounds of the inputs (defaults shown; common/middleware/validation.hpp)
#   max_speed: 50.0          # m/s, rad/s: speed commands and speeds
#   max_acceleration: 1.0e3  # m/s^2, rad/s^2: a speed command's derivative v_c'
