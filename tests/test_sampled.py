"""The sampled-data mode (``control_period`` > 0): what is held, what is not,
and that the sampled loop tends to the continuous one as the period shrinks."""

import numpy as np
import pytest
from pydrake.systems.framework import LeafSystem

from drake_admittance.controllers.adaptive_impedance import AdaptiveImpedanceConfig
from drake_admittance.controllers.adaptive_nn import AdaptiveNNConfig, AdaptiveNNController
from drake_admittance.controllers.computed_torque import ComputedTorqueConfig
from drake_admittance.controllers.pd_gravity import PdGravityConfig
from drake_admittance.diagram.build import DiagramConfig, GroundTruthObserver, build_diagram
from drake_admittance.diagram.simulate import simulate
from drake_admittance.plant.robot_plant import PlantConfig
from drake_admittance.runs.stability import sampled_loop_warnings
from drake_admittance.systems.admittance import AdmittanceConfig, JointAdmittance
from drake_admittance.systems.gravity_compensation import GravityCompensation
from drake_admittance.systems.momentum_observer import MomentumObserver, MomentumObserverConfig
from drake_admittance.systems.saturation import SaturationConfig
from drake_admittance.systems.saturation_compensator import SaturationCompensatorConfig
from drake_admittance.systems.trajectory import SinusoidTerm, TrajectoryConfig

H = 0.001
RNG = np.random.default_rng(77)


def inputs(n, seed):
    rng = np.random.default_rng(seed)
    return {
        "q_r": rng.uniform(-1, 1, n), "v_r": rng.uniform(-1, 1, n),
        "a_r": rng.uniform(-1, 1, n), "x": rng.uniform(-1, 1, 2 * n),
        "tau_ext_hat": rng.uniform(-1, 1, n), "xi": rng.uniform(-0.1, 0.1, n),
    }


def fix(system, context, values):
    for name, value in values.items():
        system.GetInputPort(name).FixValue(context, value)


def apply_sample(system, context):
    """Performs the periodic sampling event on ``context`` (as the simulator does)."""
    context.SetDiscreteState(system.EvalUniquePeriodicDiscreteUpdate(context))


def nn_pair(n, **kwargs):
    limits = (np.full(n, -np.pi), np.full(n, np.pi))
    config = AdaptiveNNConfig(K=[10.0, 7.0], K_v=[5.0, 6.0], K_s=[2.0, 1.5],
                              boundary_width=[0.05, 0.2], **kwargs)
    return (AdaptiveNNController(n, config, limits, sample_period=H),
            AdaptiveNNController(n, config, limits))


def test_sampled_controller_holds_torque_and_update_law_forcing():
    n = 2
    sampled, continuous = nn_pair(n)
    cs, cc = sampled.CreateDefaultContext(), continuous.CreateDefaultContext()
    w = RNG.normal(size=cs.get_continuous_state_vector().size())
    cs.SetContinuousState(w)
    cc.SetContinuousState(w)
    first, second = inputs(n, 1), inputs(n, 2)
    fix(sampled, cs, first)
    fix(continuous, cc, first)
    sampled.initialize_sample(cs)
    tau_first = continuous.GetOutputPort("tau").Eval(cc).copy()
    dw_first = continuous.EvalTimeDerivatives(cc).CopyToVector()
    e_v_first = continuous.GetOutputPort("e_v").Eval(cc).copy()
    np.testing.assert_allclose(sampled.GetOutputPort("tau").Eval(cs), tau_first, atol=1e-13)
    np.testing.assert_allclose(sampled.EvalTimeDerivatives(cs).CopyToVector(), dw_first,
                               atol=1e-14)

    # New inputs between samples change nothing the law uses but the weights.
    fix(sampled, cs, second)
    np.testing.assert_allclose(sampled.GetOutputPort("tau").Eval(cs), tau_first, atol=1e-13)
    np.testing.assert_allclose(sampled.GetOutputPort("e_v").Eval(cs), e_v_first, atol=1e-14)
    np.testing.assert_allclose(sampled.EvalTimeDerivatives(cs).CopyToVector(), dw_first,
                               atol=1e-14)
    # The weights still evolve: dŴ/dt = F_k − Θδ Ŵ with the held forcing F_k.
    w2 = RNG.normal(size=w.size)
    cs.SetContinuousState(w2)
    cc.SetContinuousState(w2)
    np.testing.assert_allclose(sampled.EvalTimeDerivatives(cs).CopyToVector(),
                               continuous.EvalTimeDerivatives(cc).CopyToVector(), atol=1e-14)

    # The next sample takes the new inputs, with no delay.
    apply_sample(sampled, cs)
    fix(continuous, cc, second)
    np.testing.assert_allclose(sampled.GetOutputPort("tau").Eval(cs),
                               continuous.GetOutputPort("tau").Eval(cc), atol=1e-13)
    np.testing.assert_allclose(sampled.EvalTimeDerivatives(cs).CopyToVector(),
                               continuous.EvalTimeDerivatives(cc).CopyToVector(), atol=1e-14)


