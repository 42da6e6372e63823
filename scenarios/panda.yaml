# The Franka Panda arm without gripper (models/panda_arm.urdf, Drake's
# published model): the paper's three experiments on a third 7-joint arm.
#
# - panda_nn_tracking: the IV-A analogue, the adaptive NN controller tracks
#   0.5 sin t on joint 1 (vertical axis) around q0; the other joints hold.
# - panda_admittance: the IV-C analogue, tau_ext = 0.3 q' + 0.2 q on every
#   joint from 13 s to 15 s, estimated by the momentum observer, with the
#   joint-space admittance model bending q_d into q_r.
# - panda_wall_admittance / panda_wall_tracking: the Baxter box experiment
#   (baxter_wall_contact.yaml): the hand meets a box during the swing,
#   admittance + observer against pure tracking.
#
# The controller and observer have Baxter's structure (baxter_nn_tracking.yaml:
# sampled at 1 kHz, K = 10, boundary-layer robust term K_s = 2 N*m, three RBF
# networks of 7 nodes with Theta = 0.01, delta = 15, robot-side gravity
# compensation, momentum observer K_p = 3.2, and for the admittance M_d = 5,
# C_d = 10, K_d = 20 on every joint: the admittance and the observer set the
# desired compliance and estimate lag, which do not depend on the arm).
#
# Gains per arm, by one rule (docs/robots.md, "Gains for a new arm"):
#   K_v_j = max(1, omega_v * D_jj(q0)), omega_v = 5 rad/s, rounded to 2
#   digits (the floor: the paper's stability condition K_v - I >= 0),
# a velocity loop of bandwidth ~5 rad/s on every joint (Baxter's shoulder
# and elbow have K_v / D_jj = 3.2-6.6 rad/s). D_jj(q0) of this model (its
# reflected rotor inertias included) = [1.01, 2.00, 1.30, 1.17, 0.227, 0.223,
# 0.206] kg*m^2. The boundary layer phi = 0.05 rad/s keeps the sampled loop
# a_j = h (D^-1)_jj (K_v + K_s / phi) at most 0.2 (< 2: stable). Checked
# in tests/test_arms.py. No actuator saturation; the limits below are the
# model's effort limits (87/87/87/87/12/12/12 N*m), for reporting.
#
# q0 (the description's): Franka's "ready" pose [0, -0.785, 0, -2.356, 0,
# 1.571, 0.785], the flange 0.31 m in front of the base at 0.59 m height; q_0 = q_d(0) + 0.06 rad on joint 1,
# as the paper's IV-A.
#
# The box (0.06 x 0.25 x 0.25 m, thin side tangent to the hand's arc about
# joint 1): placed, as Baxter's, with SceneGraph signed distances so the
# robot first touches it at q1 = -0.265 rad on the swing to -0.5 rad
# (centred where panda_link8 is at q1 = -0.734 rad, yawed 48.0 deg).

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

_panda_wall: &panda_wall
  <<: *panda
  plant:
    robot: panda
    obstacle:
      size: [0.06, 0.25, 0.25]
      position: [0.228, -0.206, 0.590]
      rpy_deg: [0.0, 0.0, 48.0]
  controller: !AdaptiveNNConfig
    K: [10.0]
    K_v: [5.0, 10.0, 6.5, 5.9, 1.1, 1.1, 1.0]
    K_s: [2.0]
    robust_term: boundary_layer
    boundary_width: [0.05]
    tau_ext_feedforward: true
    D: {theta: [0.01], delta: [15.0]}
    C: {theta: [0.01], delta: [15.0]}
    G: {theta: [0.01], delta: [15.0]}
    rbf: {num_nodes: 7}
  final_time: 14.0
  figures: [joint_tracking, contact_torque, contact_force, observer, ee_tracking, reference]

panda_nn_tracking:
  <<: *panda
  description: "IV-A analogue on the Franka Panda: adaptive NN tracking of 0.5 sin t on joint 1"
  figures: [joint_tracking, ee_tracking, tracking_error, control_input]

panda_admittance:
  <<: *panda
  description: "IV-C analogue on the Franka Panda: q_r yields to tau_ext = 0.3 q' + 0.2 q (13-15 s), estimated by the momentum observer"
  admittance: {form: MCK, M_d: [5.0], C_d: [10.0], K_d: [20.0]}
  external_torque: !LinearStateTorque {a: [0.3], b: [0.2], t_on: 13.0, t_off: 15.0}
  final_time: 25.0
  figures: [reference, joint_tracking, observer, ee_tracking, tracking_error]

panda_wall_admittance:
  <<: *panda_wall
  description: "The Franka Panda's flange meets a box; admittance + momentum observer yields to the contact"
  admittance: {form: MCK, M_d: [5.0], C_d: [10.0], K_d: [20.0]}

panda_wall_tracking:
  <<: *panda_wall
  description: "The Franka Panda's flange meets a box; the same controller keeps tracking q_d (no admittance)"
  admittance: null
  figures: [contact_force, hand_path, joint_tracking, contact_torque, ee_tracking]

comparisons:
  panda_wall:
    description: "Franka Panda: contact force and torque at the box, admittance vs pure tracking"
    scenarios: [panda_wall_admittance, panda_wall_tracking]
    figures: [joint_tracking, contact_force, contact_torque, tracking_error]
    plot_joints: [0]
