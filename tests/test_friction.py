"""Joint friction: the laws against their closed forms, the plant's and the
observer's use of them, and the matched compensation in closed loop."""

import numpy as np
import pytest

from drake_admittance.common.validation import validate_config
from drake_admittance.config.scenario_file import load_scenario
from drake_admittance.diagram.build import DiagramConfig, build_diagram
from drake_admittance.diagram.simulate import simulate
from drake_admittance.friction.joint_friction import (
    FrictionLaw,
    JointFrictionConfig,
    friction_system,
)
from drake_admittance.runs.run import build
from drake_admittance.systems.momentum_observer import MomentumObserverConfig

# Gaz et al. 2019 (RA-L), the published code's constants, written out here
# independently of the preset.
PHI1 = [0.54615, 0.87224, 0.64068, 1.2794, 0.83904, 0.30301, 0.56489]
PHI2 = [5.1181, 9.0657, 10.136, 5.5903, 8.3469, 17.133, 10.336]
PHI3 = [0.039533, 0.025882, -0.04607, 0.036194, 0.026226, -0.021047, 0.0035526]
# The three-digit values usually quoted.
PHI1_3 = [0.546, 0.872, 0.641, 1.279, 0.839, 0.303, 0.565]
PHI2_3 = [5.12, 9.07, 10.14, 5.59, 8.35, 17.13, 10.34]
PHI3_3 = [0.040, 0.026, -0.046, 0.036, 0.026, -0.021, 0.0036]


def _system_output(config, n, v):
    system = friction_system(config, n)
    context = system.CreateDefaultContext()
    system.get_input_port().FixValue(context, np.concatenate([np.zeros(n), v]))
    return system.get_output_port().Eval(context)


def test_coulomb_viscous_law_against_its_closed_form():
    config = JointFrictionConfig(coulomb=[0.5, 1.0], viscous=[0.1, 0.0],
                                 stribeck_level=[0.0, 0.4], stribeck_velocity=[0.05, 0.1],
                                 regularization_velocity=0.001, scale=1.5)
    law = FrictionLaw(config, 2)
    for v in (np.array([0.3, 0.3]), np.array([-0.3, -0.3]), np.array([0.05, -0.08])):
        expected = 1.5 * np.array([
            0.5 * np.tanh(v[0] / 0.001) + 0.1 * v[0],
            (1.0 + 0.4 * np.exp(-(v[1] / 0.1) ** 2)) * np.tanh(v[1] / 0.001)])
        np.testing.assert_allclose(law(v), expected, rtol=1e-14)
        # The plant receives −τ_f, from the state's velocity half.
        np.testing.assert_allclose(_system_output(config, 2, v), -expected, rtol=1e-12)
    # Odd, zero at rest, the Coulomb level plus viscous far from rest.
    v = np.array([0.7, -0.2])
    np.testing.assert_allclose(law(-v), -law(v), rtol=1e-14)
    np.testing.assert_array_equal(law(np.zeros(2)), np.zeros(2))
    np.testing.assert_allclose(law(np.array([2.0, 2.0])), 1.5 * np.array([0.7, 1.0]),
                               rtol=1e-9)
    # The static level F_c + F_s just above the regularization velocity.
    np.testing.assert_allclose(law(np.array([0.0, 0.01]))[1], 1.5 * 1.4, rtol=5e-3)


