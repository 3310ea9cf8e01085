# Launcher test: two discovery servers on two hosts (--dry-run: the namespaces need not exist).
name: discovery_test
scenario: scenario.yaml
hosts:
  vehicle_pc: {netns: hovh1, address: 10.77.0.1}
  control_pc: {netns: hovh2, address: 10.77.0.2}
discovery:
  servers:
    - {host: vehicle_pc, port: 11811}
    - {host: control_pc, port: 11812, restart: always, restart_delay: 0.5, max_restarts: 5}
components:
  - name: vehicle
    host: vehicle_pc
    program: ./fake_node.sh
    args: [--name, vehicle]
  - name: ctl
    host: control_pc
    program: ./fake_node.sh
    args: [--name, ctl]
  - name: monitor
    program: ./fake_node.sh
    args: [--name, monitor]
