# Launcher test: the argument list each component receives (fake_node.sh --behave argv).
name: argv_test
domain: 7
mode: realtime
vehicle_id: 3
scenario: scenario.yaml
log_level: debug
components:
  - name: vehicle
    program: ./fake_node.sh
    config: node.yaml
    args: [--name, vehicle, --behave, argv, "two words"]
  - name: ctl
    program: ./fake_node.sh
    args: ["--name", "ctl", "--behave", "argv"]
  - name: own
    program: hov_fake_tool          # found in the launcher's own directory before $PATH
    args: [--name, own, --behave, argv]
  - name: pathy
    program: hov_fake_path_tool     # only in $PATH
    args: [--name, pathy, --behave, argv]
  - name: spare
    program: ./fake_node.sh
    enabled: false
    args: [--name, spare, --behave, argv]
