# The recommended controller (issue 31; scenarios/recommended_a.yaml: scenario (a) with the
# fault-aware limits, the path governor and the per-axis anti-windup) on the distributed stack in
# real time (10 Hz on the monotonic clock): the allocator and the dynamics controller are restarted
# when they fail; the monitor prints the metrics table.
#   build/bin/hov_launch deploy/stacks/recommended_a_realtime.yaml
name: recommended_a_realtime
domain: 0
mode: realtime
vehicle_id: 1
scenario: ../scenarios/recommended_a.yaml
log_level: info
components:
  - name: monitor
    program: hov_monitor
    finish: wait
  - name: observer
    program: hov_observer
    config: ../config/observer.yaml
  - name: reference
    program: hov_reference
    config: ../config/reference.yaml
  - name: kinematics
    program: hov_kinematics
    config: ../config/kinematics.yaml
  - name: dynamics
    program: hov_dynamics
    config: ../config/dynamics.yaml
    restart: on-failure
    max_restarts: 5
    restart_delay: 1.0
  - name: allocator
    program: hov_allocator
    config: ../config/allocator.yaml
    restart: on-failure
    max_restarts: 5
    restart_delay: 1.0
  - name: vehicle
    program: hov_vehicle
    config: ../config/vehicle.yaml
    ends_stack: true
