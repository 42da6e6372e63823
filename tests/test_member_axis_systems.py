"""The momentum observer, the external torque and the saturation compensator
on a member axis: each at K = 3 with different numbers per member against
three K = 1 instances of the same class, through the output ports, the
time derivatives and successive discrete updates.

Tolerances: the external torque's operations are the same elementwise ones
for K = 1 and K = 3, so it is compared exactly. The observer's nominal
terms of K members come from one plant whose block-diagonal mass matrix,
bias and gravity terms, and the batched products D_k q̇_k, round
differently from a single robot's, and the compensator's norms and dot
products sum per member with einsum: both are compared to 1e-12 of each
signal's scale (RTOL)."""

import numpy as np
import pytest
from member_axis_helpers import (
    H,
    N,
    close,
    member,
    member_state,
    nominal_models,
    update,
)

from drake_admittance.friction.joint_friction import JointFrictionConfig
from drake_admittance.plant.robot_plant import BAXTER
from drake_admittance.systems.external_torque import (
    ConstantTorque,
    ExternalTorqueSource,
    LinearStateTorque,
    SinusoidalTorque,
)
from drake_admittance.systems.momentum_observer import MomentumObserver, MomentumObserverConfig
from drake_admittance.systems.saturation_compensator import (
    SaturationCompensator,
    SaturationCompensatorConfig,
)

K = 3


@pytest.fixture(scope="module")
def models():
    return nominal_models()


def _plant_state(rng) -> np.ndarray:
    """x [2KN] of the K members, member 1 at rest."""
    q = np.array(BAXTER.q0) + rng.uniform(-0.3, 0.3, (K, N))
    v = rng.uniform(-1.0, 1.0, (K, N))
    v[1] = 0.0
    return np.concatenate([q, v]).reshape(-1)


def _friction_law(model: str, k: int) -> JointFrictionConfig:
    if model == "coulomb_viscous":
        # Member 2 without a Stribeck bump, the others with their own.
        return JointFrictionConfig(coulomb=[0.2 + 0.1 * k], viscous=[0.05 * k],
                                   stribeck_level=[0.0 if k == 2 else 0.1 + 0.05 * k],
                                   stribeck_velocity=[0.05 + 0.02 * k],
                                   regularization_velocity=0.01 * (k + 1), scale=1.0 + 0.1 * k)
    return JointFrictionConfig(model="gaz_sigmoid", phi1=[0.5 + 0.1 * k], phi2=[5.0 + k],
                               phi3=[0.03 - 0.02 * k], scale=1.0 - 0.1 * k)


def _observer_configs(mode: str, coulomb: bool, law: str | None):
    return [MomentumObserverConfig(
        K_p=[3.2 + k, 5.0, 2.0 + 0.5 * k, 3.0, 4.0, 1.0 + k, 2.5],
        coulomb_friction=[0.3 * k if coulomb else 0.0],
        coulomb_velocity_scale=0.01 * (k + 1), coriolis_transpose=mode,
        friction=_friction_law(law, k) if law else None) for k in range(K)]


def _observers(models, configs, sample_period=0.0, hold=False):
    singles_model, batched_model = models
    singles = [MomentumObserver(m, c, sample_period=sample_period, hold_applied_torque=hold)
               for m, c in zip(singles_model, configs, strict=True)]
    batched = MomentumObserver(batched_model, configs, sample_period=sample_period,
                               hold_applied_torque=hold)
    assert batched.num_members == K and singles[0].num_members == 1
    return singles, batched


def _fix_observer_inputs(singles, contexts, batched, context, rng) -> np.ndarray:
    x = _plant_state(rng)
    tau = rng.uniform(-5, 5, K * N)
    batched.GetInputPort("x").FixValue(context, x)
    batched.GetInputPort("tau_applied").FixValue(context, tau)
    for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
        s.GetInputPort("x").FixValue(c, member_state(x, k, K))
        s.GetInputPort("tau_applied").FixValue(c, member(tau, k))
    return x


