# The paper study (tools/run_paper_study.sh): every scenario of the paper's sections 4.1-4.4 over
# seeds, the figures of those sections and the paper's claims decided on the batch. Read by
# hov_batch (the runs) and hov_report (figures, index.html, the tables of docs/RESULTS.md).
# Runs with randomness (QPSO swarms, the time-varying current, the thrust disturbance, the
# controllers' model error drawn per seed) run with seeds 1..30; runs without run once (more seeds
# would repeat the same numbers).
name: paper
seeds: 30
runs:
  # Section 4.2: the proposed method against the traditional adaptive law (Figs. 8-12) and the NMPC (Fig. 13).
  - {label: a, scenario: ../scenarios/a_qpso_mpc_hybrid.yaml}
  # Every run has the controllers' documented default model error (vehicle/model_error.hpp, drawn
  # per seed); the exact-model variant of the proposed method is kept as a named run.
  - {label: a_exact_model, scenario: ../scenarios/a_qpso_mpc_hybrid.yaml, set: {dynamics.model_error: exact}}
  - {label: b, scenario: ../scenarios/b_traditional_adaptive.yaml}
  - {label: c, scenario: ../scenarios/c_traditional_clipped.yaml}
  - {label: i, scenario: ../scenarios/i_nmpc.yaml}
  # Section 4.1, Fig. 7: the plain PI observer in the same run (one seed: it is there for the figure).
  - {label: a_pi_observer, scenario: ../scenarios/a_qpso_mpc_hybrid.yaml, set: {observer.type: pi}, seeds: 1}
  # Section 4.3, Figs. 14-15: re-allocation against the pseudo-inverse with scaling and truncation,
  # with the QPSO-MPC (the paper's) and with the exact MPC (the allocators alone differ).
  - {label: d, scenario: ../scenarios/d_pinv_scaling.yaml}
  - {label: e, scenario: ../scenarios/e_pinv_truncation.yaml}
  - {label: f, scenario: ../scenarios/f_qp_mpc_exact.yaml}
  - {label: d_exact, scenario: ../scenarios/d_pinv_scaling.yaml, set: {kinematics.type: qp_mpc}}
  - {label: e_exact, scenario: ../scenarios/e_pinv_truncation.yaml, set: {kinematics.type: qp_mpc}}
  # Section 4.3, Figs. 16-17: the time-varying current; the allocator comparison with the exact MPC
  # (the current is random, so these run over seeds too).
  - {label: g, scenario: ../scenarios/g_time_varying_current.yaml}
  - {label: g_exact, scenario: ../scenarios/g_time_varying_current.yaml, set: {kinematics.type: qp_mpc}}
  - label: g_exact_scaling
    scenario: ../scenarios/g_time_varying_current.yaml
    set: {kinematics.type: qp_mpc, allocator.method: pseudo_inverse_scale}
  - label: g_exact_truncation
    scenario: ../scenarios/g_time_varying_current.yaml
    set: {kinematics.type: qp_mpc, allocator.method: pseudo_inverse_truncate}
  - {label: i_tv, scenario: ../scenarios/i_nmpc_time_varying_current.yaml}
  # Section 4.4, Figs. 18-19: 5, 10 and 20 % thrust disturbance in both currents.
  - {label: h_5, scenario: ../scenarios/h_thrust_disturbance_5.yaml}
  - {label: h_10, scenario: ../scenarios/h_thrust_disturbance_10.yaml}
  - {label: h_20, scenario: ../scenarios/h_thrust_disturbance_20.yaml}
  - {label: j_5, scenario: ../scenarios/j_tv_thrust_disturbance_5.yaml}
  - {label: j_10, scenario: ../scenarios/j_tv_thrust_disturbance_10.yaml}
  - {label: j_20, scenario: ../scenarios/j_tv_thrust_disturbance_20.yaml}

comparisons:
  - {a: a, b: d, metric: after_fault.rms_position, title: "re-allocation against scaling (QPSO-MPC)"}
  - {a: a, b: e, metric: after_fault.rms_position, title: "re-allocation against truncation (QPSO-MPC)"}
  - {a: a, b: d, metric: window_175_200.rms_position, title: "re-allocation against scaling, settled leg 4"}
  - {a: a, b: e, metric: window_175_200.rms_position, title: "re-allocation against truncation, settled leg 4"}
  - {a: f, b: d_exact, metric: after_fault.rms_position, title: "re-allocation against scaling (exact MPC)"}
  - {a: f, b: e_exact, metric: after_fault.rms_position, title: "re-allocation against truncation (exact MPC)"}
  - {a: g_exact, b: g_exact_scaling, metric: after_fault.rms_position, title: "time-varying current: against scaling"}
  - {a: g_exact, b: g_exact_truncation, metric: after_fault.rms_position, title: "time-varying current: against truncation"}
  - {a: a, b: i, metric: before_fault.rms_position, title: "proposed against NMPC, before the fault"}
  - {a: a, b: i, metric: vehicle_speed_change_violations, title: "proposed against NMPC: steps whose vehicle speed (through the water) changes beyond the increment limits"}
  - {a: a, b: c, metric: after_fault.rms_position, title: "proposed against the clipped traditional law"}
  - {a: a_exact_model, b: a, metric: after_fault.rms_position, title: "proposed: exact model against the default model error"}

