# The wall part of sensorless_on_a_real_arm (see its comments): the Panda's
# wall-contact scenario in study mode, admittance against pure tracking,
# with and without the identified joint friction and the realistic
# sensors, and with and without the observer's identified friction model.
# The base is the Panda's wall-contact admittance scenario of the "Your
# arm" issue; the admittance values are set to its own gains where they
# differ from these.
description: "Panda wall contact: peak force, admittance vs tracking, with and without friction and real sensors"
base:
  file: panda
  scenario: panda_wall_admittance
  overrides: {preset: study}
method: grid
seed: 28
wall_time_limit: 900
parameters:
  admittance:
    values: [{form: MCK, M_d: [5.0], C_d: [10.0], K_d: [20.0]}, null]
    labels: [admittance, tracking]
  plant.joint_friction:
    values: [null, {model: gaz_sigmoid, preset: panda_gaz2019}]
    labels: [none, identified]
  sensors:
    values:
      - null
      - {encoder_ticks_per_revolution: [16384],
         velocity: {source: finite_difference, cutoff_hz: 100.0},
         position_noise_std: [1.0e-5], torque_noise_std: [0.05], delay_periods: 1, seed: 0}
    labels: [ideal, realistic]
  observer.friction:
    values: [null, {model: gaz_sigmoid, preset: panda_gaz2019}]
    labels: [none, identified]
metrics: [contact_force.peak_norm, wall.peak_normal_force, observer_error.max_abs,
          desired_deviation.max_abs, tracking_error.rms]
