# Issue 20, "What must be shown": does the adaptive law (eq. 30-31, normalised gains,
# common/dynamics/adaptive_controller.hpp) earn its name? The paper's method (scenario a: QPSO-MPC,
# adaptive dynamics, hybrid allocation, the paper's fault) against the same controller with
# adaptation off, paired by seed, with the documented default model error (vehicle/model_error.hpp:
# mass 5 %, added mass 30 %, damping 50 % per equation, drawn per seed: seed k is model-error draw
# k in both runs of a pair) and with the exact model, in the constant and the time-varying current.
# hov_batch prints the comparisons and, with --adaptation, the estimates' table (steps on a
# projection bound, final estimate against the truth); docs/RESULTS.md, "Adaptation".
#
#   nice -n 10 build/bin/hov_batch deploy/study/adaptation.yaml -o /tmp/study_adaptation -j 2 --adaptation
#
# 240 QPSO-MPC runs (about 8 minutes on 2 idle cores) and 181 fast runs of scenario (b) (b_exact_model has no randomness: it runs once).
name: adaptation
seeds: 30
runs:
  - {label: adaptive, scenario: ../scenarios/a_qpso_mpc_hybrid.yaml}
  - {label: fixed, scenario: ../scenarios/a_qpso_mpc_hybrid.yaml, set: {dynamics.adapt: false}}
  - {label: adaptive_exact_model, scenario: ../scenarios/a_qpso_mpc_hybrid.yaml, set: {dynamics.model_error: exact}}
  - label: fixed_exact_model
    scenario: ../scenarios/a_qpso_mpc_hybrid.yaml
    set: {dynamics.model_error: exact, dynamics.adapt: false}
  - {label: tv_adaptive, scenario: ../scenarios/g_time_varying_current.yaml}
  - {label: tv_fixed, scenario: ../scenarios/g_time_varying_current.yaml, set: {dynamics.adapt: false}}
  - {label: tv_adaptive_exact_model, scenario: ../scenarios/g_time_varying_current.yaml, set: {dynamics.model_error: exact}}
  - label: tv_fixed_exact_model
    scenario: ../scenarios/g_time_varying_current.yaml
    set: {dynamics.model_error: exact, dynamics.adapt: false}
  # Scenario (b), the traditional adaptive law with unlimited thrust: what sets its max |T|
  # (max_thrust in the summary): the fault, the heading steps, the adaptation, the command
  # derivative (tau = 0: the plain difference of commands).
  - {label: b, scenario: ../scenarios/b_traditional_adaptive.yaml}
  - {label: b_no_fault, scenario: ../scenarios/b_traditional_adaptive.yaml, set: {faults: []}}
  - {label: b_fixed, scenario: ../scenarios/b_traditional_adaptive.yaml, set: {dynamics.adapt: false}}
  - {label: b_exact_model, scenario: ../scenarios/b_traditional_adaptive.yaml, set: {dynamics.model_error: exact}}
  - label: b_difference
    scenario: ../scenarios/b_traditional_adaptive.yaml
    set: {kinematics.traditional_rate_time_constant: 0}
  - label: b_heading_held
    scenario: ../scenarios/b_traditional_adaptive.yaml
    set: {reference: {type: waypoints, file: ../study/polygon_heading_held.yaml}}
  - label: b_heading_held_no_fault
    scenario: ../scenarios/b_traditional_adaptive.yaml
    set: {reference: {type: waypoints, file: ../study/polygon_heading_held.yaml}, faults: []}

# b - a with a = adaptive: positive means adaptation is better. After the fault (50-200 s), and on
# the settled legs after it (the last 25 s of legs 2, 3 and 4).
comparisons:
  - {a: adaptive, b: fixed, metric: after_fault.rms_position, title: "model error: adaptive against fixed, after the fault"}
  - {a: adaptive, b: fixed, metric: window_75_100.rms_position, title: "model error: settled leg 2"}
  - {a: adaptive, b: fixed, metric: window_125_150.rms_position, title: "model error: settled leg 3"}
  - {a: adaptive, b: fixed, metric: window_175_200.rms_position, title: "model error: settled leg 4"}
  - {a: adaptive_exact_model, b: fixed_exact_model, metric: after_fault.rms_position, title: "exact model: after the fault"}
  - {a: adaptive_exact_model, b: fixed_exact_model, metric: window_75_100.rms_position, title: "exact model: settled leg 2"}
  - {a: adaptive_exact_model, b: fixed_exact_model, metric: window_125_150.rms_position, title: "exact model: settled leg 3"}
  - {a: adaptive_exact_model, b: fixed_exact_model, metric: window_175_200.rms_position, title: "exact model: settled leg 4"}
  - {a: tv_adaptive, b: tv_fixed, metric: after_fault.rms_position, title: "time-varying current, model error: after the fault"}
  - {a: tv_adaptive, b: tv_fixed, metric: window_175_200.rms_position, title: "time-varying current, model error: settled leg 4"}
  - {a: tv_adaptive_exact_model, b: tv_fixed_exact_model, metric: after_fault.rms_position, title: "time-varying current, exact model: after the fault"}
  - {a: tv_adaptive_exact_model, b: tv_fixed_exact_model, metric: window_175_200.rms_position, title: "time-varying current, exact model: settled leg 4"}
  - {a: b, b: b_no_fault, metric: max_thrust, title: "(b): max |T| with the fault against without"}
  - {a: b_heading_held, b: b_heading_held_no_fault, metric: max_thrust, title: "(b), heading held: with the fault against without"}
