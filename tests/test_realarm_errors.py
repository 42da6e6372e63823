"""Bad input of joint friction, sensors, the delay and the dead band: exit
2 and one line naming the field, no traceback."""

import pytest

from cli_helpers import one_line, run_main

QUICK = "final_time: 0.05, transient: 0"
BAXTER = "baxter_admittance"
PLANAR = "planar_saturation_comparison"


@pytest.mark.parametrize("file,text,expected", [
    (BAXTER, "{plant: {joint_friction: {coulomb: [-0.5]}}}",
     "--scenario-text: plant.joint_friction.coulomb: must be >= 0"),
    (BAXTER, "{plant: {joint_friction: {stribeck_velocity: [-0.05]}}}",
     "--scenario-text: plant.joint_friction.stribeck_velocity: must be > 0"),
    (BAXTER, "{plant: {joint_friction: {regularization_velocity: 0.0}}}",
     "--scenario-text: plant.joint_friction.regularization_velocity: must be > 0"),
    (BAXTER, "{plant: {joint_friction: {model: gaz_sigmoid, preset: franka}}}",
     "--scenario-text: plant.joint_friction.preset: must be one of , panda_gaz2019"),
    (PLANAR, "{plant: {joint_friction: {model: gaz_sigmoid, preset: panda_gaz2019}}}",
     "--scenario-text: plant.joint_friction.preset: panda_gaz2019 has 7 joints"),
    (BAXTER, "{plant: {joint_friction: {model: stick_slip}}}",
     "--scenario-text: plant.joint_friction.model: must be one of coulomb_viscous, gaz_sigmoid"),
    (BAXTER, "{observer: !MomentumObserverConfig {friction: {viscous: [-1.0]}}}",
     "--scenario-text: observer.friction.viscous: must be >= 0"),
    (BAXTER, "{observer: !MomentumObserverConfig {friction: {scale: -1.3}}}",
     "--scenario-text: observer.friction.scale: must be >= 0"),
    (BAXTER, "{sensors: {velocity: {source: finite_difference, cutoff_hz: -100.0}}}",
     "--scenario-text: sensors.velocity.cutoff_hz: must be > 0"),
    (BAXTER, "{sensors: {velocity: {source: estimated}}}",
     "--scenario-text: sensors.velocity.source: must be one of finite_difference, truth"),
    (BAXTER, "{sensors: {encoder_ticks_per_revolution: [0]}}",
     "--scenario-text: sensors.encoder_ticks_per_revolution: must be > 0"),
    (BAXTER, "{sensors: {encoder_ticks_per_revolution: [4096.5]}}",
     "--scenario-text: sensors.encoder_ticks_per_revolution[0]: expected an integer"),
    (BAXTER, "{sensors: {encoder_ticks_per_revolution: [4096, 4096]}}",
     "--scenario-text: sensors.encoder_ticks_per_revolution: needs 1 or 7 entries"),
    (BAXTER, "{sensors: {delay_periods: 1.5}}",
     "--scenario-text: sensors.delay_periods: expected an integer"),
    (BAXTER, "{sensors: {delay_periods: -1}}",
     "--scenario-text: sensors.delay_periods: must be >= 0"),
    (BAXTER, "{control_period: 0.0, sensors: {delay_periods: 1}}",
     "--scenario-text: sensors.delay_periods: the sensor models and the delay sample at the "
     "control period, so they need a sampled controller (control_period > 0)"),
    (BAXTER, "{control_period: 0.0, sensors: {}}",
     "--scenario-text: sensors: the sensor models and the delay sample"),
    (BAXTER, "{sensors: {position_noise_std: [-1e-4]}}",
     "--scenario-text: sensors.position_noise_std: must be >= 0"),
    (BAXTER, "{sensors: {torque_noise_std: [0.1, -0.1, 0, 0, 0, 0, 0]}}",
     "--scenario-text: sensors.torque_noise_std: must be >= 0"),
    (BAXTER, "{admittance: {dead_band: [-1.0]}}",
     "--scenario-text: admittance.dead_band: must be >= 0"),
    (BAXTER, "{admittance: {dead_band: [1.0, 2.0]}}",
     "--scenario-text: admittance.dead_band: needs 1 or 7 entries"),
])
def test_bad_realism_input_is_one_line_naming_the_field(tmp_path, file, text, expected):
    out = tmp_path / "out"
    code, err = run_main(["run", file, "--scenario-text", f"{{{QUICK}, " + text[1:],
                          "--out", out, "--no-figures"])
    assert code == 2
    line = one_line(err)
    assert expected in line, line
    assert not out.exists()
