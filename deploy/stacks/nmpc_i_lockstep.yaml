# The paper's NMPC baseline, scenario i_nmpc, on the distributed stack in lockstep: the NMPC
# (hov_nmpc) takes the place of the kinematics controller, the dynamics controller and the
# allocator; the monitor prints the same metrics table as the in-process runner.
#   build/bin/hov_launch deploy/stacks/nmpc_i_lockstep.yaml
name: nmpc_i_lockstep
domain: 0
mode: lockstep
vehicle_id: 1
scenario: ../scenarios/i_nmpc.yaml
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
  - name: nmpc
    program: hov_nmpc
    config: ../config/nmpc.yaml
  - name: vehicle
    program: hov_vehicle
    config: ../config/vehicle_nmpc.yaml
    ends_stack: true
