"""Adaptive RBF neural-network controller (eqs. 25–26, 31–32), for one run
or K members side by side (see ``controllers.base``)."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import ValueProducer

from drake_admittance.common.validation import per_joint
from drake_admittance.controllers.adaptive_nn_config import (
    WEIGHT_UPDATES,
    AdaptiveNNConfig,
    NetworkGains,
    position_ranges,
)
from drake_admittance.controllers.base import ControllerBase
from drake_admittance.controllers.members import as_members, require_shared
from drake_admittance.controllers.rbf import RbfFeatures, SharedRbfFeatures
from drake_admittance.controllers.tracking_law import member_tracking_gains

__all__ = ["WEIGHT_UPDATES", "AdaptiveNNConfig", "AdaptiveNNController", "NetworkGains",
           "position_ranges"]

# The fields of the config that are the controller's structure: equal for
# every member.
SHARED_FIELDS = ("robust_term", "e_q_coupling", "tau_ext_feedforward", "weight_update",
                 "rbf.num_nodes")


def member_limits(position_limits, num_members: int) -> list:
    """The members' (lower, upper) joint limits: a list of K pairs as given,
    or one pair (its lower limits a vector) for every member."""
    if isinstance(position_limits, list) and np.ndim(position_limits[0][0]) == 1:
        if len(position_limits) != num_members:
            raise ValueError(f"controller: {len(position_limits)} position limits for "
                             f"{num_members} members")
        return position_limits
    return [position_limits] * num_members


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

    Ports: the controller contract (see ``controllers.base``); ``tau``
    depends on every input and the weights, ``e_v`` on q_r, v_r and x. An
    extra output ``weights_norm`` [3] gives the Frobenius norms of Ŵ_D, Ŵ_C
    and Ŵ_G.

    State: the weights [Ŵ_D, Ŵ_C, Ŵ_G], 2n²m + nm entries, Ŵ(0) = 0.

    **Members.** ``config`` may be a list of K configs and
    ``position_limits`` a list of K (lower, upper) pairs (or one pair for
    all): the controller is then K of these controllers side by side on the
    member axis of ``controllers.base`` (every port K times as wide,
    ``weights_norm`` [3K], member k's three norms at 3k), and one config is
    K = 1 of the same code. Member k has its own gains K, K_v, K_s, φ, Θ,
    δ and RBF box (position range, v_max, width factor); ``robust_term``,
    ``e_q_coupling``, ``tau_ext_feedforward``, ``weight_update`` and
    ``rbf.num_nodes`` are structure, the same for every member. The
    weights are K blocks of 2n²m + nm entries, member k's at
    k (2n²m + nm), each in the layout above; every array of the law below
    has a leading member axis.

    **Per-period weight update** (``weight_update: per_period``, sampled
    controller only). In the sampled loop the update laws above are, per
    weight, dŵ/dt = F_k − a ŵ on [t_k, t_{k+1}), with a = Θ_i δ_i and the
    forcing F_k (Θ_i S α̇_j e_v,i and its C, G analogues) a constant,
    since every signal in it is the sample s_k. A linear ODE with constant
    coefficients has the exact solution::

        ŵ(t) = e^{−a (t − t_k)} ŵ(t_k) + (1 − e^{−a (t − t_k)})/a · F_k
               (a = 0, i.e. δ = 0: ŵ(t_k) + (t − t_k) F_k),

    so the weights are then discrete state [Ŵ(t_k), r_k, t_k] held with
    the sample, F_k being (Θ e_v) ⊗ r_k with the e_v held beside it (the
    regressor r_k of :meth:`_compute_signal_terms`), and Ŵ(t) at any t in
    the period is that formula (at t_{k+1} it is the Ŵ(t_{k+1}) the next
    sample holds): the same law,
    solved exactly where the continuous default integrates it to the
    integrator's accuracy. The torque at t_{k+1} uses Ŵ(t_{k+1}) from it,
    as the default uses the integrated Ŵ(t_{k+1}). The integrator then
    carries the plant alone, not the 2n²m + nm weights.
    """

    def __init__(
        self,
        n: int,
        config: AdaptiveNNConfig | list[AdaptiveNNConfig],
        position_limits,
        sample_period: float = 0.0,
        direct_output: bool = False,
    ):
        configs = as_members(config)
        require_shared(configs, SHARED_FIELDS)
        K = len(configs)
        self._gains = member_tracking_gains(configs, n)
        m = configs[0].rbf.num_nodes
        self._m = m
        self._sizes = (n * n * m, n * n * m, n * m)
        num_weights = sum(self._sizes)
        self._num_weights = num_weights  # per member
        self._width = 2 * n * m + m
        self._per_period = configs[0].weight_update == "per_period"
        if self._per_period and not sample_period > 0:
            raise ValueError("controller.weight_update: per_period needs a sampled "
                             "controller (a control period > 0)")
        # Sampled: the forcing term of the update laws is held with s_k; per
        # period instead the weights and the regressor at t_k, and t_k.
        held = K * (num_weights + self._width) + 1 if self._per_period else K * num_weights
        super().__init__(n, self._gains.K, sample_period, held_size=held,
                         direct_output=direct_output, num_members=K)
        self._declare_features(configs, member_limits(position_limits, K), n)
        self._declare_update_laws(configs, n)
        self._declare_layout(n, m)
        if not self._per_period:
            self.DeclareContinuousState(K * num_weights)
        else:
            self._declare_per_period(sample_period, n, m)
        self._declare_caches_and_ports()

    def _declare_features(self, configs: list[AdaptiveNNConfig], limits: list, n: int) -> None:
        """S(q) and S_C(q, q̇) of every member: RBF centres spread over the
        joint ranges (and ±v_max); S_C's box extends S's by the velocities.
        ``features_q`` and ``features_qv`` are member 0's."""
        self.member_features = []
        for config, member_limits_k in zip(configs, limits, strict=True):
            rbf = config.rbf
            lower, upper = position_ranges(rbf, member_limits_k, n)
            v_max = np.full(n, rbf.v_max)
            self.member_features.append([
                RbfFeatures(lower, upper, rbf.num_nodes, rbf.width_factor),
                RbfFeatures(np.concatenate([lower, -v_max]), np.concatenate([upper, v_max]),
                            rbf.num_nodes, rbf.width_factor),
            ])
        self.features_q, self.features_qv = self.member_features[0]
        # S(q) and S_C(q, q̇) of every member together.
        self._features = SharedRbfFeatures(self.member_features)

    def _declare_update_laws(self, configs: list[AdaptiveNNConfig], n: int) -> None:
        """Rates of the update laws: Θ_D, Θ_C, Θ_G per row i [K, 3, n], and
        a = Θ_i δ_i per weight [K (2n²m + nm)] in the state's layout."""
        theta_rows, decay = [], []
        for config in configs:
            gains = [(per_joint(getattr(config, b).theta, n),
                      per_joint(getattr(config, b).delta, n)) for b in "DCG"]
            theta_rows.append(np.stack([theta for theta, _ in gains]))
            decay.append(np.concatenate([
                np.repeat(theta * delta, size // n)
                for (theta, delta), size in zip(gains, self._sizes, strict=True)]))
        self._theta_rows = np.array(theta_rows)
        self._decay = np.concatenate(decay)

    def _declare_layout(self, n: int, m: int) -> None:
        """The index maps between the weight state and the row layout Ŵ_row
        [K, n, 2nm + m]."""
        K, num_weights, width = self.num_members, self._num_weights, self._width
        # _row_index[k, i]: the state indices of row i of member k's
        # Ŵ_row = [Ŵ_D, Ŵ_C, Ŵ_G] [n, 2nm + m] (blocks n × n·m, n × n·m,
        # n × m), i.e. of [ŵ_D[i], ŵ_C[i], ŵ_G[i]] flattened.
        a = self._sizes[0]
        index = np.arange(num_weights)
        rows = np.concatenate([
            index[:2 * a].reshape(2, n, n * m).transpose(1, 0, 2).reshape(n, 2 * n * m),
            index[2 * a:].reshape(n, m),
        ], axis=1)
        self._row_index = rows[None] + (num_weights * np.arange(K))[:, None, None]
        # _forcing_index: where each weight's forcing sits in the outer
        # products (Θ e_v) ⊗ r [K, 3n, 2nm + m] of the rates of rows D, C, G
        # and the regressor: F_D[i] is row i against φ_D, F_C[i] row n + i
        # against φ_C, F_G[i] row 2n + i against S(q).
        rows = np.arange(n)[:, None] * width
        forcing_index = np.concatenate([
            (rows + np.arange(n * m)).ravel(),
            (rows + n * width + n * m + np.arange(n * m)).ravel(),
            (rows + 2 * n * width + 2 * n * m + np.arange(m)).ravel(),
        ])
        self._forcing_index = (forcing_index[None]
                               + (3 * n * width * np.arange(K))[:, None]).ravel()
        self._forcing_outer = np.empty((K, 3 * n, width))
        # Where each member's [‖Ŵ_D‖², ‖Ŵ_C‖², ‖Ŵ_G‖²] sums start.
        self._norm_starts = (num_weights * np.arange(K)[:, None]
                             + np.array([0, a, 2 * a])).ravel()

    def _declare_per_period(self, sample_period: float, n: int, m: int) -> None:
        """The held weights' rates and propagation of per-period updates, and
        the cache of the weights at the context's time."""
        # Per period the weights are held in the row layout Ŵ_row
        # [K, n, 2nm + m], with their rates a = Θδ and the learning rates
        # Θ per entry in the same layout; the torque is then Ŵ_row r and
        # the forcing (Θ e_v) ⊗ r, with no gather.
        self._decay_row = self._decay.take(self._row_index)
        self._theta_row = np.concatenate([
            np.repeat(self._theta_rows[:, b, :, None], width, axis=2)
            for b, width in enumerate((n * m, n * m, m))], axis=2)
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
            prerequisites_of_calc=self._per_period_tickets(),
        )

    def _per_period_tickets(self) -> set:
        return {self.discrete_state_ticket(self._sample_index),
                self.discrete_state_ticket(self._e_v_index), self.time_ticket()}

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
            3 * self.num_members,
            lambda context, output: output.SetFromVector(
                self.weight_norms(self._weight_vector(context))
            ),
            prerequisites_of_calc=(
                self._per_period_tickets() if self._per_period else {self.xc_ticket()}),
        )

    @property
    def num_nodes(self) -> int:
        return self._m

    @property
    def weight_update(self) -> str:
        """"continuous" or "per_period" (see the class docstring)."""
        return "per_period" if self._per_period else "continuous"

    def weights(self, context) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(Ŵ_D [n, n, m], Ŵ_C [n, n, m], Ŵ_G [n, m]) from the context; with
        K > 1 members each with a leading member axis [K, …]."""
        w = np.array(self._weight_vector(context))
        return self.unpack(w if self.num_members == 1 else w.reshape(self.num_members, -1))

    def _weight_vector(self, context) -> np.ndarray:
        """Ŵ of every member at the context's time, flattened like the
        continuous state: that state, or per period the exact solution from
        the held [Ŵ(t_k), r_k, t_k]."""
        if not self._per_period:
            return context.get_continuous_state_vector().value()
        w = np.empty(self.num_members * self._num_weights)
        w[self._row_index] = self._weights_cache.Eval(context)
        return w

    def _row_weights(self, context) -> np.ndarray:
        """Ŵ_row [K, n, 2nm + m] at the context's time (see
        :meth:`_compute_signal_terms`)."""
        if not self._per_period:
            return context.get_continuous_state_vector().value().take(self._row_index)
        return self._weights_cache.Eval(context)

    def _propagated_weights(self, context) -> np.ndarray:
        """Ŵ_row(t) = e^{−a (t − t_k)} Ŵ_row(t_k) + (1 − e^{−a (t − t_k)})/a F_k
        with F_k = (Θ e_v) ⊗ r_k of the held e_v and r_k."""
        K, n, width = self._num_members, self._n, self._width
        size = K * self._num_weights
        held = self.held(context)
        w = held[:size].reshape(K, n, width)
        r = held[size:size + K * width].reshape(K, 1, width)
        e_v = context.get_discrete_state(self._e_v_index).value().reshape(K, n)
        decay, gain = self._coefficients(context.get_time() - held[-1])
        forcing = np.multiply(self._theta_row, e_v[:, :, None])
        forcing *= r
        w_now = np.multiply(decay, w)
        w_now += gain * forcing
        return w_now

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

    def unpack(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(Ŵ_D [n, n, m], Ŵ_C [n, n, m], Ŵ_G [n, m]) of one member's weight
        vector, or with leading axes of weights [..., 2n²m + nm]."""
        n, m = self._n, self._m
        a, b, _ = self._sizes
        lead = np.shape(w)[:-1]
        return (
            w[..., :a].reshape(*lead, n, n, m),
            w[..., a : a + b].reshape(*lead, n, n, m),
            w[..., a + b :].reshape(*lead, n, m),
        )

    def weight_norms(self, w: np.ndarray) -> np.ndarray:
        """[‖Ŵ_D‖, ‖Ŵ_C‖, ‖Ŵ_G‖] (Frobenius) of each member, 3K entries, of
        the members' weights flattened like the continuous state."""
        return np.sqrt(np.add.reduceat(np.square(w), self._norm_starts))

    def _compute_signal_terms(self, context, signals: np.ndarray | None = None):
        """(e_q, e_v [K, n], r [K, 2nm + m]) at :meth:`signals` (or the given
        ones), with the networks' regressor r = [φ_D, φ_C, S(q)] per member::

            φ_D = α̇ ⊗ S(q),  φ_C = α ⊗ S_C(q, q̇)   (Kronecker products),

        so that D̂ α̇ + Ĉ α + Ĝ = Ŵ_row r, where row i of Ŵ_row is
        [ŵ_D[i], ŵ_C[i], ŵ_G[i]] flattened (ŵ_D[i, j, k] multiplies α̇_j S_k)."""
        if signals is None:
            signals = self.signals(context)
        K, n, m = self._num_members, self._n, self._m
        e_q, e_v, rates = self._error_terms(signals)
        S = self._features(signals.reshape(K, 5 * n)[:, : 2 * n])  # [K, 2, m]
        r = np.empty((K, self._width))
        # [α̇, α] ⊗ [S(q), S_C(q, q̇)], row by row.
        np.multiply(rates.reshape(K, 2, n)[:, ::-1, :, None], S[:, :, None, :],
                    out=r[:, : 2 * n * m].reshape(K, 2, n, m))
        r[:, 2 * n * m :] = S[:, 0]
        return e_q, e_v, r

    def _forcing(self, e_v, r, out: np.ndarray | None = None) -> np.ndarray:
        """The forcing term F of the update laws (dŴ/dt = F − Θδ Ŵ), flattened
        like the weights; written into ``out`` when given. With the regressor
        r = [φ_D, φ_C, S(q)] of :meth:`_compute_signal_terms`::

            F_D[i, :] = Θ_D,i e_v,i φ_D,  F_C[i, :] = Θ_C,i e_v,i φ_C,
            F_G[i, :] = Θ_G,i e_v,i S(q),

        i.e. F_D[i, j, k] = Θ_D,i e_v,i α̇_j S_k(q) (and the C analogue):
        per member one outer product of the rates [Θ_D e_v, Θ_C e_v,
        Θ_G e_v] with r in a scratch buffer, then a gather of the blocks (so,
        like the RBF features, not for concurrent threads)."""
        if out is None:
            out = np.empty(self._num_members * self._num_weights)
        rates = (self._theta_rows * e_v[:, None, :]).reshape(self._num_members, -1)
        np.multiply(rates[:, :, None], r[:, None, :], out=self._forcing_outer)
        np.take(self._forcing_outer.ravel(), self._forcing_index, out=out)
        return out

    def calc_torque(self, context, signals: np.ndarray | None = None) -> np.ndarray:
        if signals is None:
            terms = self._signal_terms_cache.Eval(context)
        else:
            terms = self._compute_signal_terms(context, signals)
        return self._torque(context, *terms, self._row_weights(context))

    def _step(self, context, signals: np.ndarray) -> tuple:
        """(signals, τ, e_v, r, Ŵ_row) of the law at ``signals`` and the
        weights at the context's time."""
        e_q, e_v, r = self._compute_signal_terms(context, signals)
        w = self._row_weights(context)
        return signals, self._torque(context, e_q, e_v, r, w), e_v, r, w

    def _present_law(self, context) -> tuple:
        return self._step(context, self._read_signals(context))

    def calc_sample(self, context, signals: np.ndarray) -> tuple[np.ndarray, ...]:
        """(τ_k, F_k) at ``signals``: the torque and the update laws' forcing
        (flattened like the weights) a continuous-weight sample holds."""
        _, tau, e_v, r, _ = self._step(context, signals)
        return tau, self._forcing(e_v, r)

    def _write_held(self, context, present: tuple, tau: np.ndarray, e_v_out: np.ndarray,
                    out: np.ndarray) -> None:
        # τ_k and e_v, then the update laws' forcing written in place (per
        # period instead Ŵ_row(t_k), r_k and t_k).
        _, tau_k, e_v, r, w = present if self.direct_output else self._step(context, present[0])
        tau[:] = tau_k
        e_v_out[:] = e_v.reshape(-1)
        if not self._per_period:
            self._forcing(e_v, r, out=out)
            return
        size = w.size
        out[:size] = w.reshape(-1)
        out[size:size + r.size] = r.reshape(-1)
        out[-1] = context.get_time()

    def _torque(self, context, e_q, e_v, r, w) -> np.ndarray:
        """τ [Kn] of eq. (26), with D̂ α̇ + Ĉ α + Ĝ = Ŵ_row r per member."""
        if self._num_members == 1:
            model_terms = w[0] @ r[0]
        else:
            model_terms = np.matmul(w, r[:, :, None])[:, :, 0]
        return self._tracking_torque(context, self._gains, e_q, e_v, model_terms).reshape(-1)

    def _calc_e_v(self, context, output) -> None:
        # Continuous time (a sampled controller's e_v is a state output port).
        output.SetFromVector(self._signal_terms_cache.Eval(context)[1].reshape(-1))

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
