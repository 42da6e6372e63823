"""Study mode: the per-period weight update, the discrete-time plant and the
``study`` preset, each against the default it replaces."""

import numpy as np
import pytest

from drake_admittance.config.scenario_file import load_scenario
from drake_admittance.controllers.adaptive_nn import AdaptiveNNConfig, AdaptiveNNController
from drake_admittance.diagram.simulate import simulate
from drake_admittance.runs.run import build

H = 0.001


def _controller(n=2, **kwargs):
    limits = (np.full(n, -np.pi), np.full(n, np.pi))
    config = AdaptiveNNConfig(K=[10.0, 7.0], K_v=[5.0, 6.0], K_s=[2.0, 1.5],
                              boundary_width=[0.05, 0.2], **kwargs)
    config.D.delta = [15.0, 0.0]  # δ = 0 on a row: the a = 0 limit of the solution
    config.C.theta = [0.02, 0.05]
    return AdaptiveNNController(n, config, limits, sample_period=H)


def _fix(system, context, seed, n=2):
    rng = np.random.default_rng(seed)
    values = {"q_r": rng.uniform(-1, 1, n), "v_r": rng.uniform(-1, 1, n),
              "a_r": rng.uniform(-1, 1, n), "x": rng.uniform(-1, 1, 2 * n),
              "tau_ext_hat": rng.uniform(-1, 1, n), "xi": rng.uniform(-0.1, 0.1, n)}
    for name, value in values.items():
        system.GetInputPort(name).FixValue(context, value)


def _forcing_and_rates(controller, context):
    """F and a = Θδ per weight from eqs. (31)-(32) written out entry by entry."""
    n, m = 2, controller.num_nodes
    e = controller.errors(context)
    S = controller.features_q(e["q"])
    S_C = controller.features_qv(np.concatenate([e["q"], e["v"]]))
    theta = {"D": [0.01, 0.01], "C": [0.02, 0.05], "G": [0.01, 0.01]}
    delta = {"D": [15.0, 0.0], "C": [15.0, 15.0], "G": [15.0, 15.0]}
    F_D, F_C, F_G = np.zeros((n, n, m)), np.zeros((n, n, m)), np.zeros((n, m))
    a_D, a_C, a_G = np.zeros((n, n, m)), np.zeros((n, n, m)), np.zeros((n, m))
    for i in range(n):
        F_G[i] = theta["G"][i] * S * e["e_v"][i]
        a_G[i] = theta["G"][i] * delta["G"][i]
        for j in range(n):
            F_D[i, j] = theta["D"][i] * S * e["alpha_dot"][j] * e["e_v"][i]
            F_C[i, j] = theta["C"][i] * S_C * e["alpha"][j] * e["e_v"][i]
            a_D[i, j] = theta["D"][i] * delta["D"][i]
            a_C[i, j] = theta["C"][i] * delta["C"][i]
    pack = lambda *arrays: np.concatenate([a.ravel() for a in arrays])  # noqa: E731
    return pack(F_D, F_C, F_G), pack(a_D, a_C, a_G)


