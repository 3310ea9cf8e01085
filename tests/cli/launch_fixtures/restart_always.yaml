# Launcher test: restart always re-runs a component that exits 0, max_restarts times.
name: restart_always_test
scenario: scenario.yaml
components:
  - name: once
    program: ./fake_node.sh
    args: [--name, once, --behave, once]
    restart: always
    max_restarts: 2
    restart_delay: 0