@pytest.mark.parametrize("law", [None, "coulomb_viscous", "gaz_sigmoid"])
def test_continuous_observer_of_three_members_equals_three_observers(models, law):
    """Output τ̂_ext and the derivatives dp̂/dt at an observer state away
    from p̂ = p, so that the residual is not zero."""
    configs = _observer_configs("central_difference", coulomb=True, law=law)
    singles, batched = _observers(models, configs)
    contexts = [s.CreateDefaultContext() for s in singles]
    context = batched.CreateDefaultContext()
    rng = np.random.default_rng(10)
    for _ in range(3):
        x = _fix_observer_inputs(singles, contexts, batched, context, rng)
        p_hat = batched.momentum(x) + rng.uniform(-0.5, 0.5, (K, N))
        context.SetContinuousState(p_hat.reshape(-1))
        for k, c in enumerate(contexts):
            c.SetContinuousState(p_hat[k])
        estimate = batched.GetOutputPort("tau_ext_hat").Eval(context)
        derivatives = batched.EvalTimeDerivatives(context).CopyToVector()
        for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
            close(member(estimate, k), s.GetOutputPort("tau_ext_hat").Eval(c))
            close(member(derivatives, k), s.EvalTimeDerivatives(c).CopyToVector())
            close(batched.p_hat(context)[k], s.p_hat(c))
        assert np.abs(estimate).max() > 0.1


# (coriolis_transpose, hold_applied_torque, Coulomb friction, friction law)
SAMPLED_OPTIONS = [
    ("central_difference", False, True, None),
    ("central_difference", True, False, "gaz_sigmoid"),
    ("sample_difference", False, True, "coulomb_viscous"),
    ("sample_difference", True, True, "gaz_sigmoid"),
    ("sample_difference", True, False, None),
]


@pytest.mark.parametrize("mode, hold, coulomb, law", SAMPLED_OPTIONS)
def test_sampled_observer_of_three_members_equals_three_observers(models, mode, hold,
                                                                   coulomb, law):
    """Six successive sampling events, one of them 1.5 h after the last
    (eq. (23) over a period other than h), new inputs before each: the
    published r_k and p̂(t_k) of every member."""
    configs = _observer_configs(mode, coulomb, law)
    singles, batched = _observers(models, configs, sample_period=H, hold=hold)
    contexts = [s.CreateDefaultContext() for s in singles]
    context = batched.CreateDefaultContext()
    rng = np.random.default_rng(11)
    x0 = _fix_observer_inputs(singles, contexts, batched, context, rng)
    batched.set_initial_momentum(context, x0)
    for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
        s.set_initial_momentum(c, member_state(x0, k, K))
    estimates = []
    for t in np.array([1.0, 2.0, 3.5, 4.5, 5.5, 6.5]) * H:
        for c in contexts + [context]:
            c.SetTime(t)
        _fix_observer_inputs(singles, contexts, batched, context, rng)
        update(batched, context)
        for s, c in zip(singles, contexts, strict=True):
            update(s, c)
        estimate = batched.GetOutputPort("tau_ext_hat").Eval(context)
        p_hat = batched.p_hat(context)
        for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
            close(member(estimate, k), s.GetOutputPort("tau_ext_hat").Eval(c))
            close(p_hat[k], s.p_hat(c))
        estimates.append(estimate)
    assert np.abs(estimates[-1]).max() > 0.01
    assert not np.array_equal(estimates[-1], estimates[-2])


