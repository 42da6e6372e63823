# sensorless_on_a_real_arm on Baxter, runnable on every branch that ships
# Baxter: the grid of the Panda study (sensorless_on_a_real_arm.yaml; see
# its comments) on baxter_admittance in study mode (discrete plant at the
# 1 ms control period), 4 s.
#
# The pulse: the IV-C environment law tau = a q' + b q of baxter_admittance
# with a = 0 and b = 2.577 N m/rad on e1 only, from 2.0 s to 2.5 s: e1
# holds q = 1.94 rad in the task, so tau_e1 = 5.0 N m (it varies by b dq,
# under 0.3 N m over the admittance's deflection; the metrics use the
# logged true torque). A sweep value cannot carry a YAML tag, so the pulse
# is written in the type the scenario already has. 5 N m is a quarter to
# half of the collision thresholds libfranka's examples use (10-20 N m),
# several times the identified dry friction (0.2-0.7 N m per joint).
#
# One deviation from the Panda study: Baxter's w2 carries the lumped hand
# with an inertia of 9e-4 kg m^2 about its axis, and the discrete plant
# applies friction explicitly; the Panda's joint-7 law (slope 1.46 N m s/rad
# at rest) would reverse w2's velocity within a step (the plant refuses
# it, naming plant.joint_friction.phi2). So "identified" is the Panda's
# identified law (Gaz et al. 2019) on joints 1-6 and none on w2, written
# out here. Results on Baxter answer the same question for Baxter's
# dynamics with the Panda's friction levels; they are a dry run of the
# Panda study, not its result.
description: "Baxter, Panda friction on joints 1-6: false compliance and pulse detection over friction x sensors x remedies"
base:
  file: baxter_admittance
  scenario: baxter_admittance
  overrides: {preset: study, final_time: 4.0, transient: 1.0}
method: grid
seed: 28
wall_time_limit: 600
parameters:
  external_torque:
    values:
      - null
      - {a: [0.0], b: [0.0, 0.0, 0.0, 2.577, 0.0, 0.0, 0.0], t_on: 2.0, t_off: 2.5}
    labels: [free_space, pulse]
  plant.joint_friction:
    values:
      - null
      - {model: gaz_sigmoid,
         phi1: [0.54615, 0.87224, 0.64068, 1.2794, 0.83904, 0.30301, 0.0],
         phi2: [5.1181, 9.0657, 10.136, 5.5903, 8.3469, 17.133, 10.336],
         phi3: [0.039533, 0.025882, -0.04607, 0.036194, 0.026226, -0.021047, 0.0035526]}
      - {model: gaz_sigmoid, scale: 1.5,
         phi1: [0.54615, 0.87224, 0.64068, 1.2794, 0.83904, 0.30301, 0.0],
         phi2: [5.1181, 9.0657, 10.136, 5.5903, 8.3469, 17.133, 10.336],
         phi3: [0.039533, 0.025882, -0.04607, 0.036194, 0.026226, -0.021047, 0.0035526]}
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
      - {model: gaz_sigmoid,
         phi1: [0.54615, 0.87224, 0.64068, 1.2794, 0.83904, 0.30301, 0.0],
         phi2: [5.1181, 9.0657, 10.136, 5.5903, 8.3469, 17.133, 10.336],
         phi3: [0.039533, 0.025882, -0.04607, 0.036194, 0.026226, -0.021047, 0.0035526]}
      - {model: gaz_sigmoid, scale: 1.3,
         phi1: [0.54615, 0.87224, 0.64068, 1.2794, 0.83904, 0.30301, 0.0],
         phi2: [5.1181, 9.0657, 10.136, 5.5903, 8.3469, 17.133, 10.336],
         phi3: [0.039533, 0.025882, -0.04607, 0.036194, 0.026226, -0.021047, 0.0035526]}
    labels: [none, identified, identified_x1.3]
  admittance.dead_band:
    values: [0.0, 0.5, 1.0]
    labels: [none, "0.5", "1.0"]
metrics: [observer_error.max_abs, observer_error.rms, desired_deviation.max_abs,
          pulse.peak_estimate, pulse.estimate_ratio, pulse.rise_delay, pulse.deflection,
          tracking_error.rms]
