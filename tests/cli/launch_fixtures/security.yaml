# Launcher test: DDS Security (the test makes sec/identities/{vehicle,ctl_id}); the discovery
# server gets no --security.
name: security_test
scenario: scenario.yaml
security: sec
discovery:
  servers:
    - {port: 11811}
components:
  - name: vehicle
    program: ./fake_node.sh
    args: [--name, vehicle]
  - name: ctl
    program: ./fake_node.sh
    identity: ctl_id
    args: [--name, ctl]
  - name: spare
    program: ./fake_node.sh
    identity: no_such_identity   # not selected: not checked
    enabled: false
