"""The controllers' array code against the plain transcription of the
documented equations in ``adaptive_nn_reference``: the RBF definition (eqs.
13–15), the errors (eq. 25), the control law (eq. 26) and the weight update
laws, at random states, weights, gains and inputs, in continuous time and
sampled."""

import numpy as np
import pytest

from drake_admittance.controllers.adaptive_nn import (
    AdaptiveNNConfig,
    AdaptiveNNController,
    NetworkGains,
)
from drake_admittance.controllers.adaptive_nn_reference import (
    adaptive_nn_by_definition,
    rbf_features_by_definition,
)
from drake_admittance.controllers.computed_torque import (
    ComputedTorqueConfig,
    ComputedTorqueController,
)
from drake_admittance.controllers.pd_gravity import PdGravityConfig, PdGravityController
from drake_admittance.controllers.rbf import RbfConfig, RbfFeatures, SharedRbfFeatures

H = 0.001
RTOL = 1e-10


def assert_close(actual, expected, rtol=RTOL):
    """Equal to ``rtol`` relative to the largest entry of ``expected``."""
    expected = np.asarray(expected)
    np.testing.assert_allclose(actual, expected, rtol=rtol,
                               atol=rtol * max(np.abs(expected).max(), 1e-300))


def random_inputs(rng, n, scale=1.0):
    return {
        "q_r": rng.uniform(-scale, scale, n), "v_r": rng.uniform(-scale, scale, n),
        "a_r": rng.uniform(-scale, scale, n), "x": rng.uniform(-scale, scale, 2 * n),
        "tau_ext_hat": rng.uniform(-1, 1, n), "xi": rng.uniform(-0.1, 0.1, n),
    }


def fix(system, context, values):
    for name, value in values.items():
        system.GetInputPort(name).FixValue(context, value)


def random_config(rng, n, robust, coupling, feedforward, m):
    def gains():
        return NetworkGains(theta=rng.uniform(0.005, 0.05, n).tolist(),
                            delta=rng.uniform(0.0, 20.0, n).tolist())

    return AdaptiveNNConfig(
        K=rng.uniform(2.0, 15.0, n).tolist(), K_v=rng.uniform(0.5, 6.0, n).tolist(),
        K_s=rng.uniform(0.0, 3.0, n).tolist(), robust_term=robust,
        boundary_width=rng.uniform(0.05, 1.0, n).tolist(), e_q_coupling=coupling,
        tau_ext_feedforward=feedforward, D=gains(), C=gains(), G=gains(),
        rbf=RbfConfig(num_nodes=m, v_max=float(rng.uniform(0.5, 3.0)),
                      width_factor=float(rng.uniform(0.5, 2.0))),
    )


CASES = [
    # n, robust term, e_q coupling, feed-forward, nodes
    (2, "boundary_layer", 1.0, True, 7),
    (2, "sign", -1.0, False, 3),
    (7, "boundary_layer", 1.0, True, 7),
    (7, "none", 1.0, False, 5),
    (3, "boundary_layer", 1.0, True, 1),
]