def test_per_period_weights_are_the_exact_solution_of_the_update_laws():
    controller = _controller(weight_update="per_period")
    context = controller.CreateDefaultContext()
    assert context.num_continuous_states() == 0
    _fix(controller, context, 1)
    controller.initialize_sample(context)  # Ŵ(0) = 0, F_0 held
    F0, a = _forcing_and_rates(controller, context)
    # Within the first period: ŵ(t) = (1 − e^{−a t})/a F_0 (t F_0 where a = 0).
    for t in (0.0, 0.4 * H, H):
        context.SetTime(t)
        gain = np.where(a > 0, -np.expm1(-a * t) / np.where(a > 0, a, 1.0), t)
        np.testing.assert_allclose(np.concatenate([w.ravel() for w in
                                                   controller.weights(context)]),
                                   gain * F0, rtol=1e-12, atol=1e-300)
    norms = controller.GetOutputPort("weights_norm").Eval(context)
    assert norms[0] > 0 and np.all(np.isfinite(norms))
    # The next sample starts from Ŵ(t_1) and holds the new forcing.
    w1 = np.concatenate([w.ravel() for w in controller.weights(context)])
    _fix(controller, context, 2)
    context.SetDiscreteState(controller.EvalUniquePeriodicDiscreteUpdate(context))
    F1, _ = _forcing_and_rates(controller, context)
    context.SetTime(2 * H)
    expected = np.exp(-a * H) * w1 + np.where(
        a > 0, -np.expm1(-a * H) / np.where(a > 0, a, 1.0), H) * F1
    np.testing.assert_allclose(np.concatenate([w.ravel() for w in controller.weights(context)]),
                               expected, rtol=1e-12, atol=1e-300)


def test_per_period_torque_equals_the_continuous_default_at_equal_weights():
    per_period = _controller(weight_update="per_period")
    default = _controller()
    cp, cd = per_period.CreateDefaultContext(), default.CreateDefaultContext()
    _fix(per_period, cp, 3)
    _fix(default, cd, 3)
    per_period.initialize_sample(cp)
    # Advance the per-period weights by one period, give the default the same.
    cp.SetTime(H)
    w = np.concatenate([x.ravel() for x in per_period.weights(cp)])
    cd.SetTime(H)
    cd.SetContinuousState(w)
    _fix(per_period, cp, 4)
    _fix(default, cd, 4)
    cp.SetDiscreteState(per_period.EvalUniquePeriodicDiscreteUpdate(cp))
    cd.SetDiscreteState(default.EvalUniquePeriodicDiscreteUpdate(cd))
    np.testing.assert_allclose(per_period.GetOutputPort("tau").Eval(cp),
                               default.GetOutputPort("tau").Eval(cd), rtol=1e-13)


def test_per_period_needs_a_sampled_controller():
    from drake_admittance import DiagramConfig, MomentumObserverConfig, PlantConfig

    def config(**controller):
        return DiagramConfig(plant=PlantConfig(robot="planar"),
                             controller=AdaptiveNNConfig(**controller))

    with pytest.raises(ValueError, match=r"^controller\.weight_update: per_period needs"):
        config(weight_update="per_period").validate()
    with pytest.raises(ValueError, match=r"^controller\.weight_update: must be one of"):
        config(weight_update="exact").validate()
    sampled = config(weight_update="per_period")
    sampled.control_period = H
    sampled.validate()
    observer = config()
    observer.observer = MomentumObserverConfig(coriolis_transpose="sample_difference")
    with pytest.raises(ValueError, match=r"^observer\.coriolis_transpose: sample_difference"):
        observer.validate()


def _run(name, override, final_time):
    _, scenario = load_scenario(name, name, override)
    return simulate(build(scenario), final_time=final_time,
                    simulator_config=scenario.simulator)


def test_per_period_closed_loop_matches_the_continuous_default():
    """baxter_nn_tracking over 2 s: joint positions and weight norms of the
    per-period update against the continuous default, both at the shipped
    accuracy (the integrator's error on the weights is all that differs)."""
    default = _run("baxter_nn_tracking", "", 2.0)
    exact = _run("baxter_nn_tracking", "{controller: {weight_update: per_period}}", 2.0)
    assert np.abs(exact.signals["q"] - default.signals["q"]).max() < 1e-9
    w_default = default.signals["weights_norm"]
    assert np.abs(exact.signals["weights_norm"] - w_default).max() < 1e-9 * np.abs(
        w_default).max()
    assert np.abs(w_default[-1]).max() > 0  # the networks did learn


