# sensorless_on_a_real_arm_wall on Baxter (see sensorless_on_a_real_arm_wall.yaml
# for the Panda): Baxter's hand against the box of baxter_wall_contact, in
# study mode, admittance against pure tracking, with and without the real
# arm's imperfections and the observer's friction model. "identified" is
# the Panda's identified friction on joints 1-6 and none on w2, as in
# sensorless_on_a_real_arm_baxter.yaml (which says why).
description: "Baxter wall contact: peak force, admittance vs tracking, with and without friction and real sensors"
base:
  file: baxter_wall_contact
  scenario: baxter_wall_admittance
  overrides: {preset: study}
method: grid
seed: 28
wall_time_limit: 900
parameters:
  admittance:
    values: [{form: MCK, M_d: [5.0], C_d: [10.0], K_d: [20.0]}, null]
    labels: [admittance, tracking]
  plant.joint_friction:
    values:
      - null
      - {model: gaz_sigmoid,
         phi1: [0.54615, 0.87224, 0.64068, 1.2794, 0.83904, 0.30301, 0.0],
         phi2: [5.1181, 9.0657, 10.136, 5.5903, 8.3469, 17.133, 10.336],
         phi3: [0.039533, 0.025882, -0.04607, 0.036194, 0.026226, -0.021047, 0.0035526]}
    labels: [none, identified]
  sensors:
    values:
      - null
      - {encoder_ticks_per_revolution: [16384],
         velocity: {source: finite_difference, cutoff_hz: 100.0},
         position_noise_std: [1.0e-5], torque_noise_std: [0.05], delay_periods: 1, seed: 0}
    labels: [ideal, realistic]
  observer.friction:
    values:
      - null
      - {model: gaz_sigmoid,
         phi1: [0.54615, 0.87224, 0.64068, 1.2794, 0.83904, 0.30301, 0.0],
         phi2: [5.1181, 9.0657, 10.136, 5.5903, 8.3469, 17.133, 10.336],
         phi3: [0.039533, 0.025882, -0.04607, 0.036194, 0.026226, -0.021047, 0.0035526]}
    labels: [none, identified]
metrics: [contact_force.peak_norm, wall.peak_normal_force, observer_error.max_abs,
          desired_deviation.max_abs, tracking_error.rms]
