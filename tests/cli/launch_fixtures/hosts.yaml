# Launcher test: components on hosts (--dry-run only: hovh1 and hovh2 need not exist). vehicle and
# bare run in network namespaces, ship on a named local host with an address, plain on the
# launcher's own computer.
name: hosts_test
scenario: scenario.yaml
hosts:
  vehicle_pc: {netns: hovh1, address: 10.77.0.1}
  ship_pc: {address: 127.0.0.1}
  bare_ns: {netns: hovh2}
components:
  - name: vehicle
    host: vehicle_pc
    program: ./fake_node.sh
    args: [--name, vehicle]
  - name: ship
    host: ship_pc
    program: ./fake_node.sh
    args: [--name, ship]
  - name: plain
    program: ./fake_node.sh
    args: [--name, plain]
  - name: bare
    host: bare_ns
    program: ./fake_node.sh
    args: [--name, bare]
  - name: explicit
    host: local
    program: ./fake_node.sh
    enabled: false