def test_gaz_sigmoid_preset_is_the_published_panda_law():
    config = JointFrictionConfig(model="gaz_sigmoid", preset="panda_gaz2019")
    law = FrictionLaw(config, 7)
    p1, p2, p3 = (np.array(a) for a in (PHI1, PHI2, PHI3))
    for value in (-1.0, -0.1, 0.0, 0.02, 0.5, 2.0):
        v = np.full(7, value)
        expected = p1 / (1 + np.exp(-p2 * (v + p3))) - p1 / (1 + np.exp(-p2 * p3))
        np.testing.assert_allclose(law(v), expected, rtol=1e-14, atol=1e-15)
        np.testing.assert_allclose(_system_output(config, 7, v), -expected, rtol=1e-12,
                                   atol=1e-15)
        # The quoted three-digit values give the same law within their rounding.
        q1, q2, q3 = (np.array(a) for a in (PHI1_3, PHI2_3, PHI3_3))
        rounded = q1 / (1 + np.exp(-q2 * (v + q3))) - q1 / (1 + np.exp(-q2 * q3))
        assert np.abs(rounded - expected).max() < 5e-3
    np.testing.assert_array_equal(law(np.zeros(7)), np.zeros(7))
    # Opposes motion, and saturates at φ1 (1 − σ(φ2 φ3)) and −φ1 σ(φ2 φ3):
    # 0.2-0.7 N·m of dry friction per joint.
    assert np.all(law(np.full(7, 0.5)) > 0) and np.all(law(np.full(7, -0.5)) < 0)
    sigma = 1 / (1 + np.exp(-p2 * p3))
    np.testing.assert_allclose(law(np.full(7, 20.0)), p1 * (1 - sigma), rtol=1e-12)
    np.testing.assert_allclose(law(np.full(7, -20.0)), -p1 * sigma, rtol=1e-12)
    scaled = FrictionLaw(JointFrictionConfig(model="gaz_sigmoid", preset="panda_gaz2019",
                                             scale=1.3), 7)
    np.testing.assert_allclose(scaled(np.full(7, 0.3)), 1.3 * law(np.full(7, 0.3)), rtol=1e-14)
    explicit = FrictionLaw(JointFrictionConfig(model="gaz_sigmoid", phi1=PHI1, phi2=PHI2,
                                               phi3=PHI3), 7)
    np.testing.assert_array_equal(explicit(np.full(7, 0.3)), law(np.full(7, 0.3)))


@pytest.mark.parametrize("config, message", [
    (JointFrictionConfig(coulomb=[-0.1]), r"^plant\.joint_friction\.coulomb: must be >= 0"),
    (JointFrictionConfig(viscous=[0.1, 0.2, 0.3]), r"^plant\.joint_friction\.viscous: needs 1"),
    (JointFrictionConfig(stribeck_velocity=[0.0]),
     r"^plant\.joint_friction\.stribeck_velocity: must be > 0"),
    (JointFrictionConfig(regularization_velocity=-1e-3),
     r"^plant\.joint_friction\.regularization_velocity: must be > 0"),
    (JointFrictionConfig(model="gaz_sigmoid", preset="panda"),
     r"^plant\.joint_friction\.preset: must be one of"),
    (JointFrictionConfig(model="gaz_sigmoid", preset="panda_gaz2019"),
     r"^plant\.joint_friction\.preset: panda_gaz2019 has 7 joints, the robot has 2"),
    (JointFrictionConfig(model="gaz_sigmoid", phi1=[-0.5]),
     r"^plant\.joint_friction\.phi1: must be >= 0"),
    (JointFrictionConfig(scale=-1.0), r"^plant\.joint_friction\.scale: must be >= 0"),
])
def test_bad_friction_names_the_field(config, message):
    with pytest.raises(ValueError, match=message):
        validate_config(config, 2, "plant.joint_friction")


def test_plant_friction_enters_the_applied_force_not_the_external_torque():
    """A joint moving in free space with gravity compensation and no
    command: the plant decelerates by −τ_f/M, and tau_ext stays zero."""
    config = DiagramConfig()
    config.plant.robot = "planar"
    config.plant.joint_friction = JointFrictionConfig(coulomb=[0.3], viscous=[0.2])
    config.v0 = [0.4, -0.4]
    handles = build_diagram(config)
    context = handles.diagram.CreateDefaultContext()
    handles.initialize(context)
    plant = handles.plant.plant
    plant_context = plant.GetMyContextFromRoot(context)
    force = plant.get_applied_generalized_force_input_port().Eval(plant_context)
    v = np.array([0.4, -0.4])
    np.testing.assert_allclose(force, -(0.3 * np.tanh(v / 0.01) + 0.2 * v), rtol=1e-12)
    np.testing.assert_array_equal(handles.plant.tau_ext_output.Eval(
        handles.plant.tau_ext_output.get_system().GetMyContextFromRoot(context)), np.zeros(2))


