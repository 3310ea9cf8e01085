# Launcher test: a component with restart never fails: the others are stopped, exit 2.
name: failure_test
scenario: scenario.yaml
stop_timeout: 10
components:
  - name: ctl_a
    program: ./fake_node.sh
    args: [--name, ctl_a, --behave, service]
  - name: allocator
    program: ./fake_node.sh
    args: [--name, allocator, --behave, fail, --status, "3", --wait-for, "ctl_a,ctl_b"]
  - name: ctl_b
    program: ./fake_node.sh
    args: [--name, ctl_b, --behave, service]
