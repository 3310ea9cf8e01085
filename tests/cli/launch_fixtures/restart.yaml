# Launcher test: flaky fails twice, is restarted, then runs until the vehicle ends the stack.
name: restart_test
scenario: scenario.yaml
stop_timeout: 10
components:
  - name: flaky
    program: ./fake_node.sh
    args: [--name, flaky, --behave, flaky, --fail-times, "2"]
    restart: on-failure
    restart_delay: 0.05
  - name: vehicle
    program: ./fake_node.sh
    args: [--name, vehicle, --behave, vehicle, --wait-for, flaky]
    ends_stack: true
