# The recommended controller (issue 31) against the paper's method (a) and its NMPC baseline (i):
# 30 paired seeds, the controllers' default model error drawn per seed, the paper's polygon; the
# paper's fault in the constant and the time-varying current, each single thruster lost, both main
# thrusters lost, and the paper's fault silent (found by the fault detector). Run with
#   build/bin/hov_batch deploy/study/recommended.yaml -o build/recommended_study
#   build/bin/hov_report build/recommended_study   # figures, claims, index.html
# docs/RESULTS.md, "Beyond the paper", gives the figures of the last run.
name: recommended
seeds: 30
runs:
  # The paper's scenario (a): constant current [0.2 0.2 0.2] m/s, thrusters 1 and 2 at 60 % from 50 s.
  - {label: a, scenario: ../scenarios/a_qpso_mpc_hybrid.yaml}
  - {label: i, scenario: ../scenarios/i_nmpc.yaml}
  - {label: rec, scenario: ../scenarios/recommended_a.yaml}
  # The same in the time-varying current (section 2.6; scenario g).
  - {label: a_tv, scenario: ../scenarios/g_time_varying_current.yaml}
  - {label: i_tv, scenario: ../scenarios/i_nmpc_time_varying_current.yaml}
  - {label: rec_tv, scenario: ../scenarios/recommended_g_time_varying_current.yaml}
  # Thruster 1 lost at 50 s (told).
  - {label: a_lost1, scenario: ../scenarios/a_qpso_mpc_hybrid.yaml, set: {faults: [{time: 50.0, efficiency: [0, 1, 1, 1, 1, 1]}]}}
  - {label: i_lost1, scenario: ../scenarios/i_nmpc.yaml, set: {faults: [{time: 50.0, efficiency: [0, 1, 1, 1, 1, 1]}]}}
  - {label: rec_lost1, scenario: ../scenarios/recommended_a.yaml, set: {faults: [{time: 50.0, efficiency: [0, 1, 1, 1, 1, 1]}]}}
  # Thruster 2 lost at 50 s (told).
  - {label: a_lost2, scenario: ../scenarios/a_qpso_mpc_hybrid.yaml, set: {faults: [{time: 50.0, efficiency: [1, 0, 1, 1, 1, 1]}]}}
  - {label: i_lost2, scenario: ../scenarios/i_nmpc.yaml, set: {faults: [{time: 50.0, efficiency: [1, 0, 1, 1, 1, 1]}]}}
  - {label: rec_lost2, scenario: ../scenarios/recommended_a.yaml, set: {faults: [{time: 50.0, efficiency: [1, 0, 1, 1, 1, 1]}]}}
  # Thruster 3 lost at 50 s (told).
  - {label: a_lost3, scenario: ../scenarios/a_qpso_mpc_hybrid.yaml, set: {faults: [{time: 50.0, efficiency: [1, 1, 0, 1, 1, 1]}]}}
  - {label: i_lost3, scenario: ../scenarios/i_nmpc.yaml, set: {faults: [{time: 50.0, efficiency: [1, 1, 0, 1, 1, 1]}]}}
  - {label: rec_lost3, scenario: ../scenarios/recommended_a.yaml, set: {faults: [{time: 50.0, efficiency: [1, 1, 0, 1, 1, 1]}]}}
  # Thruster 4 lost at 50 s (told).
  - {label: a_lost4, scenario: ../scenarios/a_qpso_mpc_hybrid.yaml, set: {faults: [{time: 50.0, efficiency: [1, 1, 1, 0, 1, 1]}]}}
  - {label: i_lost4, scenario: ../scenarios/i_nmpc.yaml, set: {faults: [{time: 50.0, efficiency: [1, 1, 1, 0, 1, 1]}]}}
  - {label: rec_lost4, scenario: ../scenarios/recommended_a.yaml, set: {faults: [{time: 50.0, efficiency: [1, 1, 1, 0, 1, 1]}]}}
  # Thruster 5 lost at 50 s (told).
  - {label: a_lost5, scenario: ../scenarios/a_qpso_mpc_hybrid.yaml, set: {faults: [{time: 50.0, efficiency: [1, 1, 1, 1, 0, 1]}]}}
  - {label: i_lost5, scenario: ../scenarios/i_nmpc.yaml, set: {faults: [{time: 50.0, efficiency: [1, 1, 1, 1, 0, 1]}]}}
  - {label: rec_lost5, scenario: ../scenarios/recommended_a.yaml, set: {faults: [{time: 50.0, efficiency: [1, 1, 1, 1, 0, 1]}]}}
  # Thruster 6 lost at 50 s (told).
  - {label: a_lost6, scenario: ../scenarios/a_qpso_mpc_hybrid.yaml, set: {faults: [{time: 50.0, efficiency: [1, 1, 1, 1, 1, 0]}]}}
  - {label: i_lost6, scenario: ../scenarios/i_nmpc.yaml, set: {faults: [{time: 50.0, efficiency: [1, 1, 1, 1, 1, 0]}]}}
  - {label: rec_lost6, scenario: ../scenarios/recommended_a.yaml, set: {faults: [{time: 50.0, efficiency: [1, 1, 1, 1, 1, 0]}]}}
  # Both main thrusters lost at 50 s (told): surge gone; sway tunnels and heading carry the vehicle.
  - {label: a_mains, scenario: ../scenarios/a_qpso_mpc_hybrid.yaml, set: {faults: [{time: 50.0, efficiency: [0, 0, 1, 1, 1, 1]}]}}
  - {label: i_mains, scenario: ../scenarios/i_nmpc.yaml, set: {faults: [{time: 50.0, efficiency: [0, 0, 1, 1, 1, 1]}]}}
  - {label: rec_mains, scenario: ../scenarios/recommended_a.yaml, set: {faults: [{time: 50.0, efficiency: [0, 0, 1, 1, 1, 1]}]}}
  # The paper's fault silent, found by the fault detector (common/fdi), with the default model error.
  - label: a_silent
    scenario: ../scenarios/a_qpso_mpc_hybrid.yaml
    set: {faults: [{time: 50.0, efficiency: [0.6, 0.6, 1, 1, 1, 1], reported: false}], diagnosis: {enabled: true}}
  - label: i_silent
    scenario: ../scenarios/i_nmpc.yaml
    set: {faults: [{time: 50.0, efficiency: [0.6, 0.6, 1, 1, 1, 1], reported: false}], diagnosis: {enabled: true}}
  - label: rec_silent
    scenario: ../scenarios/recommended_a.yaml
    set: {faults: [{time: 50.0, efficiency: [0.6, 0.6, 1, 1, 1, 1], reported: false}], diagnosis: {enabled: true}}

