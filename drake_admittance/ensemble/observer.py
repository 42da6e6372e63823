"""The sampled momentum observer over a leading member axis."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_admittance.common.validation import per_joint
from drake_admittance.ensemble.nominal import EnsembleNominalModel
from drake_admittance.systems.momentum_observer import MomentumObserverConfig


class EnsembleMomentumObserver(LeafSystem):
    """K sampled momentum observers (``systems.momentum_observer``'s
    :class:`MomentumObserver` with ``sample_period`` h > 0) in one
    LeafSystem: the same eq. (23) over each period and the same sample,
    computed for every member in one pass of array operations, with the
    nominal model's terms of all members from one call
    (:class:`EnsembleNominalModel`). Member k has its own config
    (``configs[k]``: K_p, Coulomb friction) and nominal model; the
    members share h, ``hold_applied_torque`` and ``coriolis_transpose``.

    Ports (K members, n joints, member-major: entry k n + i is joint i of
    member k): input ``x`` [2Kn] (the ensemble plant's state [q, v]),
    input ``tau_applied`` [Kn]; output ``tau_ext_hat`` [Kn], a state
    output port.

    Discrete state: [p̂, p(x_k), g(x_k) (Kn each), then τ_a(t_k) (Kn) if
    held, then D(q_k) (K n²) with the sample difference, then t_k], and
    r_k (Kn).
    """

    def __init__(self, model: EnsembleNominalModel, configs: list[MomentumObserverConfig],
                 sample_period: float, hold_applied_torque: bool = False):
        super().__init__()
        K, n = model.num_members, model.n
        if len(configs) != K:
            raise ValueError(f"observer: {len(configs)} configs for {K} members")
        if not sample_period > 0:
            raise ValueError("observer: the ensemble observer is the sampled one (h > 0)")
        modes = {c.coriolis_transpose for c in configs}
        if len(modes) != 1:
            raise ValueError("observer.coriolis_transpose: must be the same for every member")
        self._model, self._K, self._n = model, K, n
        self._K_p = np.array([per_joint(c.K_p, n) for c in configs])
        self._tau_c = np.array([per_joint(c.coulomb_friction, n) for c in configs])
        self._v_c = np.array([[float(c.coulomb_velocity_scale)] for c in configs])
        self._has_coulomb = bool(np.any(self._tau_c > 0))
        self._sample_difference = modes == {"sample_difference"}
        self._hold_tau = bool(hold_applied_torque)
        self._h = float(sample_period)
        self._decay_h = np.exp(-self._K_p * self._h)
        self._one_minus_decay_h = -np.expm1(-self._K_p * self._h)
        self._gain_h = self._one_minus_decay_h / self._K_p
        Kn = K * n
        self._tau_start = 3 * Kn
        self._D_start = self._tau_start + (Kn if self._hold_tau else 0)
        self._size = self._D_start + (Kn * n if self._sample_difference else 0) + 1
        self._x = self.DeclareVectorInputPort("x", 2 * Kn)
        self._tau = self.DeclareVectorInputPort("tau_applied", Kn)
        self._held_index = self.DeclareDiscreteState(self._size)
        self._estimate_index = self.DeclareDiscreteState(Kn)
        self.DeclarePeriodicDiscreteUpdateEvent(
            self._h, 0.0,
            lambda context, state: self._write_sampled_update(
                context, state.get_mutable_value(self._held_index),
                state.get_mutable_value(self._estimate_index)))
        self.DeclareStateOutputPort("tau_ext_hat", self._estimate_index)

    @property
    def num_members(self) -> int:
        return self._K

    def _split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, v), each (K, n), of the ensemble plant's state."""
        q, v = x.reshape(2, self._K, self._n)
        return q, v

    def _friction(self, v: np.ndarray) -> np.ndarray:
        tau = self._model.damping * v
        if self._has_coulomb:
            tau = tau + self._coulomb(v)
        return tau

    def _coulomb(self, v: np.ndarray) -> np.ndarray:
        return self._tau_c * np.tanh(v / self._v_c)

    def _momentum_and_model_terms(self, q, v) -> tuple[np.ndarray, np.ndarray]:
        p, coriolis_t, G = self._model.observer_terms(q, v)
        return p, coriolis_t - G - self._friction(v)

    def _write_sample(self, x, p_hat, t: float, out: np.ndarray, estimate: np.ndarray,
                      previous: np.ndarray | None = None) -> None:
        """MomentumObserver._write_sample for every member: [p̂, p, g, …,
        t_k] into ``out``, r_k = K_p (p − p̂) into ``estimate``."""
        K, n = self._K, self._n
        Kn = K * n
        q, v = self._split(x)
        if self._sample_difference:
            dt = t - previous[-1] if previous is not None else 0.0
            if dt > 0:
                D_previous = previous[self._D_start:-1].reshape(K, n, n)
                p, g, D = self._model.sample_terms(q, v, D_previous, dt)
                if self._has_coulomb:
                    g -= self._coulomb(v)
            else:
                p, g = self._momentum_and_model_terms(q, v)
                D = self._model.mass_matrices(q)
            out[self._D_start:-1] = D.reshape(-1)
        else:
            p, g = self._momentum_and_model_terms(q, v)
        out[:Kn] = p_hat.reshape(-1)
        out[Kn:2 * Kn] = p.reshape(-1)
        out[2 * Kn:3 * Kn] = g.reshape(-1)
        out[-1] = t
        e = estimate.reshape(K, n)
        np.subtract(p, p_hat, out=e)
        e *= self._K_p

    def _write_sampled_update(self, context, out: np.ndarray, estimate: np.ndarray) -> None:
        """Eq. (23) over the past period for every member, then the new
        sample (MomentumObserver._write_sampled_update)."""
        K, n = self._K, self._n
        Kn = K * n
        held = context.get_discrete_state(self._held_index).value()
        p_hat, p, g = (held[i * Kn:(i + 1) * Kn].reshape(K, n) for i in range(3))
        t = context.get_time()
        dt = t - held[-1]
        tau = (held[self._tau_start:self._tau_start + Kn] if self._hold_tau
               else self._tau.Eval(context)).reshape(K, n)
        if self._sample_difference:
            p_hat_now = self._p_hat_after(p_hat, p, g, tau, dt)
        else:
            c_over_K = (tau + g) / self._K_p
            decay = np.exp(-self._K_p * dt)
            p_hat_now = p + c_over_K + (p_hat - p - c_over_K) * decay
        if self._hold_tau:
            out[self._tau_start:self._tau_start + Kn] = self._tau.Eval(context)
        self._write_sample(self._x.Eval(context), p_hat_now, t, out, estimate, previous=held)

    def _p_hat_after(self, p_hat, p, g, tau, dt: float) -> np.ndarray:
        h = self._h
        if abs(dt - h) <= 1e-9 * h:
            decay, one_minus_decay, gain = self._decay_h, self._one_minus_decay_h, self._gain_h
        else:
            decay = np.exp(-self._K_p * dt)
            one_minus_decay = -np.expm1(-self._K_p * dt)
            gain = one_minus_decay / self._K_p
        p_hat_now = p_hat * decay
        p_hat_now += one_minus_decay * p
        p_hat_now += gain * (tau + g)
        return p_hat_now

    def p_hat(self, context) -> np.ndarray:
        """p̂(t_k) of the last sample, (K, n)."""
        Kn = self._K * self._n
        return context.get_discrete_state(self._held_index).value()[:Kn].reshape(
            self._K, self._n).copy()

    def set_initial_momentum(self, context, x0: np.ndarray) -> None:
        """p̂ = p(x0) for every member, and the sample at x0 and the
        context's time (as MomentumObserver.set_initial_momentum)."""
        q, v = self._split(np.asarray(x0, dtype=float))
        p0 = np.matmul(self._model.mass_matrices(q), v[:, :, None])[:, :, 0]
        sample, estimate = np.zeros(self._size), np.zeros(self._K * self._n)
        self._write_sample(x0, p0, context.get_time(), sample, estimate)
        context.SetDiscreteState(self._held_index, sample)
        context.SetDiscreteState(self._estimate_index, estimate)