@pytest.mark.parametrize("period", [0.0, H], ids=["continuous", "sampled"])
@pytest.mark.parametrize("case", CASES, ids=lambda c: f"n{c[0]}-{c[1]}-m{c[4]}")
def test_nn_controller_matches_the_documented_equations(case, period):
    n, robust, coupling, feedforward, m = case
    rng = np.random.default_rng(CASES.index(case))
    config = random_config(rng, n, robust, coupling, feedforward, m)
    lower = -rng.uniform(1.0, 3.0, n)
    upper = rng.uniform(1.0, 3.0, n)
    ctrl = AdaptiveNNController(n, config, (lower, upper), sample_period=period)

    def ref(u, w):
        return adaptive_nn_by_definition(config, (lower, upper), u, w)

    context = ctrl.CreateDefaultContext()
    for trial in range(3):
        # The last trial leaves the RBF box (|q̇| beyond v_max, q beyond the limits).
        u = random_inputs(rng, n, scale=1.0 if trial < 2 else 4.0)
        fix(ctrl, context, u)
        w = rng.normal(size=context.get_continuous_state_vector().size())
        context.SetContinuousState(w)
        if period > 0:
            ctrl.initialize_sample(context)
        law = ref(u, w)
        tau = ctrl.GetOutputPort("tau").Eval(context)
        assert_close(tau, law.tau)
        assert_close(ctrl.EvalTimeDerivatives(context).CopyToVector(), law.weight_rates)
        assert_close(ctrl.GetOutputPort("e_v").Eval(context), law.e_v)
        assert_close(ctrl.calc_torque(context), law.tau)
        signals = np.concatenate([u["x"], u["q_r"], u["v_r"], u["a_r"]])
        tau_k, forcing_k = ctrl.calc_sample(context, signals)
        assert_close(tau_k, law.tau)
        assert_close(forcing_k, law.forcing)
        if period > 0:
            # The sampling event holds [s_k, forcing_k] and τ_k of the inputs
            # at t_k, with the weights at t_k; later inputs and weights leave
            # the torque and the forcing unchanged.
            assert_close(context.get_discrete_state(0).value(),
                         np.concatenate([signals, law.forcing]))
            assert_close(ctrl.held_torque(context), law.tau)
            u_next = random_inputs(rng, n)
            fix(ctrl, context, u_next)
            w_next = rng.normal(size=w.size)
            context.SetContinuousState(w_next)
            assert_close(ctrl.GetOutputPort("tau").Eval(context), law.tau)
            assert_close(ctrl.GetOutputPort("e_v").Eval(context), law.e_v)
            assert_close(ctrl.EvalTimeDerivatives(context).CopyToVector(),
                         ref(u, w_next).weight_rates)
            update = ctrl.EvalUniquePeriodicDiscreteUpdate(context)
            signals_next = np.concatenate([u_next["x"], u_next["q_r"], u_next["v_r"],
                                           u_next["a_r"]])
            assert_close(update.get_vector(0).value(),
                         np.concatenate([signals_next, ref(u_next, w_next).forcing]))
            assert_close(update.get_vector(1).value(), ref(u_next, w_next).tau)
            assert_close(update.get_vector(2).value(), ref(u_next, w_next).e_v)


@pytest.mark.parametrize("m", [1, 2, 7, 10])
def test_rbf_features_match_their_definition(m):
    rng = np.random.default_rng(m)
    n = 7
    lower, upper = -rng.uniform(0.5, 3.0, n), rng.uniform(0.5, 3.0, n)
    lower_v, upper_v = np.full(n, -1.5), np.full(n, 1.5)
    width_factor = 0.8
    f_q = RbfFeatures(lower, upper, m, width_factor)
    f_qv = RbfFeatures(np.concatenate([lower, lower_v]), np.concatenate([upper, upper_v]), m,
                       width_factor)
    shared = SharedRbfFeatures([f_q, f_qv])
    for scale in (1.0, 1.5):
        for _ in range(50):
            q = scale * rng.uniform(lower, upper)
            v = scale * rng.uniform(lower_v, upper_v)
            z = np.concatenate([q, v])
            S = rbf_features_by_definition(q, lower, upper, m, width_factor)
            S_C = rbf_features_by_definition(z, f_qv.lower, f_qv.upper, m, width_factor)
            np.testing.assert_allclose(f_q(q), S, rtol=1e-13)
            np.testing.assert_allclose(f_qv(z), S_C, rtol=1e-13)
            both = shared(z)
            assert both.shape == (2, m)
            np.testing.assert_allclose(both[0], S, rtol=1e-13)
            np.testing.assert_allclose(both[1], S_C, rtol=1e-13)