comparisons:
  - {a: rec, b: a, metric: after_fault.rms_position, title: "recommended against the paper's method (a), after the fault"}
  - {a: rec, b: i, metric: after_fault.rms_position, title: "recommended against the NMPC (i), after the fault"}
  - {a: rec_tv, b: a_tv, metric: after_fault.rms_position, title: "time-varying current: recommended against (a)"}
  - {a: rec_tv, b: i_tv, metric: after_fault.rms_position, title: "time-varying current: recommended against the NMPC"}
  - {a: rec_lost1, b: a_lost1, metric: after_fault.rms_position, title: "thruster 1 lost: recommended against (a)"}
  - {a: rec_lost1, b: i_lost1, metric: after_fault.rms_position, title: "thruster 1 lost: recommended against the NMPC"}
  - {a: rec_lost2, b: a_lost2, metric: after_fault.rms_position, title: "thruster 2 lost: recommended against (a)"}
  - {a: rec_lost2, b: i_lost2, metric: after_fault.rms_position, title: "thruster 2 lost: recommended against the NMPC"}
  - {a: rec_lost3, b: a_lost3, metric: after_fault.rms_position, title: "thruster 3 lost: recommended against (a)"}
  - {a: rec_lost3, b: i_lost3, metric: after_fault.rms_position, title: "thruster 3 lost: recommended against the NMPC"}
  - {a: rec_lost4, b: a_lost4, metric: after_fault.rms_position, title: "thruster 4 lost: recommended against (a)"}
  - {a: rec_lost4, b: i_lost4, metric: after_fault.rms_position, title: "thruster 4 lost: recommended against the NMPC"}
  - {a: rec_lost5, b: a_lost5, metric: after_fault.rms_position, title: "thruster 5 lost: recommended against (a)"}
  - {a: rec_lost5, b: i_lost5, metric: after_fault.rms_position, title: "thruster 5 lost: recommended against the NMPC"}
  - {a: rec_lost6, b: a_lost6, metric: after_fault.rms_position, title: "thruster 6 lost: recommended against (a)"}
  - {a: rec_lost6, b: i_lost6, metric: after_fault.rms_position, title: "thruster 6 lost: recommended against the NMPC"}
  - {a: rec_mains, b: a_mains, metric: path_distance.rms, title: "both mains lost: distance to the path, recommended against (a)"}
  - {a: rec_mains, b: i_mains, metric: path_distance.rms, title: "both mains lost: distance to the path, recommended against the NMPC"}
  - {a: rec_silent, b: a_silent, metric: after_fault.rms_position, title: "silent fault found by the detector: recommended against (a)"}
  - {a: rec_silent, b: i_silent, metric: after_fault.rms_position, title: "silent fault found by the detector: recommended against the NMPC"}

figures:
  - id: rec01_tracks
    kind: track3d
    runs: [a, i, rec]
    caption: "3-D track of the paper's method (a), the NMPC (i) and the recommended controller, paper's fault at 50 s."
  - id: rec02_errors
    kind: errors
    runs: [a, i, rec]
    caption: "Position and heading error of (a), (i) and the recommended controller: the corners at 50, 100 and 150 s."
  - id: rec03_after_fault
    kind: distribution
    runs: [a, i, rec, a_tv, i_tv, rec_tv]
    metric: after_fault.rms_position
    caption: "RMS position error after the fault over 30 seeds, constant and time-varying current."
  - id: rec04_mains_tracks
    kind: track3d
    runs: [a_mains, i_mains, rec_mains]
    caption: "Both main thrusters lost at 50 s: the tracks."

