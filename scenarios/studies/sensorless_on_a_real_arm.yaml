# How much false compliance do a real arm's joint friction and sensors
# cause in a sensorless admittance, and which remedy removes it without
# hiding a real contact? The Franka Panda (issue "Your arm" ships it as
# plant: {robot: panda}) with its admittance scenario in study mode
# (discrete plant at the 1 ms control period), 4 s.
#
# The grid (108 runs):
# - external_torque: free space, or a pulse of 5 N m on joint 4 from 2.0 s
#   to 2.5 s. It is the IV-C environment law tau = a q' + b q with a = 0
#   and b = 5.0 / q0[3] on joint 4 only (a sweep value cannot carry a YAML
#   tag, so the pulse is written in the law the scenario has); joint 4
#   holds still in the task, so tau stays near 5 N m (within b dq). The
#   value below is for q0[3] = -3 pi/4 (Franka's "ready" pose): set
#   b = 5.0 / q0[3] of the shipped Panda scenario. 5 N m is a quarter to
#   half of the collision thresholds of libfranka's examples (10-20 N m).
# - plant.joint_friction: none; the identified friction of Gaz et al. 2019
#   (RA-L; preset panda_gaz2019: 0.2-0.7 N m of dry friction per joint);
#   the same times 1.5.
# - sensors: ideal; or realistic: 14-bit encoders (16384 ticks per
#   revolution), velocity by finite difference through a 100 Hz low-pass,
#   1e-5 rad of position noise, 0.05 N m of torque noise, one period of
#   actuation delay.
# - observer.friction (the remedy of a friction model): none; the
#   identified law (matched to the identified plant); the identified law
#   times 1.3 (30 % mismatched).
# - admittance.dead_band (the remedy of a threshold): none, 0.5 N m, 1.0 N m
#   on every joint (soft thresholding, continuous).
#
# The metrics: the false estimate max |tau_ext_hat - tau_ext| and its RMS
# per joint, the false compliance max |q_r - q_d| per joint (in free space
# every estimate is false); in the pulse runs the pulse's peak estimate,
# its ratio to the true 5 N m, the rise delay of the estimate to half the
# pulse, and the admittance's deflection during the pulse. A remedy that
# removes the false compliance but also the deflection of the pulse
# swallows the contact: compare pulse.deflection against the ideal run.
#
# The wall contact is sensorless_on_a_real_arm_wall.yaml; the same grid on
# Baxter (runnable without the Panda) is sensorless_on_a_real_arm_baxter.yaml.
description: "Panda: false compliance and pulse detection over friction x sensors x remedies"
base:
  file: panda
  scenario: panda_admittance
  overrides: {preset: study, final_time: 4.0, transient: 1.0}
method: grid
seed: 28
wall_time_limit: 600
parameters:
  external_torque:
    values:
      - null
      - {a: [0.0], b: [0.0, 0.0, 0.0, -2.122, 0.0, 0.0, 0.0], t_on: 2.0, t_off: 2.5}
    labels: [free_space, pulse]
  plant.joint_friction:
    values:
      - null
      - {model: gaz_sigmoid, preset: panda_gaz2019}
      - {model: gaz_sigmoid, preset: panda_gaz2019, scale: 1.5}
    labels: [none, identified, identified_x1.5]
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
      - {model: gaz_sigmoid, preset: panda_gaz2019}
      - {model: gaz_sigmoid, preset: panda_gaz2019, scale: 1.3}
    labels: [none, identified, identified_x1.3]
  admittance.dead_band:
    values: [0.0, 0.5, 1.0]
    labels: [none, "0.5", "1.0"]
metrics: [observer_error.max_abs, observer_error.rms, desired_deviation.max_abs,
          pulse.peak_estimate, pulse.estimate_ratio, pulse.rise_delay, pulse.deflection,
          tracking_error.rms]
