# The IV-C admittance experiment side by side on the three shipped 7-joint
# arms: drake-admittance compare arms_admittance --comparison arms_admittance.
# The members are copies of baxter_admittance (baxter_admittance.yaml),
# iiwa14_admittance (iiwa14.yaml) and panda_admittance (panda.yaml), under
# names of their own (a compare runs scenarios of one file; tests/test_arms.py
# checks the copies equal their originals). The same runs as the sweep
# scenarios/studies/arms_admittance.yaml.

arms_baxter_admittance:
  description: "Baxter, IV-C, Figs 10-12: q_r yields to tau_ext = 0.3 q' + 0.2 q (13-15 s), estimated by the momentum observer"
  plant: {robot: baxter}
  trajectory:
    offset: [0.0, -1.0, 1.19, 1.94, -0.67, 1.03, -0.5]
    terms:
      - {amplitude: [0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], frequency: [1.0], phase: [0.0]}
  q0: [0.06, -1.0, 1.19, 1.94, -0.67, 1.03, -0.5]
  v0: [0.0]
  control_period: 0.001
  controller: !AdaptiveNNConfig
    K: [10.0]
    K_v: [5.0, 6.0, 5.0, 4.0, 1.0, 1.0, 1.0]
    K_s: [2.0]
    robust_term: boundary_layer
    boundary_width: [0.05, 0.05, 0.05, 0.05, 0.1, 0.1, 5.0]
    D: {theta: [0.01], delta: [15.0]}
    C: {theta: [0.01], delta: [15.0]}
    G: {theta: [0.01], delta: [15.0]}
    rbf: {num_nodes: 7}
  observer: !MomentumObserverConfig {K_p: [3.2]}
  admittance: {form: MCK, M_d: [5.0], C_d: [10.0], K_d: [20.0]}
  saturation:
    enabled: false
    tau_min: [-50.0, -100.0, -50.0, -50.0, -15.0, -15.0, -15.0]
    tau_max: [50.0, 100.0, 50.0, 50.0, 15.0, 15.0, 15.0]
  compensator: null
  gravity_compensation: true
  external_torque: !LinearStateTorque {a: [0.3], b: [0.2], t_on: 13.0, t_off: 15.0}
  final_time: 25.0
  transient: 1.0
  figures: [reference, joint_tracking, observer, ee_tracking, tracking_error]
  plot_joints: [0]

_iiwa14: &iiwa14
  plant: {robot: iiwa14}
  trajectory:
    offset: [0.0, 0.6, 0.0, -1.2, 0.0, 1.0, 0.0]
    terms:
      - {amplitude: [0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], frequency: [1.0], phase: [0.0]}
  q0: [0.06, 0.6, 0.0, -1.2, 0.0, 1.0, 0.0]
  v0: [0.0]
  control_period: 0.001
  controller: !AdaptiveNNConfig
    K: [10.0]
    K_v: [30.0, 35.0, 21.0, 21.0, 6.7, 5.9, 5.8]
    K_s: [2.0]
    robust_term: boundary_layer
    boundary_width: [0.05]
    D: {theta: [0.01], delta: [15.0]}
    C: {theta: [0.01], delta: [15.0]}
    G: {theta: [0.01], delta: [15.0]}
    rbf: {num_nodes: 7}
  observer: !MomentumObserverConfig {K_p: [3.2]}
  admittance: null
  saturation:
    enabled: false
    tau_min: [-320.0, -320.0, -176.0, -176.0, -110.0, -40.0, -40.0]
    tau_max: [320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0]
  compensator: null
  gravity_compensation: true
  external_torque: null
  final_time: 20.0
  transient: 1.0
  plot_joints: [0]

arms_iiwa14_admittance:
  <<: *iiwa14
  description: "IV-C analogue on the KUKA iiwa 14: q_r yields to tau_ext = 0.3 q' + 0.2 q (13-15 s), estimated by the momentum observer"
  admittance: {form: MCK, M_d: [5.0], C_d: [10.0], K_d: [20.0]}
  external_torque: !LinearStateTorque {a: [0.3], b: [0.2], t_on: 13.0, t_off: 15.0}
  final_time: 25.0
  figures: [reference, joint_tracking, observer, ee_tracking, tracking_error]

_panda: &panda
  plant: {robot: panda}
  trajectory:
    offset: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
    terms:
      - {amplitude: [0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], frequency: [1.0], phase: [0.0]}
  q0: [0.06, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
  v0: [0.0]
  control_period: 0.001
  controller: !AdaptiveNNConfig
    K: [10.0]
    K_v: [5.0, 10.0, 6.5, 5.9, 1.1, 1.1, 1.0]
    K_s: [2.0]
    robust_term: boundary_layer
    boundary_width: [0.05]
    D: {theta: [0.01], delta: [15.0]}
    C: {theta: [0.01], delta: [15.0]}
    G: {theta: [0.01], delta: [15.0]}
    rbf: {num_nodes: 7}
  observer: !MomentumObserverConfig {K_p: [3.2]}
  admittance: null
  saturation:
    enabled: false
    tau_min: [-87.0, -87.0, -87.0, -87.0, -12.0, -12.0, -12.0]
    tau_max: [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]
  compensator: null
  gravity_compensation: true
  external_torque: null
  final_time: 20.0
  transient: 1.0
  plot_joints: [0]

arms_panda_admittance:
  <<: *panda
  description: "IV-C analogue on the Franka Panda: q_r yields to tau_ext = 0.3 q' + 0.2 q (13-15 s), estimated by the momentum observer"
  admittance: {form: MCK, M_d: [5.0], C_d: [10.0], K_d: [20.0]}
  external_torque: !LinearStateTorque {a: [0.3], b: [0.2], t_on: 13.0, t_off: 15.0}
  final_time: 25.0
  figures: [reference, joint_tracking, observer, ee_tracking, tracking_error]

comparisons:
  arms_admittance:
    description: "IV-C on baxter, iiwa14 and panda: q_r - q_d and the observer on joint 1 while tau_ext acts"
    scenarios: [arms_baxter_admittance, arms_iiwa14_admittance, arms_panda_admittance]
    figures: [reference, observer, tracking_error]
    plot_joints: [0]