claims:
  - claim: "The recommended controller's RMS position error after the fault is at most a third of (a)'s"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: ratio_at_least
    runs: [a, rec]
    metric: after_fault.rms_position
    value: 3.0
  - claim: "The recommended controller tracks better than the NMPC after the fault (paired over seeds)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: better
    runs: [rec, i]
    metric: after_fault.rms_position
  - claim: "... and in the time-varying current"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: better
    runs: [rec_tv, i_tv]
    metric: after_fault.rms_position
  - claim: "Settled error below 0.01 m, constant current, leg window 30-45 s (max over the window and the seeds)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec]
    metric: window_30_45.max_position
    value: 0.01
    over: max
  - claim: "Settled error below 0.02 m, time-varying current, leg window 30-45 s (max over the window and the seeds)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_tv]
    metric: window_30_45.max_position
    value: 0.02
    over: max
  - claim: "Settled error below 0.01 m, constant current, leg window 70-90 s (max over the window and the seeds)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec]
    metric: window_70_90.max_position
    value: 0.01
    over: max
  - claim: "Settled error below 0.02 m, time-varying current, leg window 70-90 s (max over the window and the seeds)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_tv]
    metric: window_70_90.max_position
    value: 0.02
    over: max
  - claim: "Settled error below 0.01 m, constant current, leg window 120-140 s (max over the window and the seeds)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec]
    metric: window_120_140.max_position
    value: 0.01
    over: max
  - claim: "Settled error below 0.02 m, time-varying current, leg window 120-140 s (max over the window and the seeds)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_tv]
    metric: window_120_140.max_position
    value: 0.02
    over: max
  - claim: "Settled error below 0.01 m, constant current, leg window 170-190 s (max over the window and the seeds)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec]
    metric: window_170_190.max_position
    value: 0.01
    over: max
  - claim: "Settled error below 0.02 m, time-varying current, leg window 170-190 s (max over the window and the seeds)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_tv]
    metric: window_170_190.max_position
    value: 0.02
    over: max
  - claim: "With both mains lost the distance to the path stays below 0.5 m from 30 s after the loss"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_mains]
    metric: events.1.max_path_distance_after_30s
    value: 0.5
    over: max
  - claim: "|T| <= 1 at every step (rec)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec]
    metric: max_thrust
    value: 1.0
    over: max
  - claim: "The commanded speeds within the limits at every step (rec)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec]
    metric: commanded_speed_violations
    value: 0
    over: max
  - claim: "|T| <= 1 at every step (rec_tv)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_tv]
    metric: max_thrust
    value: 1.0
    over: max
  - claim: "The commanded speeds within the limits at every step (rec_tv)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_tv]
    metric: commanded_speed_violations
    value: 0
    over: max
  - claim: "|T| <= 1 at every step (rec_mains)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_mains]
    metric: max_thrust
    value: 1.0
    over: max
  - claim: "The commanded speeds within the limits at every step (rec_mains)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_mains]
    metric: commanded_speed_violations
    value: 0
    over: max
  - claim: "|T| <= 1 at every step (rec_silent)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_silent]
    metric: max_thrust
    value: 1.0
    over: max
  - claim: "The commanded speeds within the limits at every step (rec_silent)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_silent]
    metric: commanded_speed_violations
    value: 0
    over: max
  - claim: "|T| <= 1 at every step (rec_lost1)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_lost1]
    metric: max_thrust
    value: 1.0
    over: max
  - claim: "The commanded speeds within the limits at every step (rec_lost1)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_lost1]
    metric: commanded_speed_violations
    value: 0
    over: max
  - claim: "|T| <= 1 at every step (rec_lost2)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_lost2]
    metric: max_thrust
    value: 1.0
    over: max
  - claim: "The commanded speeds within the limits at every step (rec_lost2)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_lost2]
    metric: commanded_speed_violations
    value: 0
    over: max
  - claim: "|T| <= 1 at every step (rec_lost3)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_lost3]
    metric: max_thrust
    value: 1.0
    over: max
  - claim: "The commanded speeds within the limits at every step (rec_lost3)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_lost3]
    metric: commanded_speed_violations
    value: 0
    over: max
  - claim: "|T| <= 1 at every step (rec_lost4)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_lost4]
    metric: max_thrust
    value: 1.0
    over: max
  - claim: "The commanded speeds within the limits at every step (rec_lost4)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_lost4]
    metric: commanded_speed_violations
    value: 0
    over: max
  - claim: "|T| <= 1 at every step (rec_lost5)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_lost5]
    metric: max_thrust
    value: 1.0
    over: max
  - claim: "The commanded speeds within the limits at every step (rec_lost5)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_lost5]
    metric: commanded_speed_violations
    value: 0
    over: max
  - claim: "|T| <= 1 at every step (rec_lost6)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_lost6]
    metric: max_thrust
    value: 1.0
    over: max
  - claim: "The commanded speeds within the limits at every step (rec_lost6)"
    where: "issue 31"
    explanation: ../../docs/RESULTS.md#beyond-the-paper
    test: at_most
    runs: [rec_lost6]
    metric: commanded_speed_violations
    value: 0
    over: max