def test_rbf_features_far_outside_the_box_are_those_of_the_definition():
    n, m = 3, 5
    f_q = RbfFeatures(-np.ones(n), np.ones(n), m, 1.0)
    f_qv = RbfFeatures(-np.ones(2 * n), np.ones(2 * n), m, 1.0)
    shared = SharedRbfFeatures([f_q, f_qv])
    for far in (1e20, 1e160, 1e300, np.inf, -np.inf, np.nan):
        z = np.full(2 * n, 0.3)
        z[1] = far
        with np.errstate(all="ignore"):
            S = rbf_features_by_definition(z[:n], f_q.lower, f_q.upper, m, 1.0)
            S_C = rbf_features_by_definition(z, f_qv.lower, f_qv.upper, m, 1.0)
            both = shared(z)
            np.testing.assert_array_equal(f_q(z[:n]), S)
            np.testing.assert_array_equal(f_qv(z), S_C)
        np.testing.assert_array_equal(both, np.stack([S, S_C]))


def test_shared_features_need_common_leading_ranges():
    a = RbfFeatures(np.zeros(2), np.ones(2), 5, 1.0)
    b = RbfFeatures(np.array([0.0, -1.0, 0.0]), np.ones(3), 5, 1.0)
    with pytest.raises(ValueError, match="common leading ranges"):
        SharedRbfFeatures([a, b])
    with pytest.raises(ValueError, match="same number of nodes"):
        SharedRbfFeatures([a, RbfFeatures(np.zeros(3), np.ones(3), 4, 1.0)])


@pytest.mark.parametrize("kind", ["pd_gravity", "computed_torque"])
def test_model_based_controllers_sample_their_torque(kind, planar_model):
    n = 2
    make = {
        "pd_gravity": lambda period: PdGravityController(
            n, PdGravityConfig(kp=[40.0, 30.0], kd=[4.0, 3.0], K=[8.0, 6.0],
                               tau_ext_feedforward=True), planar_model,
            sample_period=period),
        "computed_torque": lambda period: ComputedTorqueController(
            n, ComputedTorqueConfig(K=[8.0, 6.0], K_s=[1.0, 0.5]), planar_model,
            sample_period=period),
    }[kind]
    sampled, continuous = make(H), make(0.0)
    cs, cc = sampled.CreateDefaultContext(), continuous.CreateDefaultContext()
    rng = np.random.default_rng(5)
    for _ in range(3):
        u = random_inputs(rng, n)
        fix(sampled, cs, u)
        fix(continuous, cc, u)
        signals = np.concatenate([u["x"], u["q_r"], u["v_r"], u["a_r"]])
        tau = continuous.GetOutputPort("tau").Eval(cc)
        update = sampled.EvalUniquePeriodicDiscreteUpdate(cs)
        np.testing.assert_array_equal(update.get_vector(0).value(), signals)
        np.testing.assert_array_equal(update.get_vector(1).value(), tau)
        np.testing.assert_array_equal(update.get_vector(2).value(),
                                      continuous.GetOutputPort("e_v").Eval(cc))
        # errors() is eq. (25).
        err = continuous.errors(cc)
        K = np.array([8.0, 6.0])
        q, v = u["x"][:n], u["x"][n:]
        e_q = u["q_r"] - q
        np.testing.assert_array_equal(err["e_q"], e_q)
        np.testing.assert_array_equal(err["alpha"], u["v_r"] + K * e_q)
        np.testing.assert_array_equal(err["e_v"], u["v_r"] + K * e_q - v)
        np.testing.assert_array_equal(err["alpha_dot"], u["a_r"] + K * (u["v_r"] - v))
        np.testing.assert_array_equal(err["q"], q)
        np.testing.assert_array_equal(err["v"], v)


def test_weights_norm_output_is_the_frobenius_norm_of_each_network():
    n, m = 3, 4
    controller = AdaptiveNNController(n, AdaptiveNNConfig(rbf=RbfConfig(num_nodes=m)),
                                      (np.full(n, -2.0), np.full(n, 2.0)))
    context = controller.CreateDefaultContext()
    w = np.random.default_rng(5).normal(size=2 * n * n * m + n * m)
    context.SetContinuousState(w)
    expected = [np.linalg.norm(w[: n * n * m]), np.linalg.norm(w[n * n * m: 2 * n * n * m]),
                np.linalg.norm(w[2 * n * n * m:])]
    assert_close(controller.GetOutputPort("weights_norm").Eval(context), expected, rtol=1e-14)
