# Launcher test: the second component's program cannot be executed: the first is stopped, exit 2.
name: start_failure_test
scenario: scenario.yaml
stop_timeout: 10
components:
  - name: ctl_a
    program: ./fake_node.sh
    args: [--name, ctl_a, --behave, service]
  - name: broken
    program: ./bad_interpreter.sh
  - name: never
    program: ./fake_node.sh
    args: [--name, never, --behave, service]
