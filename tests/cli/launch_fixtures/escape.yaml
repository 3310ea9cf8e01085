# Launcher test: a component leaves a helper in another session that holds its output open: the
# launcher stops waiting for the output after its grace period and kills the helper at the end.
name: escape_test
scenario: scenario.yaml
components:
  - name: esc
    program: ./fake_node.sh
    args: [--name, esc, --behave, escape]
