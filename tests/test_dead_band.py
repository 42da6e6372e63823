"""The dead band before the admittance: soft thresholding against its
closed form, in the joint-space and the task-space admittance."""

import numpy as np
import pytest

from drake_admittance.common.validation import validate_config
from drake_admittance.systems.admittance import AdmittanceConfig, JointAdmittance
from drake_admittance.systems.dead_band import dead_band_system, soft_threshold
from drake_admittance.task_space.admittance import TaskSpaceAdmittanceConfig


def _band(levels, x):
    system = dead_band_system(np.asarray(levels, dtype=float))
    context = system.CreateDefaultContext()
    system.get_input_port().FixValue(context, np.asarray(x, dtype=float))
    return system.get_output_port().Eval(context)


def test_dead_band_zeroes_below_its_level_and_subtracts_it_above():
    levels = np.array([1.0, 0.5, 2.0])
    np.testing.assert_array_equal(_band(levels, [0.9, -0.4, 2.0]), [0.0, 0.0, 0.0])
    np.testing.assert_allclose(_band(levels, [1.5, -0.8, -5.0]), [0.5, -0.3, -3.0],
                               rtol=1e-15)
    np.testing.assert_array_equal(_band([0.0], [-0.3]), [-0.3])
    # Continuous at ±d: the output near the level is near zero, slope ≤ 1.
    for d in levels:
        for side in (-1.0, 1.0):
            for eps in (1e-3, 1e-6, 1e-9):
                below = soft_threshold(side * (d - eps), d)
                above = soft_threshold(side * (d + eps), d)
                assert below == 0.0 and abs(above) <= eps * (1 + 1e-6)
    x = np.linspace(-4, 4, 4001)
    y = soft_threshold(x, 1.0)
    assert np.abs(np.diff(y)).max() <= np.diff(x).max() * (1 + 1e-12)
    np.testing.assert_allclose(_band([1.0] * 5, x[:5]), y[:5], rtol=1e-15)


def test_joint_admittance_is_fed_the_banded_estimate():
    """The K form: e = K_d⁻¹ sign(τ̂) max(|τ̂| − d, 0)."""
    config = AdmittanceConfig(form="K", K_d=[20.0], dead_band=[1.0, 3.0])
    system = JointAdmittance(2, config)
    context = system.CreateDefaultContext()
    for name in ("q_d", "v_d", "a_d"):
        system.GetInputPort(name).FixValue(context, np.zeros(2))
    system.GetInputPort("tau_ext_hat").FixValue(context, np.array([4.0, -2.0]))
    np.testing.assert_allclose(system.GetOutputPort("q_r").Eval(context), [3.0 / 20.0, 0.0],
                               rtol=1e-15)
    plain = JointAdmittance(2, AdmittanceConfig(form="K", K_d=[20.0]))
    assert not plain.HasSubsystemNamed("dead_band") and system.HasSubsystemNamed("dead_band")


@pytest.mark.parametrize("config, n, message", [
    (AdmittanceConfig(dead_band=[-0.1]), 7, r"^admittance\.dead_band: must be >= 0"),
    (AdmittanceConfig(dead_band=[1.0, 2.0]), 7,
     r"^admittance\.dead_band: needs 1 or 7 entries"),
    (TaskSpaceAdmittanceConfig(dead_band=[1.0, 2.0]), 7,
     r"^admittance\.dead_band: needs 1 or 3 entries"),
    (TaskSpaceAdmittanceConfig(wrench="full", dead_band=[1.0, 2.0, 3.0]), 7,
     r"^admittance\.dead_band: needs 1 or 6 entries"),
    (TaskSpaceAdmittanceConfig(dead_band=[-1.0]), 7, r"^admittance\.dead_band: must be >= 0"),
])
def test_bad_dead_band_names_the_field(config, n, message):
    with pytest.raises(ValueError, match=message):
        validate_config(config, n, "admittance")


def test_task_space_dead_band_on_the_wrench_estimate():
    from drake_admittance.config.scenario_file import load_scenario
    from drake_admittance.diagram.simulate import simulate
    from drake_admittance.runs.run import build
    text = ("{preset: study, final_time: 0.05, transient: 0.0, "
            "admittance: !TaskSpaceAdmittanceConfig {dead_band: [1000.0]}}")
    _, scenario = load_scenario("baxter_wall_contact", "baxter_task_space_admittance", text)
    handles = build(scenario)
    admittance = handles.systems["admittance"]
    assert admittance.HasSubsystemNamed("dead_band")
    log = simulate(handles, final_time=scenario.final_time, simulator_config=scenario.simulator)
    # A band wider than any estimate: x_r stays x_d.
    np.testing.assert_allclose(log.signals["x_r"], log.signals["x_d"], atol=1e-9)


def test_dead_band_runs_on_the_continuous_plant():
    """baxter_admittance on its continuous plant, 0.05 s: a band wider than
    any estimate keeps q_r = q_d exactly."""
    from drake_admittance.config.scenario_file import load_scenario
    from drake_admittance.diagram.simulate import simulate
    from drake_admittance.runs.run import build
    _, scenario = load_scenario("baxter_admittance", None,
                                "{final_time: 0.05, transient: 0.0, "
                                "admittance: {dead_band: [100.0]}}")
    log = simulate(build(scenario), final_time=scenario.final_time,
                   simulator_config=scenario.simulator)
    assert log.num_steps > 0
    np.testing.assert_array_equal(log.signals["q_r"], log.signals["q_d"])
