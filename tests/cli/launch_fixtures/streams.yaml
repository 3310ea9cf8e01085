# Launcher test: stdout passes through unchanged, stderr is prefixed, nothing is lost.
name: streams_test
scenario: scenario.yaml
components:
  - name: lines
    program: ./fake_node.sh
    args: [--name, lines, --behave, lines]
  - name: longer_name
    program: ./fake_node.sh
    args: [--name, longer_name, --behave, quiet]