@pytest.mark.parametrize("coriolis_transpose", ["central_difference", "sample_difference"])
def test_sampled_observer_integrates_the_past_period_and_holds_the_residual(
        baxter_model, coriolis_transpose):
    m = baxter_model
    n = m.n
    K_p = np.linspace(1.0, 4.0, n)
    obs = MomentumObserver(m, MomentumObserverConfig(
        K_p=K_p.tolist(), coriolis_transpose=coriolis_transpose), sample_period=H)
    context = obs.CreateDefaultContext()
    assert context.num_continuous_states() == 0
    x_0 = np.concatenate([RNG.uniform(-1, 1, n), RNG.uniform(-2, 2, n)])
    tau = RNG.uniform(-5, 5, n)
    obs.GetInputPort("x").FixValue(context, x_0)
    obs.GetInputPort("tau_applied").FixValue(context, tau)
    obs.set_initial_momentum(context, x_0)
    np.testing.assert_allclose(obs.GetOutputPort("tau_ext_hat").Eval(context), 0.0, atol=1e-14)

    def terms(x):
        q, v = x[:n], x[n:]
        return (m.mass_matrix(q) @ v,
                m.coriolis_transpose(q, v) - m.gravity(q) - m.damping * v)

    # A sample at t = 0 with p̂ off the momentum; then the one at t = h.
    p_0, g_0 = terms(x_0)
    p_hat_0 = p_0 + RNG.normal(scale=0.1, size=n)
    held = context.get_discrete_state(0).CopyToVector()
    held[:n] = p_hat_0
    context.SetDiscreteState(0, held)
    x_1 = x_0 + RNG.normal(scale=0.05, size=2 * n)
    obs.GetInputPort("x").FixValue(context, x_1)
    context.SetTime(H)
    apply_sample(obs, context)
    # p̂(h) solves dp̂/dt = τ + g_0 + K_p (p_0 − p̂) from p̂_0 (fine explicit steps).
    p_hat, steps = p_hat_0.copy(), 20000
    for _ in range(steps):
        p_hat += (H / steps) * (tau + g_0 + K_p * (p_0 - p_hat))
    np.testing.assert_allclose(obs.p_hat(context), p_hat, atol=1e-9)
    p_1, _ = terms(x_1)
    r_1 = K_p * (p_1 - obs.p_hat(context))
    np.testing.assert_allclose(obs.GetOutputPort("tau_ext_hat").Eval(context), r_1, atol=1e-12)
    # Between samples the estimate stays r_1, whatever x does.
    obs.GetInputPort("x").FixValue(context, x_1 + 0.1)
    context.SetTime(1.5 * H)
    np.testing.assert_allclose(obs.GetOutputPort("tau_ext_hat").Eval(context), r_1, atol=1e-12)
    # The next period integrates from p̂(h) with the model terms of x_1: the
    # central difference, or the backward one from D(q_0).
    q_1, v_1 = x_1[:n], x_1[n:]
    if coriolis_transpose == "sample_difference":
        D_dot_v = (m.mass_matrix(q_1) - m.mass_matrix(x_0[:n])) @ v_1 / H
        g_1 = D_dot_v - m.coriolis(q_1, v_1) - m.gravity(q_1) - m.damping * v_1
    else:
        g_1 = terms(x_1)[1]
    p_hat_1 = obs.p_hat(context)
    x_2 = x_1 + RNG.normal(scale=0.05, size=2 * n)
    obs.GetInputPort("x").FixValue(context, x_2)
    context.SetTime(2 * H)
    apply_sample(obs, context)
    decay = np.exp(-K_p * H)
    c = (tau + g_1) / K_p
    np.testing.assert_allclose(obs.p_hat(context), p_1 + c + (p_hat_1 - p_1 - c) * decay,
                               rtol=1e-12, atol=1e-12)
    r_2 = K_p * (terms(x_2)[0] - obs.p_hat(context))
    np.testing.assert_allclose(obs.GetOutputPort("tau_ext_hat").Eval(context), r_2, atol=1e-12)


