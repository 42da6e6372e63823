"""The sampled adaptive NN controller with per-period weights, over a
leading member axis."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from drake_admittance.common.validation import per_joint
from drake_admittance.controllers.adaptive_nn import AdaptiveNNConfig, position_ranges
from drake_admittance.controllers.rbf import _U_BOUND, RbfFeatures
from drake_admittance.controllers.tracking_law import TrackingGains, tracking_torque


def _stack_gains(configs: list[AdaptiveNNConfig], n: int) -> TrackingGains:
    """The members' eq. (26) gains as one TrackingGains of (K, n) arrays;
    the robust term, e_q coupling and feed-forward are structure, shared."""
    for name in ("robust_term", "e_q_coupling", "tau_ext_feedforward"):
        if len({getattr(c, name) for c in configs}) != 1:
            raise ValueError(f"controller.{name}: must be the same for every member")
    c = configs[0]
    return TrackingGains(
        K=np.array([per_joint(m.K, n) for m in configs]),
        K_v=np.array([per_joint(m.K_v, n) for m in configs]),
        K_s=np.array([per_joint(m.K_s, n) for m in configs]),
        phi=np.array([per_joint(m.boundary_width, n) for m in configs]),
        robust_term=c.robust_term, e_q_coupling=float(c.e_q_coupling),
        tau_ext_feedforward=bool(c.tau_ext_feedforward))


class EnsembleNNController(LeafSystem):
    """K sampled :class:`AdaptiveNNController` s with ``weight_update:
    per_period`` in one LeafSystem: the errors (25), the RBF features, the
    regressor r = [α̇ ⊗ S(q), α ⊗ S_C(q, q̇), S(q)], the torque (26) with
    D̂ α̇ + Ĉ α + Ĝ = Ŵ_row r, and the update laws' exact solution over a
    period, Ŵ(t) = e^{−a(t−t_k)} Ŵ_k + (1 − e^{−a(t−t_k)})/a · F_k with
    F_k = (Θ e_v) ⊗ r, each computed for all members at once (arrays
    (K, n), (K, n, 2nm + m)). Member k has its own config (gains, Θ, δ,
    RBF box); the members share n, m, h, the robust term and
    ``direct_output`` (see ``controllers.base``).

    Ports (member-major, K n entries each unless stated): inputs ``q_r``,
    ``v_r``, ``a_r``, ``x`` [2Kn] (the ensemble plant's state [q, v]),
    ``tau_ext_hat``, ``xi``; outputs ``tau``, ``e_v``, ``weights_norm``
    [3K] (‖Ŵ_D‖, ‖Ŵ_C‖, ‖Ŵ_G‖ per member) and with direct output
    ``tau_held``.

    Discrete state: the sample [s_k (K, 5n), t_k], the weights and the
    regressor [Ŵ_k, r_k] ((K n + K)(2nm + m)), τ_k and e_v at s_k (which
    with r_k give the forcing F_k).
    """

    def __init__(self, n: int, configs: list[AdaptiveNNConfig],
                 position_limits: list[tuple[np.ndarray, np.ndarray]],
                 sample_period: float, direct_output: bool = False):
        super().__init__()
        K = len(configs)
        if any(c.weight_update != "per_period" for c in configs) or not sample_period > 0:
            raise ValueError("controller: the ensemble controller is the sampled one with "
                             "weight_update: per_period")
        if len({c.rbf.num_nodes for c in configs}) != 1:
            raise ValueError("controller.rbf.num_nodes: must be the same for every member")
        m = configs[0].rbf.num_nodes
        self._K, self._n, self._m, self._h = K, n, m, float(sample_period)
        self._width = 2 * n * m + m
        self._direct = bool(direct_output)
        self._gains = _stack_gains(configs, n)
        self._K2 = np.tile(self._gains.K, 2)
        self._init_features(configs, position_limits)
        self._init_update_laws(configs)
        self._declare_ports_and_state()

    def _init_features(self, configs, position_limits) -> None:
        """Each member's ln S = Q [u∘u, u, 1] (RbfFeatures.log_coefficients)
        for S(q) and S_C(q, q̇), stacked: Q (K, 2m, 4n + 1), midpoints (K, 2n)."""
        n = self._n
        Q, mid = [], []
        for c, limits in zip(configs, position_limits, strict=True):
            lower, upper = position_ranges(c.rbf, limits, n)
            v_max = np.full(n, c.rbf.v_max)
            f_q = RbfFeatures(lower, upper, c.rbf.num_nodes, c.rbf.width_factor)
            f_qv = RbfFeatures(np.concatenate([lower, -v_max]), np.concatenate([upper, v_max]),
                               c.rbf.num_nodes, c.rbf.width_factor)
            Q.append(np.vstack([f_q.log_coefficients(2 * n), f_qv.log_coefficients(2 * n)]))
            mid.append(0.5 * (f_qv.lower + f_qv.upper))
        self._Q = np.array(Q)
        self._midpoint = np.array(mid)

    def _init_update_laws(self, configs) -> None:
        """Θ and a = Θδ per weight in the row layout (K, n, 2nm + m), and
        e^{−a h}, (1 − e^{−a h})/a (h where a = 0)."""
        n, m = self._n, self._m
        blocks = (n * m, n * m, m)
        theta = np.empty((self._K, n, self._width))
        decay = np.empty_like(theta)
        for k, c in enumerate(configs):
            rows = [(per_joint(getattr(c, b).theta, n), per_joint(getattr(c, b).delta, n))
                    for b in "DCG"]
            theta[k] = np.concatenate([np.repeat(t[:, None], w, axis=1)
                                       for (t, _), w in zip(rows, blocks, strict=True)], axis=1)
            decay[k] = np.concatenate([np.repeat((t * d)[:, None], w, axis=1)
                                       for (t, d), w in zip(rows, blocks, strict=True)], axis=1)
        self._theta_row, self._decay_row = theta, decay
        self._coefficients_h = self._coefficients(self._h)

    def _coefficients(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        a_dt = self._decay_row * dt
        gain = np.full_like(a_dt, dt)
        positive = a_dt > 0
        gain[positive] = -np.expm1(-a_dt[positive]) / self._decay_row[positive]
        return np.exp(-a_dt), gain

    def _declare_ports_and_state(self) -> None:
        K, n = self._K, self._n
        Kn = K * n
        self._inputs = {name: self.DeclareVectorInputPort(name, size) for name, size in (
            ("q_r", Kn), ("v_r", Kn), ("a_r", Kn), ("x", 2 * Kn), ("tau_ext_hat", Kn),
            ("xi", Kn))}
        self._sample_index = self.DeclareDiscreteState(5 * Kn + 1)
        self._weights_index = self.DeclareDiscreteState((Kn + K) * self._width)
        self._tau_index = self.DeclareDiscreteState(Kn)
        self._e_v_index = self.DeclareDiscreteState(Kn)
        self.DeclarePeriodicDiscreteUpdateEvent(self._h, 0.0, self._update)
        state_tickets = {self.discrete_state_ticket(i) for i in (
            self._sample_index, self._weights_index, self._e_v_index)} | {self.time_ticket()}
        self._weights_cache = self._cache("weights at the context's time",
                                          self._propagated_weights, state_tickets)
        law_tickets = state_tickets | {self.input_port_ticket(p.get_index())
                                       for p in self._inputs.values()}
        self._present_cache = self._cache("the control law at the present inputs",
                                          self._present_law, law_tickets)
        if self._direct:
            self.DeclareVectorOutputPort("tau", Kn, self._calc_tau,
                                         prerequisites_of_calc=law_tickets)
            self.DeclareStateOutputPort("tau_held", self._tau_index)
        else:
            self.DeclareStateOutputPort("tau", self._tau_index)
        self.DeclareStateOutputPort("e_v", self._e_v_index)
        self.DeclareVectorOutputPort(
            "weights_norm", 3 * K,
            lambda context, out: out.SetFromVector(
                self.weight_norms(self._weights_cache.Eval(context)).reshape(-1)),
            prerequisites_of_calc=state_tickets)

    def _cache(self, description: str, calc, prerequisites):
        return self.DeclareCacheEntry(
            description=description,
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(object()),
                calc=lambda context, value: value.set_value(calc(context))),
            prerequisites_of_calc=prerequisites)

    @property
    def num_members(self) -> int:
        return self._K

    def _read_signals(self, context) -> np.ndarray:
        """s = [q, q̇, q_r, q̇_r, q̈_r] per member (K, 5n) from the inputs."""
        K, n = self._K, self._n
        x = self._inputs["x"].Eval(context).reshape(2, K, n)
        return np.concatenate([x[0], x[1]] + [
            self._inputs[name].Eval(context).reshape(K, n) for name in ("q_r", "v_r", "a_r")],
            axis=1)

    def _features(self, z: np.ndarray) -> np.ndarray:
        """[S(q), S_C(q, q̇)] per member (K, 2, m) at z = [q, q̇] (K, 2n), as
        SharedRbfFeatures computes them."""
        d = 2 * self._n
        y = np.empty((self._K, 2 * d + 1))
        y[:, -1] = 1.0
        u = np.subtract(z, self._midpoint, out=y[:, d:2 * d])
        np.minimum(np.maximum(u, -_U_BOUND, out=u), _U_BOUND, out=u)
        np.multiply(u, u, out=y[:, :d])
        return np.exp(np.matmul(self._Q, y[:, :, None])[:, :, 0]).reshape(self._K, 2, self._m)

    def _law(self, context, signals: np.ndarray) -> tuple:
        """(signals, τ, e_v, r, Ŵ_row) of eqs. (25), (26) for every member
        at ``signals`` and the weights at the context's time."""
        K, n, m = self._K, self._n, self._m
        differences = signals[:, 2 * n:4 * n] - signals[:, :2 * n]
        rates = signals[:, 3 * n:5 * n] + self._K2 * differences
        e_q, e_v = differences[:, :n], rates[:, :n] - signals[:, n:2 * n]
        S = self._features(signals[:, :2 * n])
        r = np.empty((K, self._width))
        np.multiply(rates.reshape(K, 2, n)[:, ::-1, :, None], S[:, :, None, :],
                    out=r[:, :2 * n * m].reshape(K, 2, n, m))
        r[:, 2 * n * m:] = S[:, 0]
        w = self._weights_cache.Eval(context)
        model_terms = np.matmul(w, r[:, :, None])[:, :, 0]
        xi = self._inputs["xi"].Eval(context).reshape(K, n)
        tau_ext_hat = (self._inputs["tau_ext_hat"].Eval(context).reshape(K, n)
                       if self._gains.tau_ext_feedforward else None)
        tau = tracking_torque(self._gains, e_q, e_v, model_terms, xi, tau_ext_hat)
        return signals, tau, e_v, r, w

    def _present_law(self, context) -> tuple:
        return self._law(context, self._read_signals(context))

    def _propagated_weights(self, context) -> np.ndarray:
        """Ŵ_row (K, n, 2nm + m) at the context's time from Ŵ_k, t_k and
        the forcing F_k = (Θ e_v) ⊗ r of the sample's e_v and r."""
        K, n, W = self._K, self._n, self._width
        held = context.get_discrete_state(self._weights_index).value()
        w = held[:K * n * W].reshape(K, n, W)
        dt = context.get_time() - context.get_discrete_state(self._sample_index).value()[-1]
        if dt == 0.0:
            return w
        e_v = context.get_discrete_state(self._e_v_index).value().reshape(K, n)
        forcing = self._theta_row * e_v[:, :, None]
        forcing *= held[K * n * W:].reshape(K, 1, W)
        decay, gain = (self._coefficients_h if abs(dt - self._h) <= 1e-9 * self._h
                       else self._coefficients(dt))
        w_now = decay * w
        w_now += gain * forcing
        return w_now

    def _calc_tau(self, context, output) -> None:
        # Direct output: at a sample time, before its event, the law now.
        t_k = context.get_discrete_state(self._sample_index).value()[-1]
        if context.get_time() >= t_k + (1.0 - 1e-6) * self._h:
            output.SetFromVector(self._present_cache.Eval(context)[1].reshape(-1))
            return
        output.SetFromVector(context.get_discrete_state(self._tau_index).value())

    def _write(self, context, sample, weights, tau_out, e_v_out) -> None:
        """The sampling event's new state: s_k and t_k, [Ŵ_k, r_k], τ_k, e_v."""
        K, n = self._K, self._n
        signals, tau, e_v, r, w = self._present_cache.Eval(context)
        sample[:-1] = signals.reshape(-1)
        sample[-1] = context.get_time()
        size = K * n * self._width
        weights[:size] = w.reshape(-1)
        weights[size:] = r.reshape(-1)
        tau_out[:] = tau.reshape(-1)
        e_v_out[:] = e_v.reshape(-1)

    def _update(self, context, state) -> None:
        self._write(context, state.get_mutable_value(self._sample_index),
                    state.get_mutable_value(self._weights_index),
                    state.get_mutable_value(self._tau_index),
                    state.get_mutable_value(self._e_v_index))

    def initialize_sample(self, context) -> None:
        """s_k, τ_k, e_v and r_k from this context's inputs, as
        the sampling event at its time does (ControllerBase.initialize_sample)."""
        state = context.get_discrete_state()
        sample, weights = state.get_value(self._sample_index).copy(), \
            state.get_value(self._weights_index).copy()
        tau, e_v = np.empty(self._K * self._n), np.empty(self._K * self._n)
        sample[-1] = context.get_time()  # Ŵ(t) = Ŵ_k at the context's time
        context.SetDiscreteState(self._sample_index, sample)
        self._write(context, sample, weights, tau, e_v)
        for index, value in ((self._sample_index, sample), (self._weights_index, weights),
                             (self._tau_index, tau), (self._e_v_index, e_v)):
            context.SetDiscreteState(index, value)

    def weight_norms(self, w: np.ndarray) -> np.ndarray:
        """[‖Ŵ_D‖, ‖Ŵ_C‖, ‖Ŵ_G‖] per member (K, 3) of Ŵ_row (K, n, 2nm + m)."""
        nm = self._n * self._m
        squares = np.square(w).sum(axis=1)
        return np.sqrt(np.stack([squares[:, :nm].sum(axis=1), squares[:, nm:2 * nm].sum(axis=1),
                                 squares[:, 2 * nm:].sum(axis=1)], axis=1))
