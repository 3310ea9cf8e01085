# Scenario (a) in real time (10 Hz) with every stage restarted when it fails (the vehicle included)
# and every topic recorded: the stack of the safety and chaos tests (tests/dds/stack_safety_test.cpp,
# tests/dds/stack_chaos_test.cpp). A restarted recorder writes a new file (never overwrites).
#   build/bin/hov_launch deploy/stacks/paper_a_realtime_resilient.yaml --arg recorder=--output=/tmp/run.mcap
name: paper_a_realtime_resilient
domain: 0
mode: realtime
vehicle_id: 1
scenario: ../scenarios/a_qpso_mpc_hybrid.yaml
log_level: info
# A stage or the vehicle that sends no keep-alive for 5 s (frozen: SIGSTOP, or stuck in the
# middleware) is aborted and restarted; 5 s lets the tests' 1-3 s freezes pass.
components:
  - name: recorder
    program: hov_record
    args: ["-o", "paper_a_realtime.mcap"]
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
  - name: kinematics
    program: hov_kinematics
    config: ../config/kinematics.yaml
    restart: on-failure
    max_restarts: 1000
    restart_delay: 0.5
    watchdog: 5
  - name: dynamics
    program: hov_dynamics
    config: ../config/dynamics.yaml
    restart: on-failure
    max_restarts: 1000
    restart_delay: 0.5
    watchdog: 5
  - name: allocator
    program: hov_allocator
    config: ../config/allocator.yaml
    restart: on-failure
    max_restarts: 1000
    restart_delay: 0.5
    watchdog: 5
  - name: vehicle
    program: hov_vehicle
    config: ../config/vehicle_recorded.yaml
    ends_stack: true
    restart: on-failure
    max_restarts: 1000
    restart_delay: 0.5
    watchdog: 5