figures:
  - id: fig07_current_estimate
    paper: Fig. 7
    kind: current_estimate
    runs: [a, a_pi_observer]
    time_range: [0, 20]
    caption: "Ocean-current estimate of the adaptive-PI observer (a) and of the plain PI observer against the true current [0.2 0.2 0.2] m/s."
  - id: fig08_tracks_proposed_traditional
    paper: Fig. 8
    kind: track3d
    runs: [a, b]
    caption: "3-D track of the proposed QPSO-MPC + adaptive method against the traditional adaptive law (thrust not limited), polygon reference, thrusters 1 and 2 at 60 % from t = 50 s."
  - id: fig09_speeds
    paper: Fig. 9
    kind: speeds
    runs: [a, b]
    caption: "Speed through the water of the proposed method and of the traditional law, with the MPC's speed limits (dashed)."
  - id: fig10_thrusts
    paper: Fig. 10
    kind: thrusts
    runs: [a, b, c]
    caption: "Normalised thrust of each thruster: proposed method, traditional law (unlimited) and traditional law clipped to |T| = 1; the fault at t = 50 s is marked."
  - id: fig11_tracks_clipped
    paper: Fig. 11
    kind: track3d
    runs: [a, c]
    caption: "3-D track of the traditional law with its thrust clipped to |T| <= 1, against the proposed method."
  - id: fig12_errors_traditional
    paper: Fig. 12
    kind: errors
    runs: [a, b, c]
    caption: "Position and heading errors of the proposed method, the traditional law and the clipped traditional law."
  - id: fig13_tracks_nmpc
    paper: Fig. 13
    kind: track3d
    runs: [a, i]
    caption: "3-D track of the proposed method against the NMPC baseline (thrust constraints only)."
  - id: fig13b_errors_nmpc
    paper: Fig. 13 (errors)
    kind: errors
    runs: [a, i]
    caption: "Position and heading errors of the proposed method and the NMPC (the paper shows only the tracks)."
  - id: fig14_tracks_allocators
    paper: Fig. 14
    kind: track3d
    runs: [a, d, e]
    caption: "3-D track with QPSO re-allocation (a), pseudo-inverse with scaling (d) and with truncation (e), constant current."
  - id: fig15_errors_allocators
    paper: Fig. 15
    kind: errors
    runs: [a, d, e]
    caption: "Tracking errors of the three allocators, constant current."
  - id: fig16_tracks_time_varying
    paper: Fig. 16
    kind: track3d
    runs: [g, g_exact_scaling, g_exact_truncation]
    caption: "3-D track in the time-varying current: the proposed method (g) and the pseudo-inverse with scaling and truncation."
  - id: fig17_errors_time_varying
    paper: Fig. 17
    kind: errors
    runs: [g_exact, g_exact_scaling, g_exact_truncation]
    caption: "Tracking errors of the three allocators in the time-varying current (exact MPC, so only the allocator differs)."
  - id: fig18_disturbance_constant
    paper: Fig. 18
    kind: track3d
    runs: [h_5, h_10, h_20]
    caption: "3-D track of the proposed method with 5, 10 and 20 % thrust disturbance, constant current."
  - id: fig19_disturbance_time_varying
    paper: Fig. 19
    kind: track3d
    runs: [j_5, j_10, j_20]
    caption: "3-D track of the proposed method with 5, 10 and 20 % thrust disturbance, time-varying current."
  - id: batch_rms_after_fault
    paper: ""
    kind: distribution
    metric: after_fault.rms_position
    runs: [a, d, e, f, d_exact, e_exact, g, g_exact, g_exact_scaling, g_exact_truncation, i, i_tv, h_5, h_10, h_20, j_5, j_10, j_20]
    caption: "RMS position error after the fault over seeds: one box per run (a single line for a run without randomness)."
  - id: batch_settled_leg4
    paper: ""
    kind: distribution
    metric: window_175_200.rms_position
    runs: [a, d, e, f, d_exact, e_exact, g, g_exact, g_exact_scaling, g_exact_truncation, h_5, h_10, h_20, j_5, j_10, j_20]
    caption: "RMS position error over the last 25 s of leg 4 (175-200 s, settled) over seeds."

