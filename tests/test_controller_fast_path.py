"""The array code of the RBF features against a plain transcription of their
definition (eqs. 13–15)."""

import numpy as np
import pytest

from drake_admittance.rbf import RbfFeatures, SharedRbfFeatures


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
