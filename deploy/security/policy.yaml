# Who may publish what, under DDS Security (read by hov_pki_policy for hov_pki; see README.md here).
# One key per identity: `name: [topic, ...]` (or `name: {publish: [topic, ...]}`); the topics are
# checked against the project's topic table (common/middleware/topics.hpp).
# Each identity gets its own certificate and signed permissions (build/bin/hov_pki init DIR).
# Every identity may also publish hov/component_status and subscribe to every hov/* topic;
# whatever is not listed here is denied.

vehicle: [hov/state, hov/thruster_health]   # the simulator publishes the states; it also reports its simulated faults: in simulation it plays the fault detector
reference: [hov/reference]                   # the reference generator's previews
observer: [hov/current_estimate]             # the current observer's estimate
kinematics: [hov/speed_command]              # the MPC kinematics controller's velocity command
dynamics: [hov/wrench]                       # the adaptive dynamics controller's wrench demand
allocator: [hov/thruster_command, hov/allocation_status]   # thrust allocation: commands to the vehicle, its status (saturation, handled fault state)
monitor: []                                  # hov_monitor only reads (and reports its own status)
recorder: []                                 # hov_record only reads
fault_tool: [hov/thruster_health]            # hov_fault injects thruster faults at run time
detector: [hov/thruster_health, hov/diagnosis]   # hov_fdi, the fault detector: its diagnosis each period, and the faults it finds as health (the stacks run it as component fdi, identity detector)
topic_tool: []                               # hov_topic (list, echo, hz) only reads
player: {publish: [hov/state, hov/reference, hov/current_estimate, hov/speed_command, hov/wrench], domains: replay}   # hov_bag play re-publishes recorded topics: only on the replay domains (hov_pki init --replay-domains), never on a live stack's