# An over-damped, a critically damped and an under-damped joint.
ADMITTANCE = {"M_d": [1.0, 1.0, 5.0], "C_d": [10.0, 4.0, 10.0], "K_d": [4.0, 4.0, 20.0]}


def continuous_admittance_solution(form, x_0, tau, dt):
    """The continuous JointAdmittance's outputs after dt under a constant τ̂,
    integrated at tight accuracy."""
    from pydrake.systems.analysis import Simulator

    system = JointAdmittance(3, AdmittanceConfig(form=form, **ADMITTANCE))
    context = system.CreateDefaultContext()
    fix(system, context, {"q_d": np.zeros(3), "v_d": np.zeros(3), "a_d": np.zeros(3),
                          "tau_ext_hat": tau})
    context.SetContinuousState(x_0)
    simulator = Simulator(system, context)
    simulator.get_mutable_integrator().set_target_accuracy(1e-12)
    simulator.AdvanceTo(dt)
    return [system.GetOutputPort(k).Eval(context) for k in ("q_r", "v_r", "a_r")]


@pytest.mark.parametrize("form", ["MCK", "CK"])
@pytest.mark.parametrize("dt", [0.0, H, 0.37])
def test_sampled_admittance_is_the_closed_form_solution(form, dt):
    # From the held state [x_k, t_k], the outputs at t_k + dt are the exact
    # solution under the present (held) τ̂: here against the continuous model.
    system = JointAdmittance(3, AdmittanceConfig(form=form, **ADMITTANCE), sample_period=H)
    context = system.CreateDefaultContext()
    assert context.num_continuous_states() == 0
    q_d, v_d, a_d, tau = RNG.normal(size=(4, 3))
    fix(system, context, {"q_d": q_d, "v_d": v_d, "a_d": a_d, "tau_ext_hat": tau})
    x_k = RNG.normal(size=6 if form == "MCK" else 3)
    t_k = 2.0
    context.SetDiscreteState(np.concatenate([x_k, [t_k]]))
    context.SetTime(t_k + dt)
    expected = continuous_admittance_solution(form, x_k, tau, dt)
    for name, offset, value in zip(("q_r", "v_r", "a_r"), (q_d, v_d, a_d), expected,
                                   strict=True):
        np.testing.assert_allclose(system.GetOutputPort(name).Eval(context) - offset, value,
                                   rtol=1e-9, atol=1e-11, err_msg=name)
    # The sampling event stores the solution at its time.
    apply_sample(system, context)
    held = context.get_discrete_state_vector().CopyToVector()
    np.testing.assert_allclose(held[-1], t_k + dt)
    np.testing.assert_allclose(held[:3], expected[0], rtol=1e-9, atol=1e-11)
    if form == "MCK":
        np.testing.assert_allclose(held[3:6], expected[1], rtol=1e-9, atol=1e-11)


