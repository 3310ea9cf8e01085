# Scenario (a) in lockstep as paper_a_lockstep.yaml, with DDS Security: every component
# authenticates with its own identity (PKI-DH), all traffic is encrypted (AES-GCM), and access
# control lets each identity publish only its own topics (deploy/security/policy.yaml). Make the
# deployment's PKI once (it is not in git: private keys), then run:
#   build/bin/hov_pki init deploy/security/local
#   build/bin/hov_launch deploy/stacks/paper_a_lockstep_secure.yaml
# The one setting that switches security on is `security:` (or hov_launch --security DIR).
name: paper_a_lockstep_secure
domain: 0
mode: lockstep
vehicle_id: 1
scenario: ../scenarios/a_qpso_mpc_hybrid.yaml
log_level: info
security: ../security/local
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
