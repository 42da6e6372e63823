"""The controllers' array code against a plain transcription of the documented
equations: the RBF definition (eqs. 13–15) and the errors (eq. 25), and what
the sampling event holds."""

import numpy as np
import pytest

from drake_admittance.computed_torque import ComputedTorqueConfig, ComputedTorqueController
from drake_admittance.pd_gravity import PdGravityConfig, PdGravityController
from drake_admittance.rbf import RbfFeatures, SharedRbfFeatures

H = 0.001


def reference_features(z, lower, upper, m, width_factor):
    """S_k(z) = exp(−‖z − c_k‖²/η²), c_k = lower + k/(m − 1) (upper − lower),
    η = width_factor ‖upper − lower‖/(m − 1), node by node."""
    step = 1.0 / max(m - 1, 1)
    eta = width_factor * np.linalg.norm(upper - lower) * step
    S = np.empty(m)
    for k in range(m):
        c = lower + k * step * (upper - lower)
        S[k] = np.exp(-np.sum((z - c) ** 2) / eta**2)
    return S


def random_inputs(rng, n, scale=1.0):
    return {
        "q_r": rng.uniform(-scale, scale, n), "v_r": rng.uniform(-scale, scale, n),
        "a_r": rng.uniform(-scale, scale, n), "x": rng.uniform(-scale, scale, 2 * n),
        "tau_ext_hat": rng.uniform(-1, 1, n), "xi": rng.uniform(-0.1, 0.1, n),
    }


def fix(system, context, values):
    for name, value in values.items():
        system.GetInputPort(name).FixValue(context, value)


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
            S = reference_features(q, lower, upper, m, width_factor)
            S_C = reference_features(z, f_qv.lower, f_qv.upper, m, width_factor)
            np.testing.assert_allclose(f_q(q), S, rtol=1e-13)
            np.testing.assert_allclose(f_qv(z), S_C, rtol=1e-13)
            both = shared(z)
            assert both.shape == (2, m)
            np.testing.assert_allclose(both[0], S, rtol=1e-13)
            np.testing.assert_allclose(both[1], S_C, rtol=1e-13)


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
        sample = sampled.EvalUniquePeriodicDiscreteUpdate(cs).get_vector(0).value()
        np.testing.assert_array_equal(sample, np.concatenate([signals, tau]))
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
