# The IV-C admittance experiment (baxter_admittance) on the three shipped
# 7-joint arms in one study: plant.robot varied with method list, and with
# it, zipped by index, the arm's own posture (q0 and the trajectory's
# offset), velocity gains K_v (the rule of docs/robots.md; Baxter keeps the
# paper's) and effort limits (reported, saturation off), as
# scenarios/iiwa14.yaml and panda.yaml set them. Everything else is
# baxter_admittance's: the same sinusoid on joint 1, tau_ext = 0.3 q' +
# 0.2 q on every joint from 13 s to 15 s, observer K_p = 3.2 and the
# admittance M_d = 5, C_d = 10, K_d = 20. The same runs as the comparison
# arms_admittance (scenarios/arms_admittance.yaml).
description: "IV-C admittance on baxter, iiwa14 and panda (method list over plant.robot)"
base:
  file: baxter_admittance
  scenario: baxter_admittance
method: list
seed: 0
wall_time_limit: 600
parameters:
  plant.robot: {values: [baxter, iiwa14, panda]}
  q0:
    values: [[0.06, -1.0, 1.19, 1.94, -0.67, 1.03, -0.5],
             [0.06, 0.6, 0.0, -1.2, 0.0, 1.0, 0.0],
             [0.06, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]]
    labels: [baxter, iiwa14, panda]
  trajectory.offset:
    values: [[0.0, -1.0, 1.19, 1.94, -0.67, 1.03, -0.5],
             [0.0, 0.6, 0.0, -1.2, 0.0, 1.0, 0.0],
             [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]]
    labels: [baxter, iiwa14, panda]
  controller.K_v:
    values: [[5.0, 6.0, 5.0, 4.0, 1.0, 1.0, 1.0],
             [30.0, 35.0, 21.0, 21.0, 6.7, 5.9, 5.8],
             [5.0, 10.0, 6.5, 5.9, 1.1, 1.1, 1.0]]
    labels: [baxter, iiwa14, panda]
  controller.boundary_width:
    values: [[0.05, 0.05, 0.05, 0.05, 0.1, 0.1, 5.0], [0.05],
             [0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05]]
    labels: [baxter, iiwa14, panda]
  saturation.tau_max:
    values: [[50.0, 100.0, 50.0, 50.0, 15.0, 15.0, 15.0],
             [320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0],
             [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]]
    labels: [baxter, iiwa14, panda]
  saturation.tau_min:
    values: [[-50.0, -100.0, -50.0, -50.0, -15.0, -15.0, -15.0],
             [-320.0, -320.0, -176.0, -176.0, -110.0, -40.0, -40.0],
             [-87.0, -87.0, -87.0, -87.0, -12.0, -12.0, -12.0]]
    labels: [baxter, iiwa14, panda]
metrics: ["tracking_error.rms[0]", "desired_deviation.max_abs[0]", "observer_error.rms[0]"]