claims:
  - claim: "The QPSO-MPC adaptive method keeps the normalised thrust within -1 <= T_i <= 1 under the thruster fault"
    where: "4.2, Fig. 10"
    explanation: ../../docs/RESULTS.md#what-reproduces
    test: at_most
    runs: [a]
    metric: max_thrust
    value: 1.0
    over: max
  - claim: "The QPSO-MPC adaptive method limits the speed to the range of section 4.2"
    where: "4.2, Fig. 9"
    explanation: ../../docs/RESULTS.md#what-reproduces
    test: at_most
    runs: [a]
    metric: commanded_speed_violations
    value: 0
    over: max
  - claim: "The traditional adaptive law's normalised thrusts exceed the constraint (T2 up to 8.97)"
    where: "4.2, Fig. 10"
    explanation: ../../docs/RESULTS.md#what-reproduces
    test: at_least
    runs: [b]
    metric: max_thrust
    value: 1.0
  - claim: "With its thrust limited, the traditional law cannot track: its error after the fault is much larger (taken here as at least 3 times)"
    where: "4.2, Figs. 11-12"
    explanation: ../../docs/RESULTS.md#what-does-not-and-why-with-numbers
    test: ratio_at_least
    runs: [c, a]
    metric: after_fault.rms_position
    value: 3.0
  - claim: "... on the settled part of the last leg (175-200 s), the clipped law is at least 3 times worse"
    where: "4.2, Figs. 11-12"
    explanation: ../../docs/RESULTS.md#what-does-not-and-why-with-numbers
    test: ratio_at_least
    runs: [c, a]
    metric: window_175_200.rms_position
    value: 3.0
  - claim: "The NMPC's deviation is large and its tracking poor from the initial stage (the proposed method tracks better before the fault)"
    where: "4.2, Fig. 13"
    explanation: ../../docs/RESULTS.md#nmpc-baseline-section-42-fig-13-issue-14
    test: better
    runs: [a, i]
    metric: before_fault.rms_position
  - claim: "The NMPC only considers thrust constraints, not speed changes (its largest speed change in one period, as a multiple of the MPC's increment limit, is larger)"
    where: "4.2, Fig. 13"
    explanation: ../../docs/RESULTS.md#nmpc-baseline-section-42-fig-13-issue-14
    test: better
    runs: [a, i]
    metric: max_speed_change_ratio
  - claim: "QPSO re-allocation tracks better after the fault than the pseudo-inverse with scaling"
    where: "4.3, Figs. 14-15"
    explanation: ../../docs/RESULTS.md#what-does-not-and-why-with-numbers
    test: better
    runs: [a, d]
    metric: after_fault.rms_position
  - claim: "QPSO re-allocation tracks better after the fault than the pseudo-inverse with truncation"
    where: "4.3, Figs. 14-15"
    explanation: ../../docs/RESULTS.md#what-does-not-and-why-with-numbers
    test: better
    runs: [a, e]
    metric: after_fault.rms_position
  - claim: "... the same with the exact MPC (only the allocator differs): better than scaling"
    where: "4.3, Figs. 14-15"
    explanation: ../../docs/RESULTS.md#what-does-not-and-why-with-numbers
    test: better
    runs: [f, d_exact]
    metric: after_fault.rms_position
  - claim: "... the same with the exact MPC: better than truncation"
    where: "4.3, Figs. 14-15"
    explanation: ../../docs/RESULTS.md#what-does-not-and-why-with-numbers
    test: better
    runs: [f, e_exact]
    metric: after_fault.rms_position
  - claim: "In the time-varying current, re-allocation tracks better than the pseudo-inverse with scaling"
    where: "4.3, Figs. 16-17"
    explanation: ../../docs/RESULTS.md#time-varying-current-section-43-and-thrust-disturbance-section-44
    test: better
    runs: [g_exact, g_exact_scaling]
    metric: after_fault.rms_position
  - claim: "In the time-varying current, re-allocation tracks better than the pseudo-inverse with truncation"
    where: "4.3, Figs. 16-17"
    explanation: ../../docs/RESULTS.md#time-varying-current-section-43-and-thrust-disturbance-section-44
    test: better
    runs: [g_exact, g_exact_truncation]
    metric: after_fault.rms_position
  - claim: "With 20 % thrust disturbance in the constant current the tracking stabilises and the error is very small (taken as < 0.05 m RMS on the settled last leg)"
    where: "4.4, Fig. 18"
    explanation: ../../docs/RESULTS.md#time-varying-current-section-43-and-thrust-disturbance-section-44
    test: at_most
    runs: [h_20]
    metric: window_175_200.rms_position
    value: 0.05
  - claim: "... and in the time-varying current"
    where: "4.4, Fig. 19"
    explanation: ../../docs/RESULTS.md#time-varying-current-section-43-and-thrust-disturbance-section-44
    test: at_most
    runs: [j_20]
    metric: window_175_200.rms_position
    value: 0.05
  - claim: "The adaptive-PI observer estimates the current without overshoot"
    where: "4.1, Fig. 7"
    explanation: ../../docs/RESULTS.md#observer-section-41
    test: at_most
    runs: [a]
    metric: observer.overshoot_percent
    value: 1.0
    over: max
  - claim: "The adaptive-PI observer reaches a stable estimate within 5 s"
    where: "4.1, Fig. 7"
    explanation: ../../docs/RESULTS.md#observer-section-41
    test: at_most
    runs: [a]
    metric: observer.settle_time
    value: 5.0
    over: max
  - claim: "The plain PI observer overshoots"
    where: "4.1, Fig. 7"
    explanation: ../../docs/RESULTS.md#observer-section-41
    test: at_least
    runs: [a_pi_observer]
    metric: observer.overshoot_percent
    value: 1.0
