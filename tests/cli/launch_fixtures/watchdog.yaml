# Launcher test: `watchdog:`. Each watched fake falls silent on its first run (hung: frozen;
# stubborn: ignores SIGTERM and SIGABRT; never_ready: sends no READY=1 at all); the launcher
# aborts it, kills it after stop_timeout where needed, restarts it, and the second run is healthy.
# The vehicle ends the run once all three are.
name: watchdog_test
scenario: scenario.yaml
stop_timeout: 0.5
startup_timeout: 4
components:
  - name: hung
    program: ./fake_node.sh
    args: [--name, hung, --behave, watched, --then, hang]
    watchdog: 2
    restart: on-failure
    restart_delay: 0.05
  - name: stubborn
    program: ./fake_node.sh
    args: [--name, stubborn, --behave, watched, --then, stubborn]
    watchdog: 2
    restart: on-failure
    restart_delay: 0.05
  - name: never_ready
    program: ./fake_node.sh
    args: [--name, never_ready, --behave, watched, --then, never]
    watchdog: 2
    restart: on-failure
    restart_delay: 0.05
  - name: vehicle
    program: ./fake_node.sh
    args: [--name, vehicle, --behave, vehicle, --wait-for, "hung,stubborn,never_ready"]
    ends_stack: true
