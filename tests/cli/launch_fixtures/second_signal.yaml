# Launcher test: a second signal while stopping SIGKILLs at once (stop_timeout is long).
name: second_signal_test
scenario: scenario.yaml
stop_timeout: 60
components:
  - name: ctl_a
    program: ./fake_node.sh
    args: [--name, ctl_a, --behave, service]
  - name: ctl_b
    program: ./fake_node.sh
    args: [--name, ctl_b, --behave, service]
  - name: stubborn
    program: ./fake_node.sh
    args: [--name, stubborn, --behave, stubborn]
