# The paper's scenario (a) in lockstep, as paper_a_lockstep.yaml, spread over three test hosts
# (network namespaces on this computer, deploy/netns/test_hosts.sh) that find each other through
# two Fast DDS discovery servers (a primary and a backup) instead of multicast. As root:
#   deploy/netns/test_hosts.sh up 3
#   build/bin/hov_launch deploy/stacks/multihost_paper_a_netns.yaml
#   deploy/netns/test_hosts.sh down
# (Not with `security`: the discovery servers run without it, see deploy/stacks/README.md.)
# (Every node's --interface allow-list keeps loopback, so a node reaches the discovery server of
# its own host.)
name: multihost_paper_a_netns
domain: 0
mode: lockstep
vehicle_id: 1
scenario: ../scenarios/a_qpso_mpc_hybrid.yaml
log_level: info
hosts:
  vehicle_pc: {netns: hovh1, address: 10.77.0.1}   # the vehicle and its observer
  control_pc: {netns: hovh2, address: 10.77.0.2}   # guidance and control
  ship_pc: {netns: hovh3, address: 10.77.0.3}      # the monitor
discovery:
  servers:
    - {host: vehicle_pc, port: 11811}   # id 0, the primary
    - {host: control_pc, port: 11811}   # id 1, the backup
components:
  - name: monitor
    host: ship_pc
    program: hov_monitor
    finish: wait
  - name: observer
    host: vehicle_pc
    program: hov_observer
    config: ../config/observer.yaml
  - name: reference
    host: control_pc
    program: hov_reference
    config: ../config/reference.yaml
  - name: kinematics
    host: control_pc
    program: hov_kinematics
    config: ../config/kinematics.yaml
  - name: dynamics
    host: control_pc
    program: hov_dynamics
    config: ../config/dynamics.yaml
  - name: allocator
    host: control_pc
    program: hov_allocator
    config: ../config/allocator.yaml
  - name: vehicle
    host: vehicle_pc
    program: hov_vehicle
    config: ../config/vehicle.yaml
    ends_stack: true
