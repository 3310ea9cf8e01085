# Launcher test: the vehicle ends the run; the monitor (finish: wait) finishes by itself once the
# launcher says it waits for it (run with --log-file $LAUNCH_TEST_DIR/launch.log), the others are
# stopped with SIGTERM in reverse order.
name: ends_stack_test
scenario: scenario.yaml
stop_timeout: 10
finish_timeout: 20
components:
  - name: ctl_a
    program: ./fake_node.sh
    args: [--name, ctl_a, --behave, service]
  - name: monitor
    program: ./fake_node.sh
    args: [--name, monitor, --behave, monitor]
    finish: wait
  - name: ctl_b
    program: ./fake_node.sh
    args: [--name, ctl_b, --behave, service]
  - name: vehicle
    program: ./fake_node.sh
    args: [--name, vehicle, --behave, vehicle, --wait-for, "ctl_a,monitor,ctl_b"]
    ends_stack: true