def test_an_observer_of_one_config_or_a_list_of_one_is_the_same(models):
    singles_model, _ = models
    config = _observer_configs("sample_difference", True, "coulomb_viscous")[0]
    one = MomentumObserver(singles_model[0], config, sample_period=H)
    listed = MomentumObserver(singles_model[0], [config], sample_period=H)
    rng = np.random.default_rng(12)
    x = member_state(_plant_state(rng), 0, K)
    contexts = [one.CreateDefaultContext(), listed.CreateDefaultContext()]
    for system, c in zip((one, listed), contexts, strict=True):
        system.GetInputPort("x").FixValue(c, x)
        system.GetInputPort("tau_applied").FixValue(c, np.ones(N))
        system.set_initial_momentum(c, x)
        c.SetTime(H)
        update(system, c)
    for group in range(2):
        np.testing.assert_array_equal(contexts[0].get_discrete_state(group).value(),
                                      contexts[1].get_discrete_state(group).value())
    assert np.abs(contexts[0].get_discrete_state(1).value()).max() > 0


def test_members_of_an_observer_share_its_structure(models):
    _, batched_model = models
    configs = _observer_configs("sample_difference", True, "coulomb_viscous")
    mixed = [configs[0], configs[1],
             MomentumObserverConfig(coriolis_transpose="central_difference")]
    with pytest.raises(ValueError, match=r"^observer\.coriolis_transpose: must be the same"):
        MomentumObserver(batched_model, mixed, sample_period=H)
    configs[2].friction = None
    with pytest.raises(ValueError, match=r"^observer\.friction: must be the same"):
        MomentumObserver(batched_model, configs, sample_period=H)
    configs[2].friction = _friction_law("gaz_sigmoid", 2)
    with pytest.raises(ValueError, match=r"^observer\.friction\.model: must be the same"):
        MomentumObserver(batched_model, configs, sample_period=H)
    with pytest.raises(ValueError, match=r"^observer: 2 configs for 3 members"):
        MomentumObserver(batched_model, configs[:2], sample_period=H)


def _torque_configs(kind: str):
    """Member k's window [0.1 k, 0.1 k + 0.15); member 2's never closes."""
    windows = [(0.1 * k, 0.1 * k + 0.15 if k < 2 else float("inf")) for k in range(K)]
    if kind == "linear":
        return [LinearStateTorque(a=[0.3 + k], b=[0.2 * k, 0.1, 0.0, 0.3, 0.2, 0.1, -0.4],
                                  t_on=on, t_off=off) for k, (on, off) in enumerate(windows)]
    if kind == "constant":
        return [ConstantTorque(value=[1.0 + k, -2.0, 0.5 * k, 0.0, 3.0, -1.0, 2.0],
                               t_on=on, t_off=off) for k, (on, off) in enumerate(windows)]
    return [SinusoidalTorque(amplitude=[1.0 + k], frequency=[2.0 + k, 3.0, 4.0, 5.0, 6.0,
                                                                7.0, 8.0 + k],
                             t_on=on, t_off=off) for k, (on, off) in enumerate(windows)]


@pytest.mark.parametrize("kind", ["linear", "constant", "sinusoidal"])
def test_external_torque_of_three_members_equals_three_sources(kind):
    """Before every window, in one member's, in two, after some closed."""
    configs = _torque_configs(kind)
    singles = [ExternalTorqueSource(N, c) for c in configs]
    batched = ExternalTorqueSource(N, configs)
    assert batched.num_members == K
    context = batched.CreateDefaultContext()
    contexts = [s.CreateDefaultContext() for s in singles]
    x = np.random.default_rng(13).uniform(-1, 1, 2 * K * N)
    batched.get_input_port().FixValue(context, x)
    for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
        s.get_input_port().FixValue(c, member_state(x, k, K))
    acting = []
    for t in (0.0, 0.05, 0.12, 0.2, 0.26, 0.4, 3.0):
        for c in contexts + [context]:
            c.SetTime(t)
        tau = batched.get_output_port().Eval(context)
        for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
            np.testing.assert_array_equal(member(tau, k), s.get_output_port().Eval(c))
        acting.append([bool(np.any(member(tau, k) != 0)) for k in range(K)])
    assert acting[2] == [True, True, False] and acting[-1] == [False, False, True]


