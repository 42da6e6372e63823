"""Short-horizon checks of each claim of the paper, on the shipped scenarios.

Each test asserts what the simulation shows, with a tolerance, whether or not
it agrees with the paper; the README's reproduction table gives the
full-length numbers and says which claims hold.
"""

import numpy as np
import pytest

from drake_admittance.config.scenario_file import (
    apply_override,
    load_scenario,
    resolve_scenario_path,
)
from drake_admittance.diagram.simulate import simulate
from drake_admittance.runs.derived import postprocess
from drake_admittance.runs.run import build


def run(file: str, name: str | None = None, override: str = ""):
    name, scenario = load_scenario(resolve_scenario_path(file), name)
    scenario = apply_override(scenario, override, name)
    handles = build(scenario)
    log = simulate(handles, final_time=scenario.final_time,
                   simulator_config=scenario.simulator)
    return scenario, postprocess(handles, log)


def run_variants(file: str, names, override: str) -> dict:
    return {name: run(file, name, override)[1] for name in names}


def rms(x):
    return np.sqrt(np.mean(np.square(x), axis=0))


def test_iv_a_end_effector_error_within_paper_ranges():
    """Fig. 6: x in (−0.03, 0.04), y in (0.004, 0.008), z in (−0.003, 0.007) m.
    Simulated errors are smaller: the check is that they are inside the
    paper's magnitudes on every axis."""
    _, s = run("baxter_nn_tracking", override="{final_time: 3.0, transient: 1.0}")
    after = s["t"] >= 1.0
    error = (s["p_ee"] - s["p_ee_d"])[after]
    assert np.all(np.abs(error[:, 0]) < 0.04)
    assert np.all(np.abs(error[:, 1]) < 0.008)
    assert np.all(np.abs(error[:, 2]) < 0.007)
    assert rms(s["q_r"][after, 0] - s["q"][after, 0]) < 0.02


@pytest.fixture(scope="module")
def baxter_saturation_runs():
    return run_variants(
        "baxter_saturation",
        ("baxter_saturation_paper", "baxter_saturation_uncompensated"),
        "{final_time: 1.5, transient: 0.0}",
    )


def test_iv_b_limits_bind_and_compensator_stays_on_its_ball(baxter_saturation_runs):
    paper = baxter_saturation_runs["baxter_saturation_paper"]
    # The s0 command exceeds ±2.2 N·m during the start-up transient.
    assert np.abs(paper["tau_cmd"][:, 0]).max() > 2.2
    # s0 turns about the vertical: no gravity torque, so Sat(τ) is what it gets.
    assert np.abs(paper["tau_applied"][:, 0]).max() <= 2.2 + 1e-6
    # ξ engages and stays within the ball of radius μ = 0.05 N·m.
    xi_norm = np.linalg.norm(paper["xi"], axis=1)
    assert xi_norm.max() > 0.04
    assert xi_norm.max() < 0.05 * 1.01


def assert_xi_follows_delta_tau(scenario, s, window=0.1):
    """Eq. (29): Δτ = Sat(τ) − τ, negative while τ exceeds the upper limit.
    Eq. (30) drives ξ by +Δτ (ξ̇ = −K_ξ ξ + Δτ inside the ball, the radial
    terms only bound ‖ξ‖), so wherever Δτ has kept its sign for ``window``
    seconds ξ is non-zero with that sign, on the saturating joint 0."""
    lower, upper = scenario.saturation.limits(s["tau_cmd"].shape[1])
    delta_tau = (np.clip(s["tau_cmd"], lower, upper) - s["tau_cmd"])[:, 0]
    sign = np.sign(delta_tau)
    w = int(round(window / scenario.log_period))
    persisting = np.array([k >= w and sign[k] != 0 and np.all(sign[k - w:k + 1] == sign[k])
                           for k in range(sign.size)])
    assert persisting.sum() >= 20  # the limit binds for a while
    xi = s["xi"][persisting, 0]
    assert np.all(np.abs(xi) > 0.2 * scenario.compensator.mu)
    assert np.all(np.sign(xi) == sign[persisting])


def tau_change_from_xi(scenario, xi):
    """τ(ξ) − τ(0) of the built diagram's controller at the initial state,
    with the compensator's state set to ξ."""
    handles = build(scenario)
    context = handles.diagram.CreateDefaultContext()
    controller, compensator = handles.systems["controller"], handles.systems["compensator"]

    def tau(value):
        compensator.GetMyMutableContextFromRoot(context).SetContinuousState(value)
        handles.initialize(context)  # a sampled controller samples ξ anew
        return controller.GetOutputPort("tau").Eval(
            controller.GetMyContextFromRoot(context)).copy()

    return tau(xi) - tau(np.zeros_like(xi))


def assert_compensation_has_the_sign_of_delta_tau(scenario):
    """Eq. (26) adds +K_v ξ to τ; with ξ of the sign of Δτ (above) the
    compensation moves the command the way Sat(τ) − τ does, back towards
    the limit it exceeds."""
    n = scenario.num_joints
    for value in (-0.8, 0.8):
        xi = np.zeros(n)
        xi[0] = value * scenario.compensator.mu
        change = tau_change_from_xi(scenario, xi)
        K_v = np.broadcast_to(scenario.controller.K_v, (n,))
        np.testing.assert_allclose(change, K_v * xi, rtol=1e-9, atol=1e-12)
        assert np.sign(change[0]) == np.sign(value)


