# The fault detector in the loop (issue 17), real time (10 Hz): scenario (a) with no scheduled fault
# and the detector's parameters; a silent fault injected at run time is found from the motion by
# hov_fdi and handled by the allocator (the vehicle tells nobody):
#   build/bin/hov_launch deploy/stacks/detector_realtime.yaml &
#   build/bin/hov_fault set 1,2 0.6 --silent      # then: build/bin/hov_fault list
name: detector_realtime
domain: 0
mode: realtime
vehicle_id: 1
scenario: ../scenarios/k0_detector_no_scheduled_fault.yaml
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
  - name: fdi
    program: hov_fdi
    config: ../config/fdi.yaml
    identity: detector                        # its DDS Security identity (deploy/security/policy.yaml)
    restart: on-failure
    max_restarts: 5
    restart_delay: 1.0
  - name: vehicle
    program: hov_vehicle
    config: ../config/vehicle_detector.yaml
    ends_stack: true
