# The recommended controller (issue 31; scenarios/recommended_a.yaml: scenario (a) with the
# fault-aware limits, the path governor and the per-axis anti-windup) on the distributed stack in
# lockstep: six processes plus the monitor, which prints the same metrics table as the in-process
# runner (tests/dds/stack_lockstep_test.cpp; with --scenario deploy/scenarios/recommended_mains_lost.yaml
# both main thrusters lost).
#   build/bin/hov_launch deploy/stacks/recommended_a_lockstep.yaml
name: recommended_a_lockstep
domain: 0
mode: lockstep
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
  - name: allocator
    program: hov_allocator
    config: ../config/allocator.yaml
  - name: vehicle
    program: hov_vehicle
    config: ../config/vehicle.yaml
    ends_stack: true
