"""The adaptive NN controller on a member axis: K = 3 members with
different numbers (gains, Θ, δ, RBF boxes, joint limits) against three
K = 1 controllers and against the readable oracle ``adaptive_nn_reference``,
in both weight updates, continuous and sampled, with direct output on and
off; and the fields that must be equal across members."""

import numpy as np
import pytest

from drake_admittance.controllers.adaptive_nn import (
    AdaptiveNNConfig,
    AdaptiveNNController,
    NetworkGains,
)
from drake_admittance.controllers.adaptive_nn_reference import adaptive_nn_by_definition
from drake_admittance.controllers.rbf import RbfConfig, RbfFeatures, SharedRbfFeatures

N = 3  # joints
NODES = 4
MEMBERS = 3
H = 0.001
NUM_WEIGHTS = 2 * N * N * NODES + N * NODES
# Member k's results equal a single run's to rounding: the batched code
# does the same elementwise operations, but stacked matrix products may sum
# in another order. Relative to each signal's largest entry.
RTOL = 1e-12


def _close(actual, expected, rtol=RTOL):
    actual, expected = np.asarray(actual), np.asarray(expected)
    assert actual.shape == expected.shape
    scale = max(np.abs(expected).max(), 1e-300)
    assert np.abs(actual - expected).max() <= rtol * scale, (
        np.abs(actual - expected).max(), scale)


def _member(values, k, width=N):
    return np.asarray(values)[k * width:(k + 1) * width]


def member_configs(weight_update: str) -> list[AdaptiveNNConfig]:
    configs = []
    for k in range(MEMBERS):
        rng = np.random.default_rng(10 + k)

        def gains(rng=rng):
            return NetworkGains(theta=rng.uniform(0.005, 0.05, N).tolist(),
                                delta=rng.uniform(1.0, 20.0, N).tolist())

        configs.append(AdaptiveNNConfig(
            K=rng.uniform(2.0, 15.0, N).tolist(), K_v=rng.uniform(0.5, 6.0, N).tolist(),
            K_s=rng.uniform(0.0, 3.0, N).tolist(),
            boundary_width=rng.uniform(0.05, 1.0, N).tolist(), weight_update=weight_update,
            D=gains(), C=gains(), G=gains(),
            rbf=RbfConfig(num_nodes=NODES, v_max=float(rng.uniform(0.5, 3.0)),
                          width_factor=float(rng.uniform(0.5, 2.0)))))
    configs[2].G.delta = [0.0, 4.0, 0.0]  # δ = 0 on rows: the a = 0 limit
    configs[1].rbf.q_min, configs[1].rbf.q_max = [-1.0, -2.0, -0.5], [1.5, 2.0, 0.5]
    return configs


LIMITS = [(-np.array([1.0, 2.0, 3.0]) - 0.1 * k, np.array([2.5, 1.0, 2.0]) + 0.2 * k)
          for k in range(MEMBERS)]


def _inputs(rng, scale=1.0):
    """Random input values per member ([K, n] each, x as [q, v] rows)."""
    values = {name: rng.uniform(-scale, scale, (MEMBERS, N))
              for name in ("q_r", "v_r", "a_r", "q", "v")}
    values["tau_ext_hat"] = rng.uniform(-1.0, 1.0, (MEMBERS, N))
    values["xi"] = rng.uniform(-0.1, 0.1, (MEMBERS, N))
    return values


def _single_inputs(values, k):
    out = {name: values[name][k] for name in ("q_r", "v_r", "a_r", "tau_ext_hat", "xi")}
    out["x"] = np.concatenate([values["q"][k], values["v"][k]])
    return out


def _fix(batched, context, singles, contexts, values):
    for name in ("q_r", "v_r", "a_r", "tau_ext_hat", "xi"):
        batched.GetInputPort(name).FixValue(context, values[name].reshape(-1))
    # The ensemble plant's state: [q_0, …, q_{K−1}, v_0, …, v_{K−1}].
    batched.GetInputPort("x").FixValue(
        context, np.concatenate([values["q"].reshape(-1), values["v"].reshape(-1)]))
    for k, (system, c) in enumerate(zip(singles, contexts, strict=True)):
        for name, value in _single_inputs(values, k).items():
            system.GetInputPort(name).FixValue(c, value)


def _make(weight_update, period, direct):
    configs = member_configs(weight_update)
    batched = AdaptiveNNController(N, configs, LIMITS, sample_period=period,
                                   direct_output=direct)
    singles = [AdaptiveNNController(N, c, limits, sample_period=period, direct_output=direct)
               for c, limits in zip(configs, LIMITS, strict=True)]
    return batched, singles


