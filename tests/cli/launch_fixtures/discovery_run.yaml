# Launcher test: a real run with two discovery servers on the local host (fake_discovery_server.sh
# in $PATH): they start first, the run ends when the vehicle does (the servers do not keep it
# going) and they are stopped last.
name: discovery_run_test
scenario: scenario.yaml
stop_timeout: 10
discovery:
  servers:
    - {port: 14520}
    - {host: local, port: 14521}
components:
  - name: ctl
    program: ./fake_node.sh
    args: [--name, ctl, --behave, service]
  - name: vehicle
    program: ./fake_node.sh
    args: [--name, vehicle, --behave, where, --wait-for, "discovery_server_0,discovery_server_1,ctl"]
    ends_stack: true