def test_discrete_plant_refuses_a_law_too_steep_for_its_step():
    config = DiagramConfig()
    config.plant.time_step = 0.001
    config.control_period = 0.001
    # Baxter's w2 (M_jj ≈ 9e-4 kg·m²) against 0.5 N·m at 0.01 rad/s.
    config.plant.joint_friction = JointFrictionConfig(coulomb=[0.5])
    with pytest.raises(ValueError, match=r"^plant\.joint_friction\.regularization_velocity: "
                                         r"on the discrete plant .* joint left_w2"):
        build_diagram(config)


def test_observer_friction_model_is_added_to_its_damping(baxter_model):
    from drake_admittance.systems.momentum_observer import MomentumObserver
    law = JointFrictionConfig(model="gaz_sigmoid", preset="panda_gaz2019", scale=1.3)
    plain = MomentumObserver(baxter_model, MomentumObserverConfig())
    with_law = MomentumObserver(baxter_model, MomentumObserverConfig(friction=law))
    v = np.linspace(-0.6, 0.6, 7)
    np.testing.assert_allclose(with_law.friction(v) - plain.friction(v),
                               FrictionLaw(law, 7)(v), rtol=1e-12, atol=1e-15)


def _free_space(text):
    base = ("{preset: study, external_torque: null, final_time: 1.0, transient: 0.0, ")
    _, scenario = load_scenario("baxter_admittance", None, base + text + "}")
    log = simulate(build(scenario), final_time=scenario.final_time,
                   simulator_config=scenario.simulator)
    window = log.signals["t"] >= 0.5
    return np.abs(log.signals["tau_ext_hat"][window]).max(axis=0)


def test_matched_friction_model_removes_the_false_estimate():
    """baxter_admittance in free space (no external torque), study mode,
    K_p = 20 /s, over [0.5, 1] s: s0 moves at up to 0.5 rad/s through a
    Coulomb level of 2 N·m. Without a friction model the observer reports
    at least that level as external torque; with the matched model its
    false estimate stays within twice the frictionless one (0.012 N·m
    measured; 0.018 with the matched model)."""
    law = "{coulomb: [2.0, 2.0, 2.0, 2.0, 0.2, 0.2, 0.0], viscous: [0.5]}"
    frictionless = _free_space("observer: {K_p: [20.0]}")
    unmodelled = _free_space(f"plant: {{joint_friction: {law}}}, observer: {{K_p: [20.0]}}")
    matched = _free_space(f"plant: {{joint_friction: {law}}}, "
                          f"observer: {{K_p: [20.0], friction: {law}}}")
    assert unmodelled[0] >= 2.0, unmodelled
    assert matched.max() <= 2.0 * frictionless.max(), (matched, frictionless)
    assert frictionless.max() < 0.05


def test_friction_on_the_continuous_plant_decelerates_a_coasting_arm():
    """The planar arm coasting at 0.4 rad/s with no command (PD gains zero,
    no gravity in its horizontal plane), 0.2 s on the continuous plant
    under the error-controlled integrator: each joint loses velocity as
    M q̈ = −τ_f, against a free arm that keeps coasting."""
    from drake_admittance.controllers.pd_gravity import PdGravityConfig
    config = DiagramConfig()
    config.plant.robot = "planar"
    config.controller = PdGravityConfig(kp=[0.0], kd=[0.0])
    config.observer = MomentumObserverConfig()
    config.v0 = [0.4, 0.0]
    final = {}
    for name, law in (("free", None), ("friction", JointFrictionConfig(coulomb=[0.05]))):
        config.plant.joint_friction = law
        handles = build_diagram(config)
        log = simulate(handles, final_time=0.2)
        final[name] = log.signals["v"][-1]
    # The free arm turns rigidly at 0.4 rad/s. Coulomb 0.05 N·m on joint 1
    # against its inertia M_11 = 0.305 kg·m² takes 0.05·0.2/0.305 = 0.033
    # rad/s in 0.2 s (measured 0.0333; joint 2, dragged along, takes part).
    np.testing.assert_allclose(final["free"], [0.4, 0.0], atol=1e-9)
    assert 0.028 < final["free"][0] - final["friction"][0] < 0.038, final