def _compare_outputs(batched, context, singles, contexts, continuous_weights):
    outputs = {name: batched.GetOutputPort(name).Eval(context)
               for name in ("tau", "e_v", "weights_norm")}
    if continuous_weights:
        rates = batched.EvalTimeDerivatives(context).CopyToVector()
    for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
        _close(_member(outputs["tau"], k), s.GetOutputPort("tau").Eval(c))
        _close(_member(outputs["e_v"], k), s.GetOutputPort("e_v").Eval(c))
        _close(_member(outputs["weights_norm"], k, 3), s.GetOutputPort("weights_norm").Eval(c))
        if continuous_weights:
            _close(_member(rates, k, NUM_WEIGHTS), s.EvalTimeDerivatives(c).CopyToVector())
    return outputs


def _set_weights(batched, context, contexts, rng):
    w = rng.normal(size=(MEMBERS, NUM_WEIGHTS))
    context.SetContinuousState(w.reshape(-1))
    for k, c in enumerate(contexts):
        c.SetContinuousState(w[k])


def test_members_in_continuous_time_equal_single_controllers():
    batched, singles = _make("continuous", 0.0, False)
    assert batched.num_members == MEMBERS and singles[0].num_members == 1
    context, contexts = batched.CreateDefaultContext(), [s.CreateDefaultContext()
                                                         for s in singles]
    rng = np.random.default_rng(1)
    for trial in range(3):
        # The last trial leaves the RBF boxes.
        _fix(batched, context, singles, contexts, _inputs(rng, 1.0 if trial < 2 else 4.0))
        _set_weights(batched, context, contexts, rng)
        outputs = _compare_outputs(batched, context, singles, contexts, True)
    assert np.abs(outputs["tau"]).max() > 0


@pytest.mark.parametrize("weight_update, direct", [
    ("continuous", False), ("continuous", True), ("per_period", False), ("per_period", True)])
def test_sampled_members_equal_single_controllers(weight_update, direct):
    batched, singles = _make(weight_update, H, direct)
    continuous = weight_update == "continuous"
    context, contexts = batched.CreateDefaultContext(), [s.CreateDefaultContext()
                                                         for s in singles]
    assert context.num_continuous_states() == (MEMBERS * NUM_WEIGHTS if continuous else 0)
    rng = np.random.default_rng(2)
    _fix(batched, context, singles, contexts, _inputs(rng))
    batched.initialize_sample(context)
    for s, c in zip(singles, contexts, strict=True):
        s.initialize_sample(c)
    for step in range(1, 5):
        # The event at t_k reads the inputs and weights there; then the
        # outputs at t_k + h with new inputs (direct output: the law at them).
        update = batched.EvalUniquePeriodicDiscreteUpdate(context)
        for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
            single_update = s.EvalUniquePeriodicDiscreteUpdate(c)
            for group in (1, 2):  # τ_k and e_v at s_k
                _close(_member(update.get_vector(group).value(), k),
                       single_update.get_vector(group).value())
            c.get_mutable_discrete_state().SetFrom(single_update)
            c.SetTime(step * H)
        context.get_mutable_discrete_state().SetFrom(update)
        context.SetTime(step * H)
        _fix(batched, context, singles, contexts, _inputs(rng))
        if continuous:
            _set_weights(batched, context, contexts, rng)
        _compare_outputs(batched, context, singles, contexts, continuous)
        # Between samples (per period: the exact solution at t_k + h/3).
        for c in contexts + [context]:
            c.SetTime((step + 1.0 / 3.0) * H)
        outputs = _compare_outputs(batched, context, singles, contexts, continuous)
        for c in contexts + [context]:
            c.SetTime(step * H)
    assert np.all(outputs["weights_norm"] > 0)
    weights = batched.weights(context)
    for k, (s, c) in enumerate(zip(singles, contexts, strict=True)):
        for batched_w, single_w in zip(weights, s.weights(c), strict=True):
            _close(batched_w[k], single_w)


def _decay(config):
    """a = Θδ per weight, laid out like the weights."""
    rows = [np.asarray(getattr(config, b).theta) * np.asarray(getattr(config, b).delta)
            for b in "DCG"]
    return np.concatenate([np.repeat(rows[0], N * NODES), np.repeat(rows[1], N * NODES),
                           np.repeat(rows[2], NODES)])


@pytest.mark.parametrize("period", [0.0, H], ids=["continuous-time", "sampled"])
def test_members_with_continuous_weights_follow_the_documented_equations(period):
    configs = member_configs("continuous")
    controller = AdaptiveNNController(N, configs, LIMITS, sample_period=period)
    context = controller.CreateDefaultContext()
    rng = np.random.default_rng(3)
    values = _inputs(rng)
    _fix(controller, context, [], [], values)
    w = rng.normal(size=(MEMBERS, NUM_WEIGHTS))
    context.SetContinuousState(w.reshape(-1))
    controller.initialize_sample(context)
    tau = controller.GetOutputPort("tau").Eval(context)
    rates = controller.EvalTimeDerivatives(context).CopyToVector()
    e_v = controller.GetOutputPort("e_v").Eval(context)
    for k in range(MEMBERS):
        law = adaptive_nn_by_definition(configs[k], LIMITS[k], _single_inputs(values, k), w[k])
        _close(_member(tau, k), law.tau, 1e-10)
        _close(_member(e_v, k), law.e_v, 1e-10)
        _close(_member(rates, k, NUM_WEIGHTS), law.weight_rates, 1e-10)