def test_members_of_an_external_torque_share_its_kind():
    configs = [LinearStateTorque(), ConstantTorque(), LinearStateTorque()]
    with pytest.raises(ValueError, match=r"^external_torque: must be the same"):
        ExternalTorqueSource(N, configs)


def _compensator_configs(law: str):
    return [SaturationCompensatorConfig(law=law, K_xi=[25.0 - 5 * k, 0.0, 3.0 * k, 1.0, 0.0,
                                                       2.0, 4.0],
                                        mu=0.05 * (k + 1), boundary_fraction=0.2 + 0.1 * k,
                                        return_rate=1000.0 - 200.0 * k) for k in range(K)]


@pytest.mark.parametrize("law", ["paper", "paper_literal", "anti_windup"])
def test_compensator_of_three_members_equals_three_compensators(law):
    """ξ̇ and the output ξ with member 0 at ξ = 0, member 1 in the band
    where the outward motion fades and member 2 outside the ball, and then
    the members swapped between the regimes."""
    configs = _compensator_configs(law)
    singles = [SaturationCompensator(N, c) for c in configs]
    batched = SaturationCompensator(N, configs)
    assert batched.num_members == K
    context = batched.CreateDefaultContext()
    contexts = [s.CreateDefaultContext() for s in singles]
    rng = np.random.default_rng(14)
    mu = np.array([c.mu for c in configs])
    for radii in ([0.0, 0.9, 1.5], [1.5, 0.0, 0.95], [0.5, 1.2, 0.85]):
        direction = rng.normal(size=(K, N))
        xi = direction / np.linalg.norm(direction, axis=1)[:, None] * (
            np.array(radii) * mu)[:, None]
        e_v, delta_tau = rng.uniform(-1, 1, (K, N)), rng.uniform(-10, 10, (K, N))
        context.SetContinuousState(xi.reshape(-1))
        batched.GetInputPort("e_v").FixValue(context, e_v.reshape(-1))
        batched.GetInputPort("delta_tau").FixValue(context, delta_tau.reshape(-1))
        derivatives = batched.EvalTimeDerivatives(context).CopyToVector()
        output = batched.GetOutputPort("xi").Eval(context)
        for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
            c.SetContinuousState(xi[k])
            s.GetInputPort("e_v").FixValue(c, e_v[k])
            s.GetInputPort("delta_tau").FixValue(c, delta_tau[k])
            close(member(derivatives, k), s.EvalTimeDerivatives(c).CopyToVector())
            np.testing.assert_array_equal(member(output, k), s.GetOutputPort("xi").Eval(c))
        assert np.abs(derivatives).max() > 1.0


def test_members_of_a_compensator_share_its_law():
    configs = _compensator_configs("paper")
    configs[1].law = "anti_windup"
    with pytest.raises(ValueError, match=r"^compensator\.law: must be the same"):
        SaturationCompensator(N, configs)


@pytest.mark.parametrize("model", ["coulomb_viscous", "gaz_sigmoid"])
def test_friction_law_of_three_members_equals_three_laws(model):
    """Elementwise operations only: exact."""
    from drake_admittance.friction.joint_friction import FrictionLaw

    configs = [_friction_law(model, k) for k in range(K)]
    v = np.random.default_rng(15).uniform(-0.3, 0.3, (K, N))
    batched = FrictionLaw(configs, N)(v)
    for k, c in enumerate(configs):
        np.testing.assert_array_equal(batched[k], FrictionLaw(c, N)(v[k]))
    assert not np.array_equal(batched[0], batched[1])
    configs[1] = _friction_law("gaz_sigmoid" if model == "coulomb_viscous" else
                               "coulomb_viscous", 1)
    with pytest.raises(ValueError, match=r"^observer\.friction\.model: must be the same"):
        FrictionLaw(configs, N, where="observer.friction")
