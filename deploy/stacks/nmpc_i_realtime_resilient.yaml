# The NMPC baseline (scenario i_nmpc) in real time (10 Hz), every stage restarted when it fails and
# every topic recorded: the stack of the NMPC's safety test (tests/dds/stack_safety_test.cpp).
#   build/bin/hov_launch deploy/stacks/nmpc_i_realtime_resilient.yaml --arg recorder=--output=/tmp/run.mcap
name: nmpc_i_realtime_resilient
domain: 0
mode: realtime
vehicle_id: 1
scenario: ../scenarios/i_nmpc.yaml
log_level: info
# A stage or the vehicle that sends no keep-alive for 5 s (frozen: SIGSTOP, or stuck in the
# middleware) is aborted and restarted; 5 s lets the tests' 1-3 s freezes pass.
components:
  - name: recorder
    program: hov_record
    args: ["-o", "nmpc_i_realtime.mcap"]
    finish: stop
    restart: on-failure
    max_restarts: 1000
    restart_delay: 0.5
  - name: monitor
    program: hov_monitor
    finish: wait
  - name: observer
    program: hov_observer
    config: ../config/observer.yaml
    restart: on-failure
    max_restarts: 1000
    restart_delay: 0.5
    watchdog: 5
  - name: reference
    program: hov_reference
    config: ../config/reference.yaml
    restart: on-failure
    max_restarts: 1000
    restart_delay: 0.5
    watchdog: 5
  - name: nmpc
    program: hov_nmpc
    config: ../config/nmpc.yaml
    restart: on-failure
    max_restarts: 1000
    restart_delay: 0.5
    watchdog: 5
  - name: vehicle
    program: hov_vehicle
    config: ../config/vehicle_nmpc_recorded.yaml
    ends_stack: true
    restart: on-failure
    max_restarts: 1000
    restart_delay: 0.5
    watchdog: 5