def test_discrete_plant_tracks_like_the_continuous_one():
    """baxter_nn_tracking over 1 s on the SAP plant at 1 ms: the plant's
    state is discrete, nothing is left for the integrator, and the joints
    stay within the discrete plant's first-order step error of the
    continuous plant (2e-4 rad on s0, moving at 0.5 rad/s). A command
    applied one period late (the held τ_{k-1} instead of τ_k) would
    deviate by about 6e-4 rad there."""
    default = _run("baxter_nn_tracking", "", 1.0)
    _, scenario = load_scenario("baxter_nn_tracking", None, "{preset: study}")
    handles = build(scenario)
    assert handles.plant.plant.time_step() == 0.001
    assert handles.systems["controller"].direct_output
    discrete = simulate(handles, final_time=1.0, simulator_config=scenario.simulator)
    assert discrete.num_steps == 0
    deviation = np.abs(discrete.signals["q"] - default.signals["q"]).max(axis=0)
    assert deviation[0] < 3e-4 and deviation[1:].max() < 5e-5, deviation
    assert deviation[0] > 1e-6  # a different model, not the same run
    # The observer integrates with the torque the plant applied: its
    # estimate of a zero external torque stays that of the default (the
    # torque of the neighbouring period would shift it by about K_p h τ_a,
    # 0.08 N·m on s1).
    assert np.abs(discrete.signals["tau_ext_hat"] - default.signals["tau_ext_hat"]).max() < 1e-3


def test_discrete_plant_applies_the_command_of_its_own_sample():
    """At every t_k the discrete plant reads τ_k, the torque the
    controller's sampling event computes at t_k (and holds)."""
    from pydrake.systems.analysis import Simulator

    _, scenario = load_scenario("baxter_nn_tracking", None, "{preset: study}")
    handles = build(scenario)
    simulator = Simulator(handles.diagram)
    context = simulator.get_mutable_context()
    handles.initialize(context)
    simulator.Initialize()
    controller = handles.systems["controller"]
    plant = handles.plant.plant
    for k in (1, 2, 7):
        simulator.AdvanceTo(k * H)  # before the events at t_k
        actuation = plant.get_actuation_input_port(handles.plant.model_instance).Eval(
            plant.GetMyContextFromRoot(context))
        gravity = handles.nominal.gravity(
            plant.GetPositions(plant.GetMyContextFromRoot(context)))
        held_tau = controller.EvalUniquePeriodicDiscreteUpdate(
            controller.GetMyContextFromRoot(context)).get_vector(1).value()
        np.testing.assert_allclose(actuation, held_tau + gravity, rtol=1e-12, atol=1e-12)


def test_discrete_plant_contact_parameters():
    from pydrake.geometry import GeometrySet, Role
    from pydrake.systems.framework import DiagramBuilder

    from drake_admittance.plant.robot_plant import ContactConfig, PlantConfig, add_robot_plant

    _, scenario = load_scenario("baxter_wall_contact", "baxter_wall_tracking")
    config = scenario.plant
    config.time_step = 0.001
    config.contact = ContactConfig(point_stiffness=2.0e4, relaxation_time=0.01)
    handles = add_robot_plant(DiagramBuilder(), config)
    inspector = handles.scene_graph.model_inspector()
    ids = inspector.GetGeometryIds(GeometrySet(inspector.GetAllGeometryIds()), Role.kProximity)
    assert len(ids) > 1
    for geometry in ids:
        props = inspector.GetProximityProperties(geometry)
        # Drake sums the pair's relaxation times and combines stiffness in series.
        assert props.GetProperty("material", "relaxation_time") == 0.005
        assert props.GetProperty("material", "point_contact_stiffness") == 4.0e4
    with pytest.raises(ValueError, match=r"^plant\.time_step: must be a number, got nan"):
        PlantConfig(time_step=float("nan")).validate()
    with pytest.raises(ValueError, match=r"^plant\.time_step: must be >= 0"):
        PlantConfig(time_step=-0.001).validate()


