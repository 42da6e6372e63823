"""The sensor models against their closed forms, and their effect in the
closed loop: encoder steps, the filtered finite difference, the delay of
exactly N periods, seeded noise, and the bad input."""

import numpy as np
import pytest

from drake_admittance.config.scenario_file import load_scenario
from drake_admittance.diagram.simulate import simulate
from drake_admittance.runs.run import build
from drake_admittance.sensors.chain import velocity_filter

H = 0.001


def _run(sensors, extra="", name="baxter_admittance", final_time=0.2):
    text = (f"{{preset: study, final_time: {final_time}, transient: 0.0, log_period: {H}, "
            f"external_torque: null, sensors: {sensors}{extra}}}")
    _, scenario = load_scenario(name, None, text)
    handles = build(scenario)
    return handles, simulate(handles, final_time=scenario.final_time,
                             simulator_config=scenario.simulator)


def test_velocity_filter_is_the_filtered_finite_difference():
    n, cutoff = 2, 50.0
    system = velocity_filter(n, H, cutoff)
    context = system.CreateDefaultContext()
    alpha = np.exp(-2 * np.pi * cutoff * H)
    rng = np.random.default_rng(3)
    q_prev, v_prev = rng.normal(size=n), rng.normal(size=n)
    context.SetDiscreteState(np.concatenate([q_prev, v_prev]))
    for _ in range(5):
        q = q_prev + rng.normal(scale=1e-3, size=n)
        system.get_input_port().FixValue(context, q)
        expected = alpha * v_prev + (1 - alpha) * (q - q_prev) / H
        # (rounding: the difference of positions of order 1 over h)
        np.testing.assert_allclose(system.get_output_port().Eval(context), expected,
                                   rtol=0, atol=1e-12)
        update = system.EvalUniquePeriodicDiscreteUpdate(context).get_vector().CopyToVector()
        np.testing.assert_allclose(update, np.concatenate([q, expected]), rtol=0,
                                   atol=1e-12)
        context.SetDiscreteState(update)
        q_prev, v_prev = q, expected


def test_encoders_quantize_the_measured_positions_in_steps_of_a_tick():
    ticks = 4096
    handles, log = _run(f"{{encoder_ticks_per_revolution: [{ticks}]}}")
    q, q_m = log.signals["q"], log.signals["q_measured"]
    step = 2 * np.pi / ticks
    # Every measured value is a whole number of ticks, the true value
    # rounded down (within a tick below it).
    np.testing.assert_allclose(q_m / step, np.round(q_m / step), atol=1e-6)
    assert np.all(q - q_m >= -1e-12) and np.all(q - q_m < step)
    # s0 sweeps many ticks; it moves only by whole ticks.
    jumps = np.diff(q_m[:, 0])
    moved = jumps[np.abs(jumps) > 1e-12]
    assert moved.size > 10
    np.testing.assert_allclose(np.abs(moved) / step, np.round(np.abs(moved) / step), atol=1e-6)
    # The true velocity is measured exactly without a velocity model.
    np.testing.assert_array_equal(log.signals["v_measured"], log.signals["v"])


def _run_continuous_plant(sensors, final_time):
    text = (f"{{final_time: {final_time}, transient: 0.0, log_period: {H}, "
            f"external_torque: null, sensors: {sensors}}}")
    _, scenario = load_scenario("baxter_admittance", None, text)
    return None, simulate(build(scenario), final_time=final_time,
                          simulator_config=scenario.simulator)


@pytest.mark.parametrize("periods, plant", [(1, "discrete"), (3, "discrete"),
                                            (2, "continuous")])
def test_delay_shifts_the_applied_torque_by_exactly_n_periods(periods, plant):
    """On the discrete plant of study mode and on the continuous one under
    the sampled controller."""
    run = _run if plant == "discrete" else _run_continuous_plant
    _, log = run(f"{{delay_periods: {periods}}}", final_time=0.05 if periods == 2 else 0.1)
    sent, applied = log.signals["tau_sent"], log.signals["tau_applied"]
    np.testing.assert_array_equal(applied[periods:], sent[:-periods])
    # and not by one period less or more.
    for shift in (periods - 1, periods + 1):
        count = len(sent) - shift
        assert np.abs(applied[shift:] - sent[:count]).max() > 1e-3, shift
    # The first N periods apply zero: no torque was sent before the start.
    np.testing.assert_array_equal(applied[:periods], 0.0)


def test_same_seed_gives_identical_logs_and_another_seed_different_ones():
    noisy = ("{position_noise_std: [1e-5], torque_noise_std: [0.05], "
             "velocity: {source: finite_difference, cutoff_hz: 100.0}, seed: %d}")
    _, first = _run(noisy % 4, final_time=0.05)
    _, again = _run(noisy % 4, final_time=0.05)
    _, other = _run(noisy % 5, final_time=0.05)
    for name in ("q", "q_measured", "v_measured", "tau_measured", "tau_ext_hat"):
        np.testing.assert_array_equal(first.signals[name], again.signals[name])
        assert np.abs(first.signals[name] - other.signals[name]).max() > 0, name
    # The noise has the stated spread (a draw every period).
    noise = first.signals["tau_measured"] - first.signals["tau_applied"]
    assert 0.03 < noise[1:].std() < 0.07


def test_a_sweep_gives_each_run_its_own_noise_seed_unless_the_spec_sets_it():
    """The runs of a sweep over a scenario with sensors draw their noise
    seed from their own generator (SeedSequence(seed).spawn), recorded in
    their override; a spec that sets sensors.seed keeps it."""
    from drake_admittance.studies.spec import parse_spec
    from drake_admittance.studies.sweep import prepare

    base = ("base: {file: baxter_admittance, overrides: {preset: study, final_time: 0.1, "
            "transient: 0.0, sensors: {encoder_ticks_per_revolution: [16384]}}}\n"
            "replicas: 3\nseed: %d\n")
    params = "parameters: {observer.K_p: {values: [20.0]}}\n"
    _, a = prepare(parse_spec(base % 5 + params))
    _, b = prepare(parse_spec(base % 5 + params))
    _, c = prepare(parse_spec(base % 6 + params))
    seeds = [r.scenario.sensors.seed for r in a]
    assert len(set(seeds)) == 3 and [r.override["sensors"]["seed"] for r in a] == seeds
    assert seeds == [r.scenario.sensors.seed for r in b] != [r.scenario.sensors.seed for r in c]
    fixed = "parameters: {sensors.seed: {values: [4, 9]}}\n"
    _, d = prepare(parse_spec(base % 5 + fixed))
    assert sorted({r.scenario.sensors.seed for r in d}) == [4, 9]
