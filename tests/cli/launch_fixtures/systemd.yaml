# Launcher test: --emit-systemd for a netns host with a discovery server, an ssh host (every
# absolute path under / rewritten to /opt/remote) and the local host.
name: sysd_test
scenario: scenario.yaml
stop_timeout: 7
hosts:
  vehicle_pc: {netns: hovh1, address: 10.77.0.1}
  control_pc: {ssh: hov@192.168.10.2, address: 192.168.10.2, paths: {/: /opt/remote}}
discovery:
  servers:
    - {host: vehicle_pc, port: 11811}
components:
  - name: vehicle
    host: vehicle_pc
    program: ./fake_node.sh
    args: [--name, vehicle, --behave, service]
    restart: on-failure
    restart_delay: 0.5
    max_restarts: 2
  - name: ctl
    host: control_pc
    program: ./fake_node.sh
    restart: always
  - name: monitor
    program: ./fake_node.sh
    args: ["--csv=/tmp/a b.csv", "50%", "$HOME"]
  - name: spare
    program: ./fake_node.sh
    enabled: false
