# A real two-computer installation (docs/DEPLOYMENT.md): the inner loop and the vehicle interface
# on vehicle-pc, guidance and the monitor on control-pc, where the launcher runs; secured with the
# deployment's PKI (hov_pki init, identities copied to both computers). Check with --dry-run:
#   build/bin/hov_launch deploy/stacks/site_two_computers.yaml --dry-run
name: site_two_computers
mode: realtime
vehicle_id: 1
scenario: ../scenarios/a_qpso_mpc_hybrid.yaml
security: ../security/local          # the one setting that switches security on
hosts:
  vehicle_pc: {ssh: hov@192.168.10.1, address: 192.168.10.1}
  control_pc: {address: 192.168.10.2}   # this computer
# discovery:                           # instead of multicast (then without security)
#   servers:
#     - {host: vehicle_pc, port: 11811}
#     - {host: control_pc, port: 11811}
components:
  - {name: monitor,    program: hov_monitor,    host: control_pc, finish: wait}
  - {name: reference,  program: hov_reference,  host: control_pc, config: ../config/reference.yaml}
  - {name: kinematics, program: hov_kinematics, host: control_pc, config: ../config/kinematics.yaml}
  - {name: observer,   program: hov_observer,   host: vehicle_pc, config: ../config/observer.yaml}
  - {name: dynamics,   program: hov_dynamics,   host: vehicle_pc, config: ../config/dynamics.yaml, restart: on-failure}
  - {name: allocator,  program: hov_allocator,  host: vehicle_pc, config: ../config/allocator.yaml, restart: on-failure}
  - {name: vehicle,    program: hov_vehicle,    host: vehicle_pc, config: ../config/vehicle.yaml, ends_stack: true}