def test_sampled_admittance_equals_the_continuous_one_under_a_held_input():
    # Both fed one sine held by a zero-order hold at h, over many periods and
    # from a start time that is not zero.
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource, Sine, ZeroOrderHold

    builder = DiagramBuilder()
    sine = builder.AddSystem(Sine(np.array([3.0, -2.0, 5.0]), np.array([7.0, 11.0, 3.0]),
                                  np.zeros(3), 3))
    hold = builder.AddSystem(ZeroOrderHold(H, 3))
    builder.Connect(sine.get_output_port(0), hold.get_input_port())
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(3)))
    pair = []
    for period in (H, 0.0):
        system = builder.AddSystem(JointAdmittance(
            3, AdmittanceConfig(**ADMITTANCE), sample_period=period))
        for name in ("q_d", "v_d", "a_d"):
            builder.Connect(zero.get_output_port(), system.GetInputPort(name))
        builder.Connect(hold.get_output_port(), system.GetInputPort("tau_ext_hat"))
        pair.append(system)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    context.SetTime(0.5)
    simulator = Simulator(diagram, context)
    simulator.get_mutable_integrator().set_target_accuracy(1e-10)
    simulator.Initialize()
    q_r = {}
    for t in (0.5 + 0.2345, 1.5):
        simulator.AdvanceTo(t)
        q_r[t] = [s.GetOutputPort(k).Eval(s.GetMyContextFromRoot(context))
                  for s in pair for k in ("q_r", "v_r", "a_r")]
        assert np.abs(q_r[t][0]).max() > 1e-2
        np.testing.assert_allclose(q_r[t][:3], q_r[t][3:], rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("form", ["MCK", "CK"])
def test_discrete_time_admittance_equals_the_closed_form_at_every_sample(form):
    # Drake's discrete LinearSystem (for a discrete plant) and the closed-form
    # SampledAdmittanceModel, fed one held sine: equal at the sample times,
    # where the plant and the controller read them.
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource, LinearSystem, Sine, ZeroOrderHold

    builder = DiagramBuilder()
    sine = builder.AddSystem(Sine(np.array([3.0, -2.0, 5.0]), np.array([7.0, 11.0, 3.0]),
                                  np.zeros(3), 3))
    hold = builder.AddSystem(ZeroOrderHold(H, 3))
    builder.Connect(sine.get_output_port(0), hold.get_input_port())
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(3)))
    pair = []
    for discrete_time in (True, False):
        system = builder.AddSystem(JointAdmittance(
            3, AdmittanceConfig(form=form, **ADMITTANCE), sample_period=H,
            discrete_time=discrete_time))
        assert system.discrete_time == discrete_time
        for name in ("q_d", "v_d", "a_d"):
            builder.Connect(zero.get_output_port(), system.GetInputPort(name))
        builder.Connect(hold.get_output_port(), system.GetInputPort("tau_ext_hat"))
        pair.append(system)
    assert isinstance(pair[0].GetSubsystemByName("model"), LinearSystem)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    simulator.Initialize()
    for k in (1, 2, 3, 50, 777):
        simulator.AdvanceTo(k * H)  # before the events at t_k
        outputs = [s.GetOutputPort(name).Eval(s.GetMyContextFromRoot(context))
                   for s in pair for name in ("q_r", "v_r", "a_r")]
        if k == 777:
            assert np.abs(outputs[0]).max() > 1e-2
        scale = max(np.abs(x).max() for x in outputs[3:])
        np.testing.assert_allclose(np.concatenate(outputs[:3]), np.concatenate(outputs[3:]),
                                   rtol=0, atol=1e-12 * scale, err_msg=f"k = {k}")


def test_diagram_solves_the_admittance_in_closed_form_when_the_estimate_is_held():
    base = {"plant": PlantConfig(robot="planar"), "gravity_compensation": False,
            "control_period": H, "admittance": AdmittanceConfig()}
    held = build_diagram(DiagramConfig(**base)).systems["admittance"]
    assert held.sample_period == H
    assert held.CreateDefaultContext().num_continuous_states() == 0
    live = build_diagram(DiagramConfig(**base, observer=GroundTruthObserver()))
    assert live.systems["admittance"].sample_period == 0.0
    continuous = build_diagram(DiagramConfig(**{**base, "control_period": 0.0}))
    assert continuous.systems["admittance"].sample_period == 0.0
    assert not held.discrete_time
    discrete = build_diagram(DiagramConfig(**{**base, "plant": PlantConfig(
        robot="planar", time_step=H)})).systems["admittance"]
    assert discrete.sample_period == H and discrete.discrete_time


