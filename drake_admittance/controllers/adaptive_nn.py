"""Adaptive RBF neural-network controller (eqs. 25–26, 31–32)."""

from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import ValueProducer

from drake_admittance.common.validation import (
    choices,
    per_joint,
    require_nonnegative,
    require_positive,
)
from drake_admittance.controllers.base import ControllerBase
from drake_admittance.controllers.rbf import RbfConfig, RbfFeatures, SharedRbfFeatures
from drake_admittance.controllers.tracking_law import (
    ROBUST_TERMS,
    check_tracking_gains,
    tracking_gains,
)

WEIGHT_UPDATES = ("continuous", "per_period")


@dataclass
class NetworkGains:
    """Learning rate Θ and σ-modification δ of one network, per joint (row i)."""

    # Learning rate Θ per joint.
    theta: list[float] = field(default_factory=lambda: [0.01])
    # σ-modification δ per joint: the weights' leakage −Θδŵ.
    delta: list[float] = field(default_factory=lambda: [15.0])

    def check(self, n: int, where: str) -> None:
        require_positive(per_joint(self.theta, n, f"{where}.theta"), f"{where}.theta")
        require_nonnegative(per_joint(self.delta, n, f"{where}.delta"), f"{where}.delta")


@choices(robust_term=ROBUST_TERMS, weight_update=WEIGHT_UPDATES)
@dataclass
class AdaptiveNNConfig:
    """Gains of the adaptive RBF controller; the defaults are the paper's
    (section IV-A) where they are scalar."""

    # Sliding-variable gain K [1/s] in e_v = ė_q + K e_q.
    K: list[float] = field(default_factory=lambda: [10.0])
    # Feedback gain K_v [N·m·s/rad]; Baxter: [5, 6, 5, 4, 1, 1, 1].
    K_v: list[float] = field(default_factory=lambda: [5.0])
    # Robust gain K_s [N·m].
    K_s: list[float] = field(default_factory=lambda: [2.0])
    # "sign": the literal K_s sgn(e_v); "boundary_layer": K_s tanh(e_v / φ);
    # "none": no robust term.
    robust_term: str = "boundary_layer"
    # Boundary-layer width φ [rad/s] per joint. Narrower is closer to sgn but
    # stiffer: in continuous time on the Baxter (wrist inertia ~1e-3 kg·m²)
    # 0.05 costs ~19,000 integrator steps per simulated second, 0.2 ~5,300,
    # 1.0 ~1,700; with a sampled controller (control_period h) it must keep
    # (K_v + K_s/φ)·h/I < 2 on every joint (tracking_law.sampled_loop_factors).
    boundary_width: list[float] = field(default_factory=lambda: [0.2])
    # Coefficient of e_q in eq. (26). +1 makes the Lyapunov cross terms cancel
    # (see AdaptiveNNController); the paper prints −1.
    e_q_coupling: float = 1.0
    # Subtract the estimated external torque, as eq. (26) does.
    tau_ext_feedforward: bool = True
    # How the weights follow the update laws (31)-(32): "continuous" (the
    # default): continuous states under the error-controlled integrator;
    # "per_period" (sampled controller only, control_period > 0): the exact
    # solution over each period as discrete state (AdaptiveNNController).
    weight_update: str = "continuous"
    # Update-law gains of the inertia network D̂(q).
    D: NetworkGains = field(default_factory=NetworkGains)
    # Update-law gains of the Coriolis network Ĉ(q, q̇).
    C: NetworkGains = field(default_factory=NetworkGains)
    # Update-law gains of the gravity network Ĝ(q).
    G: NetworkGains = field(default_factory=NetworkGains)
    # Layout of the networks' Gaussian nodes.
    rbf: RbfConfig = field(default_factory=RbfConfig)

    def check(self, n: int, where: str) -> None:
        check_tracking_gains(self, n, where)


def position_ranges(
    rbf: RbfConfig, limits: tuple[np.ndarray, np.ndarray], n: int
) -> tuple[np.ndarray, np.ndarray]:
    """The RBF position range: the config's, or the joint limits (±π where
    infinite)."""
    if rbf.q_min or rbf.q_max:
        return per_joint(rbf.q_min, n), per_joint(rbf.q_max, n)
    lower = np.where(np.isfinite(limits[0]), limits[0], -np.pi)
    upper = np.where(np.isfinite(limits[1]), limits[1], np.pi)
    return lower, upper


