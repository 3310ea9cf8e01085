# Scenario (a) in lockstep as paper_a_lockstep.yaml, recorded: hov_record writes every topic to
# paper_a.mcap in the current directory (or --arg recorder=--output=FILE: the last one wins), and the vehicle waits
# for the recorder to be ready before its first state.
#   build/bin/hov_launch deploy/stacks/paper_a_lockstep_recorded.yaml --arg recorder=--output=/tmp/a.mcap
name: paper_a_lockstep_recorded
domain: 0
mode: lockstep
vehicle_id: 1
scenario: ../scenarios/a_qpso_mpc_hybrid.yaml
log_level: info
components:
  - name: recorder
    program: hov_record
    args: ["-o", "paper_a.mcap"]
    finish: stop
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
    config: ../config/vehicle_recorded.yaml
    ends_stack: true