def test_sampled_gravity_compensation_holds_gravity(baxter_model):
    m = baxter_model
    n = m.n
    system = GravityCompensation(m, sample_period=H)
    context = system.CreateDefaultContext()
    q_k = RNG.uniform(-1, 1, n)
    system.GetInputPort("x").FixValue(context, np.concatenate([q_k, np.zeros(n)]))
    system.initialize_sample(context)
    system.GetInputPort("x").FixValue(context, np.concatenate([q_k + 0.3, np.zeros(n)]))
    tau = RNG.uniform(-1, 1, n)
    system.GetInputPort("tau").FixValue(context, tau)
    np.testing.assert_allclose(system.GetOutputPort("tau_applied").Eval(context),
                               tau + m.gravity(q_k), atol=1e-12)


def test_continuous_gravity_compensation_adds_gravity_now(baxter_model):
    m = baxter_model
    n = m.n
    system = GravityCompensation(m)
    context = system.CreateDefaultContext()
    tau = RNG.uniform(-1, 1, n)
    system.GetInputPort("tau").FixValue(context, tau)
    for _ in range(3):
        x = np.concatenate([RNG.uniform(-1, 1, n), RNG.uniform(-2, 2, n)])
        system.GetInputPort("x").FixValue(context, x)
        np.testing.assert_allclose(system.GetOutputPort("tau_applied").Eval(context),
                                   tau + m.gravity(x[:n]), atol=1e-12)


def planar_tracking(period: float, final_time: float = 2.0) -> dict:
    config = DiagramConfig(
        plant=PlantConfig(robot="planar"),
        trajectory=TrajectoryConfig(offset=[0.0, 0.0],
                                    terms=[SinusoidTerm(amplitude=[0.5, 0.3],
                                                        frequency=[1.0, 1.5])]),
        controller=AdaptiveNNConfig(K_v=[5.0], boundary_width=[0.2]),
        admittance=None,
        gravity_compensation=False,
        q0=[0.1, 0.0],
        control_period=period,
    )
    return simulate(build_diagram(config), final_time=final_time).signals


def test_sampled_loop_tends_to_the_continuous_one():
    reference = planar_tracking(0.0)
    deviation = {}
    for period in (1e-3, 1e-4):
        q = planar_tracking(period)["q"]
        deviation[period] = np.abs(q - reference["q"]).max()
    # A zero-order hold delays the command by h/2 on average: first order in
    # h (measured: 1.7e-4 rad at 1 ms, 1.9e-5 rad at 0.1 ms).
    assert deviation[1e-3] < 5e-4
    assert deviation[1e-4] < deviation[1e-3] / 5
    # And it tracks as well as the continuous loop (1.26e-3 rad in the last second).
    q = planar_tracking(1e-3)
    error = np.abs(q["q"][-200:] - q["q_d"][-200:]).max()
    assert error < 1.05 * np.abs(reference["q"][-200:] - reference["q_d"][-200:]).max()


def test_sampled_baxter_loop_is_not_stiff():
    # Held commands leave the plant's continuous dynamics smooth: the
    # error-controlled integrator takes about one step per control period,
    # even with a boundary layer narrow enough to cost tens of thousands of
    # steps per second in continuous time.
    config = DiagramConfig(
        controller=AdaptiveNNConfig(K_v=[5.0, 6.0, 5.0, 4.0, 1.0, 1.0, 1.0],
                                    boundary_width=[0.05, 0.05, 0.05, 0.05, 0.1, 0.1, 5.0]),
        admittance=None,
        q0=[0.06, -1.0, 1.19, 1.94, -0.67, 1.03, -0.5],
        trajectory=TrajectoryConfig(offset=[0.0, -1.0, 1.19, 1.94, -0.67, 1.03, -0.5],
                                    terms=[SinusoidTerm(amplitude=[0.5, 0, 0, 0, 0, 0, 0])]),
        control_period=H,
    )
    log = simulate(build_diagram(config), final_time=0.5)
    assert log.num_steps <= 1.1 * 0.5 / H
    assert np.abs(log.signals["q"][-1, 0] - log.signals["q_d"][-1, 0]) < 0.02