class AdaptiveNNController(ControllerBase):
    """Adaptive RBF neural-network tracking controller with saturation
    compensation and external-torque feed-forward.

    Errors (eq. 25), with q_r the reference from the admittance model::

        e_q = q_r − q,  α = q̇_r + K e_q,  e_v = α − q̇ = ė_q + K e_q,
        α̇ = q̈_r + K (q̇_r − q̇).

    Control law (eq. 26, coupling sign corrected)::

        τ = +e_q + D̂ α̇ + Ĉ α + Ĝ − τ̂_ext + K_v (e_v + ξ) + K_s sgn(e_v)

    Networks (eq. 31), layout of the weights (state vector, in this order):

    - Ŵ_D: n·n·m entries, ŵ_D[i, j, :] ∈ Rᵐ, D̂_ij = ŵ_D[i, j]ᵀ S(q);
    - Ŵ_C: n·n·m entries, Ĉ_ij = ŵ_C[i, j]ᵀ S_C(q, q̇);
    - Ŵ_G: n·m entries, Ĝ_i = ŵ_G[i]ᵀ S(q);

    each flattened in C order. Update laws (eq. 32 with σ-modification −δŴ,
    since the printed −δW̃ needs the unknown ideal weights)::

        dŵ_D[i, j]/dt = Θ_D,i (S(q) α̇_j e_v,i − δ_D,i ŵ_D[i, j])
        dŵ_C[i, j]/dt = Θ_C,i (S_C(q, q̇) α_j e_v,i − δ_C,i ŵ_C[i, j])
        dŵ_G[i]/dt    = Θ_G,i (S(q) e_v,i − δ_G,i ŵ_G[i])

    **Derivation of the e_q sign.** With the robot D q̈ + C q̇ + G = τ_a +
    τ_ext (friction folded into the unknown model), τ_a = τ + Δτ and
    e_v = α − q̇::

        D ė_v = D α̇ + C α + G − C e_v − τ − Δτ − τ_ext.

    Substituting τ with the coupling term s·e_q::

        D ė_v = −D̃ α̇ − C̃ α − G̃ − C e_v − s e_q − K_v(e_v + ξ)
                − K_s sgn(e_v) − Δτ − Δτ_e,

    with X̃ = X̂ − X and Δτ_e = τ_ext − τ̂_ext. For
    V = ½ e_qᵀe_q + ½ e_vᵀ D e_v + ½ ξᵀξ + Σ ½ tr(W̃ᵀΘ⁻¹W̃), using
    ė_q = e_v − K e_q and the skew symmetry of Ḋ − 2C::

        V̇ = −e_qᵀK e_q + e_qᵀe_v − s e_vᵀe_q − e_vᵀK_v(e_v + ξ) − … ,

    so the cross terms cancel only for s = +1; the printed −e_q would
    double them instead. The network terms −e_vᵀW̃ᵀSα̇ cancel against
    tr(W̃ᵀΘ⁻¹ dŴ/dt) with the update laws above. ``e_q_coupling`` keeps the
    printed sign available for ablation.

    The robust term is the literal K_s sgn(e_v) (``robust_term: sign``), or
    the boundary layer K_s tanh(e_v/φ) that practitioners use.

    Ports: the controller contract (see ``controller_base``); ``tau``
    depends on every input and the weights, ``e_v`` on q_r, v_r and x. An
    extra output ``weights_norm`` [3] gives the Frobenius norms of Ŵ_D, Ŵ_C
    and Ŵ_G.

    State: the weights [Ŵ_D, Ŵ_C, Ŵ_G], 2n²m + nm entries, Ŵ(0) = 0.

    **Per-period weight update** (``weight_update: per_period``, sampled
    controller only). In the sampled loop the update laws above are, per
    weight, dŵ/dt = F_k − a ŵ on [t_k, t_{k+1}), with a = Θ_i δ_i and the
    forcing F_k (Θ_i S α̇_j e_v,i and its C, G analogues) a constant,
    since every signal in it is the sample s_k. A linear ODE with constant
    coefficients has the exact solution::

        ŵ(t) = e^{−a (t − t_k)} ŵ(t_k) + (1 − e^{−a (t − t_k)})/a · F_k
               (a = 0, i.e. δ = 0: ŵ(t_k) + (t − t_k) F_k),

    so the weights are then discrete state [F_k, Ŵ(t_k), t_k] held with the
    sample (and Ŵ(t_k + h) from it, which the next sample reads), and Ŵ(t)
    at any t in the period is that formula: the same law,
    solved exactly where the continuous default integrates it to the
    integrator's accuracy. The torque at t_{k+1} uses Ŵ(t_{k+1}) from it,
    as the default uses the integrated Ŵ(t_{k+1}). The integrator then
    carries the plant alone, not the 2n²m + nm weights.
    """

    def __init__(
        self,
        n: int,
        config: AdaptiveNNConfig,
        position_limits: tuple[np.ndarray, np.ndarray],
        sample_period: float = 0.0,
        direct_output: bool = False,
    ):
        self._gains = tracking_gains(config, n)
        m = config.rbf.num_nodes
        self._m = m
        self._sizes = (n * n * m, n * n * m, n * m)
        num_weights = sum(self._sizes)
        self._num_weights = num_weights
        self._per_period = config.weight_update == "per_period"
        # Sampled: the forcing term of the update laws is held with s_k; per
        # period also the weights at t_k, t_k itself and the weights at
        # t_k + h, where the next sample's law reads them.
        held = 3 * num_weights + 1 if self._per_period else num_weights
        super().__init__(n, self._gains.K, sample_period, held_size=held,
                         direct_output=direct_output)
        gains = {}
        for name in ("D", "C", "G"):
            g = getattr(config, name)
            gains[name] = (per_joint(g.theta, n), per_joint(g.delta, n))

        self._declare_features(config, position_limits, n)
        # Rates of the update laws: Θ_D, Θ_C, Θ_G per row i [3, n], and Θ_i δ_i
        # per weight.
        self._theta_rows = np.stack([gains[k][0] for k in "DCG"])
        width = self._declare_layout(n, m)
        self._forcing_outer = np.empty((3 * n, width))
        self._decay = np.concatenate([
            np.repeat(gains[k][0] * gains[k][1], size // n)
            for k, size in zip("DCG", self._sizes, strict=True)
        ])
        if not self._per_period:
            self.DeclareContinuousState(num_weights)
        else:
            self._declare_per_period(sample_period, n, m)
        self._declare_caches_and_ports()

    def _declare_features(self, config: AdaptiveNNConfig, position_limits, n: int) -> None:
        """S(q) and S_C(q, q̇): RBF centres spread over the joint ranges (and
        ±v_max); S_C's box extends S's by the velocities."""
        lower, upper = position_ranges(config.rbf, position_limits, n)
        v_max = np.full(n, config.rbf.v_max)
        self.features_q = RbfFeatures(lower, upper, config.rbf.num_nodes, config.rbf.width_factor)
        self.features_qv = RbfFeatures(
            np.concatenate([lower, -v_max]),
            np.concatenate([upper, v_max]),
            config.rbf.num_nodes,
            config.rbf.width_factor,
        )
        # S(q) and S_C(q, q̇) together: S_C's box extends S's by the velocities.
        self._features = SharedRbfFeatures([self.features_q, self.features_qv])

    def _declare_layout(self, n: int, m: int) -> int:
        """The index maps between the weight state and the row layout Ŵ_row
        [n, 2nm + m]; returns its width 2nm + m."""
        num_weights = self._num_weights
        # _row_index[i]: the state indices of row i of Ŵ_row = [Ŵ_D, Ŵ_C, Ŵ_G]
        # [n, 2nm + m] (blocks n × n·m, n × n·m, n × m), i.e. of
        # [ŵ_D[i], ŵ_C[i], ŵ_G[i]] flattened.
        a = self._sizes[0]
        index = np.arange(num_weights)
        self._row_index = np.concatenate([
            index[:2 * a].reshape(2, n, n * m).transpose(1, 0, 2).reshape(n, 2 * n * m),
            index[2 * a:].reshape(n, m),
        ], axis=1)
        # _forcing_index: where each weight's forcing sits in the outer
        # product (Θ e_v) ⊗ r [3n, 2nm + m] of the rates of rows D, C, G and
        # the regressor: F_D[i] is row i against φ_D, F_C[i] row n + i
        # against φ_C, F_G[i] row 2n + i against S(q).
        width = 2 * n * m + m
        rows = np.arange(n)[:, None] * width
        self._forcing_index = np.concatenate([
            (rows + np.arange(n * m)).ravel(),
            (rows + n * width + n * m + np.arange(n * m)).ravel(),
            (rows + 2 * n * width + 2 * n * m + np.arange(m)).ravel(),
        ])
        return width

    def _declare_per_period(self, sample_period: float, n: int, m: int) -> None:
        """The held weights' layout, rates and propagation of per-period
        updates, and the cache of the weights at the context's time."""
        # Per period the weights are held in the row layout Ŵ_row
        # [n, 2nm + m], with their rates a = Θδ and the learning rates
        # Θ per entry in the same layout; the torque is then Ŵ_row r and
        # the forcing (Θ e_v) ⊗ r, with no gather.
        self._decay_row = self._decay.take(self._row_index)
        self._theta_row = np.concatenate([
            np.repeat(self._theta_rows[b][:, None], width, axis=1)
            for b, width in enumerate((n * m, n * m, m))], axis=1)
        # e^{−a δt} and (1 − e^{−a δt})/a for δt = h, and for the last
        # other δt.
        self._coefficients_h = self._propagation_coefficients(sample_period)
        self._coefficients_other = (None, None)
        # Ŵ_row at the context's time, for the torque, the sample and the norms.
        self._weights_cache = self.DeclareCacheEntry(
            description="weights at the context's time",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(object()),
                calc=lambda context, value: value.set_value(
                    self._propagated_weights(context)),
            ),
            prerequisites_of_calc={self.discrete_state_ticket(self._sample_index),
                                   self.time_ticket()},
        )

    def _declare_caches_and_ports(self) -> None:
        """The law's outputs, the cache of its signal terms and the weights'
        norms port."""
        self._declare_outputs(
            self._tickets(self._q_r, self._v_r, self._a_r, self._x, self._tau_ext_hat, self._xi)
            | {self.xc_ticket()}
        )
        # The errors and RBF features depend on the law's signals only (in
        # sampled-data mode: on the sample, so they are computed once per
        # period); the torque adds the weights, and the update laws' forcing
        # is computed from them with each derivative (in sampled-data mode
        # it is held with the sample).
        self._signal_terms_cache = self.DeclareCacheEntry(
            description="errors and RBF features",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(object()),
                calc=lambda context, value: value.set_value(self._compute_signal_terms(context)),
            ),
            prerequisites_of_calc=self.signal_tickets(),
        )
        self.DeclareVectorOutputPort(
            "weights_norm",
            3,
            lambda context, output: output.SetFromVector(
                self.weight_norms(self._weight_vector(context))
            ),
            prerequisites_of_calc=(
                {self.discrete_state_ticket(self._sample_index), self.time_ticket()}
                if self._per_period else {self.xc_ticket()}),
        )

    @property
    def num_nodes(self) -> int:
        return self._m

    @property
    def weight_update(self) -> str:
        """"continuous" or "per_period" (see the class docstring)."""
        return "per_period" if self._per_period else "continuous"

    def weights(self, context) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(Ŵ_D [n, n, m], Ŵ_C [n, n, m], Ŵ_G [n, m]) from the context."""
        return self.unpack(np.array(self._weight_vector(context)))

    def _weight_vector(self, context) -> np.ndarray:
        """Ŵ at the context's time: the continuous state, or per period the
        exact solution from the held [F_k, Ŵ(t_k), t_k]."""
        if not self._per_period:
            return context.get_continuous_state_vector().value()
        w = np.empty(self._num_weights)
        w[self._row_index] = self._weights_cache.Eval(context)
        return w

    def _row_weights(self, context) -> np.ndarray:
        """Ŵ_row [n, 2nm + m] at the context's time (see
        :meth:`_compute_signal_terms`)."""
        if not self._per_period:
            return context.get_continuous_state_vector().value().take(self._row_index)
        return self._weights_cache.Eval(context)

    def _propagated_weights(self, context) -> np.ndarray:
        W, shape = self._num_weights, self._row_index.shape
        held = self.held(context)
        dt = context.get_time() - held[2 * W]
        h = self.sample_period
        if abs(dt - h) <= 1e-9 * h:
            return held[2 * W + 1:].reshape(shape)  # Ŵ(t_k + h), from the event
        decay, gain = self._coefficients(dt)
        forcing, w = held[:W].reshape(shape), held[W:2 * W].reshape(shape)
        return decay * w + gain * forcing

    def _propagation_coefficients(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(e^{−a dt}, (1 − e^{−a dt})/a) per weight in the row layout (dt
        where a = 0)."""
        a_dt = self._decay_row * dt
        gain = np.full_like(a_dt, dt)
        positive = a_dt > 0
        gain[positive] = -np.expm1(-a_dt[positive]) / self._decay_row[positive]
        return np.exp(-a_dt), gain

    def _coefficients(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        h = self.sample_period
        if abs(dt - h) <= 1e-9 * h:
            return self._coefficients_h
        cached_dt, coefficients = self._coefficients_other
        if cached_dt != dt:
            coefficients = self._propagation_coefficients(dt)
            self._coefficients_other = (dt, coefficients)
        return coefficients

    def propagate_weights(self, w: np.ndarray, forcing: np.ndarray, dt: float) -> np.ndarray:
        """ŵ(t + dt) = e^{−a dt} ŵ(t) + (1 − e^{−a dt})/a · F, a = Θδ per
        weight (dt F where a = 0), for weights and forcing flattened like the
        continuous state: the update laws solved exactly with the forcing F
        held."""
        a_dt = self._decay * dt
        gain = np.full_like(a_dt, dt)
        positive = a_dt > 0
        gain[positive] = -np.expm1(-a_dt[positive]) / self._decay[positive]
        return np.exp(-a_dt) * w + gain * forcing

    def unpack(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        n, m = self._n, self._m
        a, b, _ = self._sizes
        return (
            w[:a].reshape(n, n, m),
            w[a : a + b].reshape(n, n, m),
            w[a + b :].reshape(n, m),
        )

    def weight_norms(self, w: np.ndarray) -> np.ndarray:
        """[‖Ŵ_D‖, ‖Ŵ_C‖, ‖Ŵ_G‖] (Frobenius) of a weight vector."""
        a, b, _ = self._sizes
        return np.sqrt(np.add.reduceat(np.square(w), [0, a, a + b]))

    def _compute_signal_terms(self, context, signals: np.ndarray | None = None):
        """(e_q, e_v, r) at :meth:`signals` (or the given ones), with the
        networks' regressor r = [φ_D, φ_C, S(q)] (2nm + m entries)::

            φ_D = α̇ ⊗ S(q),  φ_C = α ⊗ S_C(q, q̇)   (Kronecker products),

        so that D̂ α̇ + Ĉ α + Ĝ = Ŵ_row r, where row i of Ŵ_row is
        [ŵ_D[i], ŵ_C[i], ŵ_G[i]] flattened (ŵ_D[i, j, k] multiplies α̇_j S_k)."""
        if signals is None:
            signals = self.signals(context)
        n, m = self._n, self._m
        e_q, e_v, rates = self._error_terms(signals)
        S = self._features(signals[: 2 * n])  # [S(q), S_C(q, q̇)]
        r = np.empty(2 * n * m + m)
        # [α̇, α] ⊗ [S(q), S_C(q, q̇)], row by row.
        np.multiply(rates.reshape(2, n)[::-1, :, None], S[:, None, :],
                    out=r[: 2 * n * m].reshape(2, n, m))
        r[2 * n * m :] = S[0]
        return e_q, e_v, r

    def _forcing(self, e_v, r, out: np.ndarray | None = None) -> np.ndarray:
        """The forcing term F of the update laws (dŴ/dt = F − Θδ Ŵ), flattened
        like the weights; written into ``out`` when given. With the regressor
        r = [φ_D, φ_C, S(q)] of :meth:`_compute_signal_terms`::

            F_D[i, :] = Θ_D,i e_v,i φ_D,  F_C[i, :] = Θ_C,i e_v,i φ_C,
            F_G[i, :] = Θ_G,i e_v,i S(q),

        i.e. F_D[i, j, k] = Θ_D,i e_v,i α̇_j S_k(q) (and the C analogue):
        one outer product of the rates [Θ_D e_v, Θ_C e_v, Θ_G e_v] with r in
        a scratch buffer, then a gather of the blocks (so, like the RBF
        features, not for concurrent threads)."""
        if out is None:
            out = np.empty(self._num_weights)
        np.multiply.outer((self._theta_rows * e_v).ravel(), r, out=self._forcing_outer)
        np.take(self._forcing_outer.ravel(), self._forcing_index, out=out)
        return out

    def calc_torque(self, context, signals: np.ndarray | None = None) -> np.ndarray:
        if signals is None:
            terms = self._signal_terms_cache.Eval(context)
        else:
            terms = self._compute_signal_terms(context, signals)
        return self._torque(context, *terms)

    def _step(self, context, signals: np.ndarray) -> tuple:
        """(signals, τ, e_v, r, Ŵ_row) of the law at ``signals`` and the
        weights at the context's time."""
        e_q, e_v, r = self._compute_signal_terms(context, signals)
        w = self._row_weights(context)
        return signals, self._tracking_torque(context, self._gains, e_q, e_v, w @ r), e_v, r, w

    def _present_law(self, context) -> tuple:
        return self._step(context, self._read_signals(context))

    def calc_sample(self, context, signals: np.ndarray) -> tuple[np.ndarray, ...]:
        _, tau, e_v, r, _ = self._step(context, signals)
        return tau, self._forcing(e_v, r)

    def _write_held(self, context, present: tuple, tau: np.ndarray, e_v_out: np.ndarray,
                    out: np.ndarray) -> None:
        # τ_k and e_v, then the update laws' forcing written in place (per
        # period, in the row layout, then Ŵ_row(t_k) and t_k).
        _, tau_k, e_v, r, w = present if self.direct_output else self._step(context, present[0])
        tau[:] = tau_k
        e_v_out[:] = e_v
        if not self._per_period:
            self._forcing(e_v, r, out=out)
            return
        W, shape = self._num_weights, self._row_index.shape
        forcing = out[:W].reshape(shape)
        np.multiply(self._theta_row, e_v[:, None], out=forcing)
        forcing *= r
        out[W:2 * W] = w.ravel()
        out[2 * W] = context.get_time()
        # Ŵ(t_k + h) = e^{−a h} Ŵ(t_k) + (1 − e^{−a h})/a F_k.
        decay, gain = self._coefficients_h
        w_next = out[2 * W + 1:].reshape(shape)
        np.multiply(decay, w, out=w_next)
        w_next += gain * forcing

    def _torque(self, context, e_q, e_v, r) -> np.ndarray:
        # D̂ α̇ + Ĉ α + Ĝ = Ŵ_row r.
        return self._tracking_torque(context, self._gains, e_q, e_v,
                                     self._row_weights(context) @ r)

    def _calc_e_v(self, context, output) -> None:
        # Continuous time (a sampled controller's e_v is a state output port).
        output.SetFromVector(self._signal_terms_cache.Eval(context)[1])

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        # dŴ/dt = F − Θδ Ŵ, with F held (sampled) or written into dŴ/dt first.
        if self._per_period:
            return  # no continuous state
        w = context.get_continuous_state_vector().value()
        dw = derivatives.get_mutable_vector().get_mutable_value()
        if self.sample_period > 0:
            np.multiply(self._decay, w, out=dw)
            np.subtract(self.held(context), dw, out=dw)
        else:
            self._forcing(*self._signal_terms_cache.Eval(context)[1:], out=dw)
            np.subtract(dw, self._decay * w, out=dw)
