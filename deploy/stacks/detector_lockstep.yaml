# The fault detector in the loop in lockstep (issue 17): scenario k, the paper's fault silent (nobody
# tells the allocator), found from the motion by hov_fdi; the allocator joins the diagnosis of
# state k before allocating wrench k, the in-process runner's order, so the run equals
#   build/bin/hov_scenario deploy/scenarios/k_silent_fault_detected.yaml
# bit for bit (tests/dds/stack_lockstep_test.cpp), metrics table included:
#   build/bin/hov_launch deploy/stacks/detector_lockstep.yaml
name: detector_lockstep
domain: 0
mode: lockstep
vehicle_id: 1
scenario: ../scenarios/k_silent_fault_detected.yaml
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
  - name: fdi
    program: hov_fdi
    config: ../config/fdi.yaml
    identity: detector                        # its DDS Security identity (deploy/security/policy.yaml)
  - name: vehicle
    program: hov_vehicle
    config: ../config/vehicle_detector.yaml
    ends_stack: true