def test_study_preset_expands_into_the_scenario_and_its_record():
    from drake_admittance.config.scenario_file import dump_scenario

    _, scenario = load_scenario("baxter_admittance", None, "{preset: study}")
    assert scenario.preset == ""
    assert scenario.controller.weight_update == "per_period"
    assert scenario.plant.time_step == scenario.control_period == 0.001
    assert scenario.observer.coriolis_transpose == "sample_difference"
    text = dump_scenario(scenario, "s")
    assert "weight_update: per_period" in text and "time_step: 0.001" in text
    assert "coriolis_transpose: sample_difference" in text
    _, shipped = load_scenario("baxter_admittance")
    assert shipped.plant.time_step == 0.0
    assert shipped.controller.weight_update == "continuous"


@pytest.mark.parametrize("text,expected", [
    ("{preset: fast}", "--scenario-text: preset: unknown preset 'fast'; valid: study"),
    ("{control_period: 0.0, preset: study}",
     "--scenario-text: preset: study needs a sampled controller (control_period > 0)"),
    ("{control_period: 0.0, controller: {weight_update: per_period}}",
     "--scenario-text: controller.weight_update: per_period needs a sampled controller"),
    ("{plant: {time_step: -0.001}}", "--scenario-text: plant.time_step: must be >= 0"),
])
def test_study_mode_bad_input_is_one_line_naming_the_field(tmp_path, capsys, text, expected):
    from drake_admittance.cli import main

    out = tmp_path / "out"
    code = main(["run", "baxter_admittance", "--scenario-text", text, "--out", str(out),
                 "--no-figures"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and expected in err[0], err
    assert err[0].startswith("drake-admittance: error: ")
    assert not out.exists()


def test_sample_difference_of_mass_matrices_against_autodiff():
    """Cᵀ q̇ from the mass matrices of two samples 1 ms apart, along a smooth
    trajectory of all seven joints, against automatic differentiation: its
    error stays a small part of the sampled observer's own, the change of
    the held model terms g over one period."""
    from drake_admittance.plant.nominal_model import NominalModel
    from drake_admittance.plant.robot_plant import BAXTER, PlantConfig, make_nominal_plant

    model = NominalModel(make_nominal_plant(PlantConfig()), BAXTER)
    q0 = np.array(BAXTER.q0)
    A = np.array([0.5, 0.2, 0.3, 0.2, 0.4, 0.3, 0.5])
    w = np.array([1.0, 1.3, 0.7, 1.9, 2.3, 1.1, 3.0])

    def q(t):
        return q0 + A * np.sin(w * t)

    def v(t):
        return A * w * np.cos(w * t)

    def g(t):  # Cᵀq̇ − G by automatic differentiation
        return model.kinetic_energy_gradient(q(t), v(t)) - model.gravity(q(t))

    for t in (0.3, 1.0, 2.2, 4.0):
        p, g_sampled, D = model.sample_terms(q(t), v(t), model.mass_matrix(q(t - H)), H)
        np.testing.assert_allclose(D, model.mass_matrix(q(t)), rtol=1e-14)
        np.testing.assert_allclose(p, D @ v(t), rtol=1e-14)
        # Cᵀq̇ of the sampled terms (they are Cᵀq̇ − G − Bq̇).
        coriolis_t = g_sampled + model.gravity(q(t)) + model.damping * v(t)
        error = np.abs(coriolis_t - model.kinetic_energy_gradient(q(t), v(t))).max()
        hold = np.abs(g(t + H) - g(t)).max()
        assert error < 0.1 * hold, (t, error, hold)
        assert error > 1e-8  # a first-order difference, not the exact term


def test_sample_terms_are_the_separate_model_terms(baxter_model):
    """NominalModel.sample_terms (mass matrix and one inverse dynamics with
    the force elements) against the mass matrices, bias term, gravity and
    damping computed one by one: the same p, Cᵀq̇ − G − Bq̇ and D."""
    m = baxter_model
    rng = np.random.default_rng(5)
    for _ in range(4):
        x = np.concatenate([rng.uniform(-1, 1, m.n), rng.uniform(-2, 2, m.n)])
        q, v = x[:m.n], x[m.n:]
        D_previous = m.mass_matrix(q - H * v)
        D = m.mass_matrix(q)
        g = ((D - D_previous) @ v) / H - m.coriolis(q, v) - m.gravity(q) - m.damping * v
        p_fast, g_fast, D_fast = m.sample_terms(q, v, D_previous, H)
        np.testing.assert_allclose(D_fast, D, rtol=1e-14)
        np.testing.assert_allclose(p_fast, D @ v, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(g_fast, g, rtol=1e-11, atol=1e-10 * np.abs(g).max())


def test_sample_difference_observer_tracks_the_central_one():
    """The sampled observer with the sample difference, on baxter_admittance
    over 1 s: the estimate stays within 1e-3 N·m of the central difference's
    (both of a zero external torque), and the option needs a sampled
    observer."""

    central = _run("baxter_admittance", "", 1.0)
    sampled = _run("baxter_admittance",
                   "{observer: !MomentumObserverConfig {coriolis_transpose: sample_difference}}",
                   1.0)
    difference = np.abs(sampled.signals["tau_ext_hat"] - central.signals["tau_ext_hat"]).max()
    assert 0 < difference < 1e-3


def test_compensator_integrates_the_held_command_on_a_discrete_plant():
    """baxter_saturation_paper in study mode: the continuous compensator's
    Δτ is that of the held τ_k at every time of the period, the end of
    the period included, where the plant's command is already τ_{k+1}."""
    from pydrake.systems.analysis import Simulator

    _, scenario = load_scenario("baxter_saturation", "baxter_saturation_paper",
                                "{preset: study}")
    handles = build(scenario)
    simulator = Simulator(handles.diagram)
    context = simulator.get_mutable_context()
    handles.initialize(context)
    simulator.Initialize()
    controller, compensator = handles.systems["controller"], handles.systems["compensator"]
    lower, upper = scenario.saturation.limits(7)
    saw_saturation = False
    for t in np.arange(1, 400) * 0.0025:  # mid-period and sample times
        simulator.AdvanceTo(t)
        c = controller.GetMyContextFromRoot(context)
        held = controller.GetOutputPort("tau_held").Eval(c)
        expected = np.clip(held, lower, upper) - held
        saw_saturation |= bool(np.any(expected != 0))
        delta_tau = compensator.GetInputPort("delta_tau").Eval(
            compensator.GetMyContextFromRoot(context))
        np.testing.assert_array_equal(delta_tau, expected)
    assert saw_saturation


def test_task_space_admittance_leaves_the_integrator_nothing_on_a_discrete_plant():
    """baxter_task_space_admittance: eq. (8) is the continuous LinearSystem
    by default and its discrete-time exact solution in study mode, where
    the diagram then has no continuous state and the run no integrator
    step; the preset also selects the IK's closed form."""
    from drake_admittance.task_space.admittance import TaskSpaceAdmittance

    for text, period in (("", 0.0), ("{preset: study}", H)):
        _, scenario = load_scenario("baxter_wall_contact", "baxter_task_space_admittance", text)
        handles = build(scenario)
        model = handles.systems["admittance"].GetSubsystemByName("task_admittance")
        assert isinstance(model, TaskSpaceAdmittance) and model.sample_period == period
        assert scenario.admittance.ik_solver == ("interior_closed_form" if period else "qp")
        assert model.CreateDefaultContext().num_continuous_states() == (6 if period == 0 else 0)
    assert handles.diagram.CreateDefaultContext().num_continuous_states() == 0
    run = simulate(handles, final_time=0.05, simulator_config=scenario.simulator)
    assert run.num_steps == 0
    assert np.all(np.isfinite(run.signals["q"]))
