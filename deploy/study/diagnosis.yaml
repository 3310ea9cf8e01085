# Issue 17, "What must be shown": the thruster fault detector (common/fdi/thruster_diagnosis.hpp)
# over seeds, with the controllers on the true model (the k scenarios say model_error: exact; the
# told run sets it), as it was designed and measured. Every fault here is silent (reported: false): nobody tells the allocator, the
# detector's diagnosis is all it handles. hov_batch prints the detector's table (delay median and
# p95 over the runs where the fault was found, detected N of M, isolation, efficiency error from the
# fault + 10 s on, false alarms per hour of fault-free running); docs/RESULTS.md, "Fault detection".
#
#   nice -n 10 build/bin/hov_batch deploy/study/diagnosis.yaml -o /tmp/study_fdi -j 2
#
# 900 runs, about 18 minutes on 2 idle cores: the 540 QPSO-MPC runs take about 3.8 s each, the
# 360 single-thruster runs with the exact MPC (kinematics.type: qp_mpc, the same MPC solved by a
# dense QP, scenario f's; labels _exact) about 0.15 s. The exact MPC's smoother commands excite
# the thrusters less, which shows in the efficiency error after the fault (docs/RESULTS.md).
# "tv10": the time-varying current of scenario g and the 10 % thrust disturbance of scenario j
# (j_tv_thrust_disturbance_10.yaml).
name: diagnosis
seeds: 30
runs:
  # The paper's fault (thrusters 1 and 2 at efficiency 0.6 at 50 s), silent, constant current: the
  # detector in the loop; the same without the detector; the fault told (the oracle, scenario a).
  - {label: paper, scenario: ../scenarios/k_silent_fault_detected.yaml}
  - {label: paper_no_detector, scenario: ../scenarios/k_silent_fault_undetected.yaml}
  - {label: paper_told, scenario: ../scenarios/a_qpso_mpc_hybrid.yaml, set: {dynamics.model_error: exact}}
  # The same fault in the time-varying current with the 10 % thrust disturbance.
  - label: paper_tv10
    scenario: ../scenarios/k_silent_fault_detected.yaml
    set:
      vehicle.thrust_disturbance: 0.10
      current: &tv {model: time_varying, order: 2, speed_time_constant: 120.0, mean_direction: 0.785,
                    direction_std: 0.5, vertical_ratio_mean: 0.5, vertical_ratio_std: 0.2}
  # Fault-free, 200 s with the 10 % disturbance: false alarms (constant and time-varying current).
  - label: fault_free_10
    scenario: ../scenarios/k0_detector_no_scheduled_fault.yaml
    set: {vehicle.thrust_disturbance: 0.10}
  - label: fault_free_tv10
    scenario: ../scenarios/k0_detector_no_scheduled_fault.yaml
    set: {vehicle.thrust_disturbance: 0.10, current: *tv}
  # Each thruster alone at efficiency 0 and 0.5, silent, at 50 s, tv10: with the paper's QPSO-MPC,
  # and again with the exact MPC (_exact: smoother commands, so less excitation of the thrusters).
  - {label: t1_e0, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [0.0, 1, 1, 1, 1, 1], reported: false}]}}
  - {label: t2_e0, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 0.0, 1, 1, 1, 1], reported: false}]}}
  - {label: t3_e0, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 1, 0.0, 1, 1, 1], reported: false}]}}
  - {label: t4_e0, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 1, 1, 0.0, 1, 1], reported: false}]}}
  - {label: t5_e0, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 1, 1, 1, 0.0, 1], reported: false}]}}
  - {label: t6_e0, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 1, 1, 1, 1, 0.0], reported: false}]}}
  - {label: t1_e05, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [0.5, 1, 1, 1, 1, 1], reported: false}]}}
  - {label: t2_e05, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 0.5, 1, 1, 1, 1], reported: false}]}}
  - {label: t3_e05, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 1, 0.5, 1, 1, 1], reported: false}]}}
  - {label: t4_e05, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 1, 1, 0.5, 1, 1], reported: false}]}}
  - {label: t5_e05, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 1, 1, 1, 0.5, 1], reported: false}]}}
  - {label: t6_e05, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 1, 1, 1, 1, 0.5], reported: false}]}}
  - {label: t1_e0_exact, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {kinematics.type: qp_mpc, vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [0.0, 1, 1, 1, 1, 1], reported: false}]}}
  - {label: t2_e0_exact, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {kinematics.type: qp_mpc, vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 0.0, 1, 1, 1, 1], reported: false}]}}
  - {label: t3_e0_exact, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {kinematics.type: qp_mpc, vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 1, 0.0, 1, 1, 1], reported: false}]}}
  - {label: t4_e0_exact, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {kinematics.type: qp_mpc, vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 1, 1, 0.0, 1, 1], reported: false}]}}
  - {label: t5_e0_exact, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {kinematics.type: qp_mpc, vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 1, 1, 1, 0.0, 1], reported: false}]}}
  - {label: t6_e0_exact, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {kinematics.type: qp_mpc, vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 1, 1, 1, 1, 0.0], reported: false}]}}
  - {label: t1_e05_exact, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {kinematics.type: qp_mpc, vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [0.5, 1, 1, 1, 1, 1], reported: false}]}}
  - {label: t2_e05_exact, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {kinematics.type: qp_mpc, vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 0.5, 1, 1, 1, 1], reported: false}]}}
  - {label: t3_e05_exact, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {kinematics.type: qp_mpc, vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 1, 0.5, 1, 1, 1], reported: false}]}}
  - {label: t4_e05_exact, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {kinematics.type: qp_mpc, vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 1, 1, 0.5, 1, 1], reported: false}]}}
  - {label: t5_e05_exact, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {kinematics.type: qp_mpc, vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 1, 1, 1, 0.5, 1], reported: false}]}}
  - {label: t6_e05_exact, scenario: ../scenarios/k_silent_fault_detected.yaml,
     set: {kinematics.type: qp_mpc, vehicle.thrust_disturbance: 0.10, current: *tv,
           faults: [{time: 50.0, efficiency: [1, 1, 1, 1, 1, 0.5], reported: false}]}}

comparisons:
  - {a: paper, b: paper_no_detector, metric: after_fault.rms_position, title: "silent paper fault: detector against none"}
  - {a: paper_told, b: paper, metric: after_fault.rms_position, title: "silent paper fault: told (oracle) against the detector"}
  - {a: paper_told, b: paper_no_detector, metric: after_fault.rms_position, title: "paper fault: told against silent without a detector"}

figures:
  - id: diagnosis_delay
    kind: distribution
    caption: "Diagnosis delay (s) over seeds, from the fault until all its thrusters are diagnosed, runs where they were."
    runs: [paper, paper_tv10, t1_e0, t2_e0, t5_e0, t6_e0, t1_e05, t2_e05, t5_e05, t6_e05]
    metric: events.1.diagnosis_delay
  - id: diagnosis_rms_after_fault
    kind: distribution
    caption: "RMS position error after the silent paper fault: detector, none, told."
    runs: [paper, paper_no_detector, paper_told]
    metric: after_fault.rms_position
