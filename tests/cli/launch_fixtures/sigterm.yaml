# Launcher test: SIGTERM (or SIGINT) to the launcher stops every component; "stubborn" ignores
# SIGTERM and is killed after stop_timeout.
name: sigterm_test
scenario: scenario.yaml
stop_timeout: 1.0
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