@pytest.mark.parametrize("direct", [False, True])
def test_members_with_per_period_weights_follow_the_documented_equations(direct):
    configs = member_configs("per_period")
    controller = AdaptiveNNController(N, configs, LIMITS, sample_period=H, direct_output=direct)
    context = controller.CreateDefaultContext()
    rng = np.random.default_rng(4)
    first, second = _inputs(rng), _inputs(rng)
    _fix(controller, context, [], [], first)
    controller.initialize_sample(context)  # Ŵ(0) = 0
    laws = [adaptive_nn_by_definition(c, limits, _single_inputs(first, k), np.zeros(NUM_WEIGHTS))
            for k, (c, limits) in enumerate(zip(configs, LIMITS, strict=True))]
    tau_0 = controller.GetOutputPort("tau_held" if direct else "tau").Eval(context)
    context.SetDiscreteState(controller.EvalUniquePeriodicDiscreteUpdate(context))
    context.SetTime(H)
    _fix(controller, context, [], [], second)
    context.SetDiscreteState(controller.EvalUniquePeriodicDiscreteUpdate(context))
    tau_1 = controller.GetOutputPort("tau_held" if direct else "tau").Eval(context)
    W_D, W_C, W_G = controller.weights(context)
    for k, law in enumerate(laws):
        _close(_member(tau_0, k), law.tau, 1e-10)
        # Ŵ(h) = (1 − e^{−a h})/a F_0 (h F_0 where a = 0).
        a = _decay(configs[k])
        gain = np.where(a > 0, -np.expm1(-a * H) / np.where(a > 0, a, 1.0), H)
        w_1 = gain * law.forcing
        _close(np.concatenate([W_D[k].ravel(), W_C[k].ravel(), W_G[k].ravel()]), w_1, 1e-10)
        law_1 = adaptive_nn_by_definition(configs[k], LIMITS[k], _single_inputs(second, k), w_1)
        _close(_member(tau_1, k), law_1.tau, 1e-10)
    assert np.abs(W_D).max() > 0


@pytest.mark.parametrize("field, value", [
    ("robust_term", "sign"), ("e_q_coupling", -1.0), ("tau_ext_feedforward", False),
    ("weight_update", "continuous"), ("rbf.num_nodes", 5)])
def test_structure_must_be_the_same_for_every_member(field, value):
    configs = member_configs("per_period")
    target = configs[1].rbf if field.startswith("rbf.") else configs[1]
    setattr(target, field.split(".")[-1], value)
    with pytest.raises(ValueError, match=rf"controller\.{field}: must be the same for every "
                                         "member"):
        AdaptiveNNController(N, configs, LIMITS, sample_period=H)


def test_shared_features_of_members_are_each_members_own():
    rng = np.random.default_rng(6)
    members = []
    for _ in range(MEMBERS):
        lower, upper = -rng.uniform(0.5, 3.0, N), rng.uniform(0.5, 3.0, N)
        width = float(rng.uniform(0.5, 2.0))
        members.append([RbfFeatures(lower, upper, NODES, width),
                        RbfFeatures(np.concatenate([lower, -np.ones(N)]),
                                    np.concatenate([upper, np.ones(N)]), NODES, width)])
    shared = SharedRbfFeatures(members)
    z = rng.uniform(-2.0, 2.0, (MEMBERS, 2 * N))
    S = shared(z)
    assert S.shape == (MEMBERS, 2, NODES)
    for k, (f_q, f_qv) in enumerate(members):
        np.testing.assert_allclose(S[k, 0], f_q(z[k, :N]), rtol=1e-13)
        np.testing.assert_allclose(S[k, 1], f_qv(z[k]), rtol=1e-13)
    with pytest.raises(ValueError, match="same inputs and number of nodes"):
        SharedRbfFeatures([members[0], [RbfFeatures(np.zeros(N), np.ones(N), NODES + 1, 1.0),
                                        RbfFeatures(np.zeros(2 * N), np.ones(2 * N),
                                                    NODES + 1, 1.0)]])


def test_one_pair_of_limits_serves_every_member():
    configs = member_configs("continuous")
    lower, upper = LIMITS[0]
    for limits in ((lower, upper), [lower.tolist(), upper.tolist()], [LIMITS[0]] * MEMBERS):
        controller = AdaptiveNNController(N, configs, limits)
        for k in (0, 2):  # member 1 has its own position range
            f_q = controller.member_features[k][0]
            np.testing.assert_array_equal(f_q.lower, lower)
            np.testing.assert_array_equal(f_q.upper, upper)
    with pytest.raises(ValueError, match="2 position limits for 3 members"):
        AdaptiveNNController(N, configs, LIMITS[:2])