@pytest.mark.parametrize("eps, violated", [(1e-6, False), (-1e-6, True)])
def test_sampled_loop_warning_boundary(eps, violated):
    # a_1 = h (D⁻¹)_11 (K_v + K_s/φ) = 1e-3 · (1/0.01) · (5 + 2/0.1) · s; s = 0.8 → 2.
    inertia = np.diag([0.01 / 0.8 * (1 + eps), 1.0])
    config = DiagramConfig(
        controller=AdaptiveNNConfig(K_v=[5.0], K_s=[2.0], boundary_width=[0.1]),
        control_period=H,
    )
    warnings = sampled_loop_warnings(config, inertia, ("joint1", "joint2"))
    assert any("sampled loop" in w and "joint1" in w for w in warnings) == violated
    assert not any("joint2" in w for w in warnings)
    config.control_period = 0.0
    assert sampled_loop_warnings(config, inertia, ("joint1", "joint2")) == []


class _HoldingOnly(LeafSystem):
    """A custom controller that is not a ControllerBase: τ = −k q̇."""

    def __init__(self, n):
        super().__init__()
        self._x = self.DeclareVectorInputPort("x", 2 * n)
        self._n = n
        self.DeclareVectorOutputPort(
            "tau", n, lambda c, o: o.SetFromVector(-2.0 * self._x.Eval(c)[self._n:]))
        self.DeclareVectorOutputPort("e_v", n, lambda c, o: o.SetFromVector(np.zeros(n)))


@pytest.mark.parametrize("controller", [
    AdaptiveNNConfig(), AdaptiveImpedanceConfig(), PdGravityConfig(),
    ComputedTorqueConfig(gravity=False),
], ids=lambda c: type(c).__name__)
def test_every_controller_samples_and_holds(controller):
    config = DiagramConfig(plant=PlantConfig(robot="planar"), controller=controller,
                           gravity_compensation=False, control_period=H,
                           compensator=SaturationCompensatorConfig(), log_period=H / 4,
                           trajectory=TrajectoryConfig(terms=[SinusoidTerm(amplitude=[0.5])]),
                           q0=[0.1, 0.0])
    handles = build_diagram(config)
    ctrl = handles.systems["controller"]
    assert ctrl.sample_period == H and ctrl.num_discrete_state_groups() == 3
    log = simulate(handles, final_time=0.05)
    assert log.num_steps <= 1.1 * 0.05 / (H / 4)  # one step between log events
    # The logged command is constant over each period (a log sample at
    # t = k h is published before that instant's sample, so it belongs to
    # the period ending there) and changes from one period to the next.
    t, tau = log.signals["t"], log.signals["tau_cmd"]
    period = np.ceil(t / H - 1e-9) - 1
    same = np.diff(period) == 0
    assert same.sum() > 100
    step = np.abs(np.diff(tau, axis=0)).max(axis=1)
    assert step[same].max() == 0.0
    assert step[~same].max() > 0.0


def test_custom_controller_gets_a_zero_order_hold():
    config = DiagramConfig(plant=PlantConfig(robot="planar"), gravity_compensation=False,
                           control_period=H, v0=[1.0, -0.5], log_period=H / 4,
                           saturation=SaturationConfig(enabled=False))
    handles = build_diagram(config, custom={"controller": _HoldingOnly(2)})
    names = [s.get_name() for s in handles.diagram.GetSystems()]
    assert "control_hold" in names
    log = simulate(handles, final_time=0.02).signals
    # A sample at t in (t_k, t_k+1] (and at t_k+1 itself, published before
    # that instant's update) logs the command held from t_k: −2 q̇(t_k).
    index = np.rint(log["t"] / (H / 4)).astype(int)
    held_from = 4 * (np.ceil(index / 4) - 1).astype(int)
    later = index >= 4
    rows = {i: k for k, i in enumerate(index)}
    expected = -2.0 * log["v"][[rows[i] for i in held_from[later]]]
    np.testing.assert_allclose(log["tau_cmd"][later], expected, rtol=1e-12, atol=1e-15)
    # The joints slow down under the damping command.
    assert np.all(np.abs(log["v"][-1]) < np.abs(log["v"][0]))
