# Scenario (a) on the distributed stack in real time (10 Hz on the monotonic clock): the allocator
# and the dynamics controller are restarted when they fail; the monitor prints the metrics table.
#   build/bin/hov_launch deploy/stacks/paper_a_realtime.yaml
name: paper_a_realtime
domain: 0
mode: realtime
vehicle_id: 1
scenario: ../scenarios/a_qpso_mpc_hybrid.yaml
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
