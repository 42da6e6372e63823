# The KUKA LBR iiwa 14 (models/iiwa14.urdf, Drake's published model): the
# paper's three experiments on a second 7-joint arm.
#
# - iiwa14_nn_tracking: the IV-A analogue, the adaptive NN controller tracks
#   0.5 sin t on joint 1 (vertical axis) around q0; the other joints hold.
# - iiwa14_admittance: the IV-C analogue, tau_ext = 0.3 q' + 0.2 q on every
#   joint from 13 s to 15 s, estimated by the momentum observer, with the
#   joint-space admittance model bending q_d into q_r.
# - iiwa14_wall_admittance / iiwa14_wall_tracking: the Baxter box experiment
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
# reflected rotor inertias included) = [6.01, 7.10, 4.15, 4.21, 1.34, 1.18,
# 1.16] kg*m^2. The boundary layer phi = 0.05 rad/s keeps the sampled loop
# a_j = h (D^-1)_jj (K_v + K_s / phi) at most 0.04 (< 2: stable). Checked
# in tests/test_arms.py. No actuator saturation; the limits below are the
# model's effort limits (320/320/176/176/110/40/40 N*m), for reporting.
#
# q0 (the description's): [0, 0.6, 0, -1.2, 0, 1.0, 0], the hand 0.67 m in
# front of the base at 0.50 m height; q_0 = q_d(0) + 0.06 rad on joint 1,
# as the paper's IV-A.
#
# The box (0.06 x 0.25 x 0.25 m, thin side tangent to the hand's arc about
# joint 1): placed, as Baxter's, with SceneGraph signed distances so the
# robot first touches it at q1 = -0.265 rad on the swing to -0.5 rad
# (centred where iiwa_link_ee is at q1 = -0.519 rad, yawed 60.3 deg).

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

_iiwa14_wall: &iiwa14_wall
  <<: *iiwa14
  plant:
    robot: iiwa14
    obstacle:
      size: [0.06, 0.25, 0.25]
      position: [0.581, -0.332, 0.497]
      rpy_deg: [0.0, 0.0, 60.3]
  controller: !AdaptiveNNConfig
    K: [10.0]
    K_v: [30.0, 35.0, 21.0, 21.0, 6.7, 5.9, 5.8]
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

iiwa14_nn_tracking:
  <<: *iiwa14
  description: "IV-A analogue on the KUKA iiwa 14: adaptive NN tracking of 0.5 sin t on joint 1"
  figures: [joint_tracking, ee_tracking, tracking_error, control_input]

iiwa14_admittance:
  <<: *iiwa14
  description: "IV-C analogue on the KUKA iiwa 14: q_r yields to tau_ext = 0.3 q' + 0.2 q (13-15 s), estimated by the momentum observer"
  admittance: {form: MCK, M_d: [5.0], C_d: [10.0], K_d: [20.0]}
  external_torque: !LinearStateTorque {a: [0.3], b: [0.2], t_on: 13.0, t_off: 15.0}
  final_time: 25.0
  figures: [reference, joint_tracking, observer, ee_tracking, tracking_error]

iiwa14_wall_admittance:
  <<: *iiwa14_wall
  description: "The KUKA iiwa 14's hand meets a box; admittance + momentum observer yields to the contact"
  admittance: {form: MCK, M_d: [5.0], C_d: [10.0], K_d: [20.0]}

iiwa14_wall_tracking:
  <<: *iiwa14_wall
  description: "The KUKA iiwa 14's hand meets a box; the same controller keeps tracking q_d (no admittance)"
  admittance: null
  figures: [contact_force, hand_path, joint_tracking, contact_torque, ee_tracking]

comparisons:
  iiwa14_wall:
    description: "KUKA iiwa 14: contact force and torque at the box, admittance vs pure tracking"
    scenarios: [iiwa14_wall_admittance, iiwa14_wall_tracking]
    figures: [joint_tracking, contact_force, contact_torque, tracking_error]
    plot_joints: [0]