def test_iv_b_compensator_acts_with_the_sign_of_the_saturation_error(baxter_saturation_runs):
    _, scenario = load_scenario("baxter_saturation", "baxter_saturation_paper")
    assert_xi_follows_delta_tau(scenario, baxter_saturation_runs["baxter_saturation_paper"])
    assert_compensation_has_the_sign_of_delta_tau(scenario)


def test_iv_c_reference_yields_and_returns_and_observer_tracks():
    """τ_ext = 0.3 q̇ + 0.2 q from 1 s to 3 s (the scenario's 13–15 s, moved
    earlier): q_r departs in the direction of τ_ext and returns."""
    _, s = run("baxter_admittance", override=(
        "{final_time: 7.0, transient: 0.0, "
        "external_torque: {t_on: 1.0, t_off: 3.0}}"))
    t = s["t"]
    deviation = s["q_r"] - s["q_d"]
    during = (t > 1.0) & (t < 3.0)
    peak = np.abs(deviation[during]).max(axis=0)
    assert peak.max() > 5e-3
    # Before the torque only the sampled (1 kHz) observer's O(h) error moves
    # q_r: measured 4.3e-5 rad, under 1 % of the peak.
    assert np.abs(deviation[t < 1.0]).max() < 0.02 * peak.max()
    # Yield: K_d (q_r − q_d) follows τ̂_ext in sign where the deviation is large.
    big = np.abs(deviation) > 0.5 * peak.max()
    assert np.all(np.sign(deviation[big]) == np.sign(s["tau_ext_hat"][big]))
    assert np.abs(deviation[t > 6.0]).max() < 1e-3
    # The observer is τ_ext through a first-order lag 1/K_p (eq. 24): compare
    # with the logged τ_ext filtered the same way (first-order hold).
    K_p = 3.2
    lagged = np.zeros_like(s["tau_ext"])
    for k in range(1, t.size):
        h = t[k] - t[k - 1]
        a = np.exp(-K_p * h)
        u0, u1 = s["tau_ext"][k - 1], s["tau_ext"][k]
        slope = (u1 - u0) / h
        lagged[k] = a * lagged[k - 1] + (1 - a) * u0 + slope * (h - (1 - a) / K_p)
    scale = np.abs(s["tau_ext"]).max()
    assert np.abs(s["tau_ext_hat"] - lagged).max() < 0.05 * scale


@pytest.fixture(scope="module")
def planar_saturation_runs():
    return run_variants(
        "planar_saturation_comparison",
        ("planar_no_saturation", "planar_saturation_uncompensated",
         "planar_saturation_compensated"),
        "{final_time: 4.0, transient: 0.0}",
    )


def test_iv_d1_saturation_degrades_tracking_and_the_compensator_acts(planar_saturation_runs):
    e = {k: rms(s["q_r"][:, 0] - s["q"][:, 0]) for k, s in planar_saturation_runs.items()}
    assert e["planar_saturation_uncompensated"] > 1.2 * e["planar_no_saturation"]
    compensated = planar_saturation_runs["planar_saturation_compensated"]
    assert np.abs(compensated["tau_applied"][:, 0]).max() <= 1.65 + 1e-9
    _, scenario = load_scenario("planar_saturation_comparison", "planar_saturation_compensated")
    assert_xi_follows_delta_tau(scenario, compensated)
    assert_compensation_has_the_sign_of_delta_tau(scenario)


@pytest.fixture(scope="module")
def planar_collision_runs():
    return run_variants(
        "planar_collision_comparison",
        ("planar_collision_admittance", "planar_collision_impedance",
         "planar_collision_admittance_no_feedforward"),
        "{final_time: 7.0, transient: 0.0}",
    )


def test_iv_d2_contact_torque_by_method(planar_collision_runs):
    """Peak joint-1 contact torque up to 7 s (first contact at 2.7 s): the
    admittance variant without the −τ̂_ext feed-forward presses least; with
    eq. (26) as printed it does not press less than adaptive impedance."""
    peak = {k: np.abs(s["tau_ext"][:, 0]).max() for k, s in planar_collision_runs.items()}
    impedance = peak["planar_collision_impedance"]
    assert impedance > 10.0
    assert peak["planar_collision_admittance_no_feedforward"] < 0.5 * impedance
    assert peak["planar_collision_admittance"] > 0.8 * impedance
    # Only the admittance variants bend the reference.
    for name, s in planar_collision_runs.items():
        bent = np.abs(s["q_r"] - s["q_d"]).max()
        assert (bent > 0.05) == (name != "planar_collision_impedance"), name


def test_baxter_wall_admittance_presses_less_than_tracking():
    runs = run_variants("baxter_wall_contact", ("baxter_wall_admittance", "baxter_wall_tracking"),
                        "{final_time: 5.0, transient: 0.0}")
    peaks = {k: np.linalg.norm(s["tau_ext"], axis=1).max() for k, s in runs.items()}
    assert peaks["baxter_wall_tracking"] > 5.0
    assert peaks["baxter_wall_admittance"] < 0.5 * peaks["baxter_wall_tracking"]
