"""Generalized-momentum observer of the external joint torque (eqs. 18–24)."""

from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from drake_admittance.common.member_axis import (
    joint_values,
    member_configs,
    same_for_all,
    scalar_values,
)
from drake_admittance.common.validation import (
    choices,
    per_joint,
    require_nonnegative,
    require_positive,
)
from drake_admittance.friction.joint_friction import FrictionLaw, JointFrictionConfig
from drake_admittance.plant.ensemble_nominal import EnsembleNominalModel
from drake_admittance.plant.nominal_model import NominalModel

CORIOLIS_TRANSPOSE = ("central_difference", "sample_difference")


@choices(coriolis_transpose=CORIOLIS_TRANSPOSE)
@dataclass
class MomentumObserverConfig:
    """Gains of the momentum observer."""

    # Observer gain K_p per joint [1/s]: τ̂_ext follows τ_ext through a
    # first-order filter of time constant 1/K_p.
    K_p: list[float] = field(default_factory=lambda: [3.2])
    # Coulomb friction level per joint of the nominal friction model [N·m],
    # added to the nominal viscous damping as τ_c·tanh(q̇/v_c). Zero (the
    # default) keeps the viscous model of the robot's model file only.
    coulomb_friction: list[float] = field(default_factory=lambda: [0.0])
    # Velocity scale v_c of the smoothed Coulomb term [rad/s].
    coulomb_velocity_scale: float = 0.01
    # How Ḋ q̇ in Cᵀ q̇ = Ḋ q̇ − C q̇ is computed: "central_difference" (two
    # extra mass matrices per evaluation along q̇, error ~1e-9 N·m) or, for
    # the sampled observer only, "sample_difference" (the mass matrices of
    # successive samples: one per period; see MomentumObserver).
    coriolis_transpose: str = "central_difference"
    # None: no friction model besides the above. Else the observer's model
    # of the robot's joint friction, added to τ_fric: the same laws as
    # plant.joint_friction (its ``scale`` models an identification error).
    friction: JointFrictionConfig | None = None

    def check(self, n: int, where: str) -> None:
        require_positive(per_joint(self.K_p, n, f"{where}.K_p"), f"{where}.K_p")
        require_nonnegative(per_joint(self.coulomb_friction, n, f"{where}.coulomb_friction"),
                            f"{where}.coulomb_friction")
        require_positive(self.coulomb_velocity_scale, f"{where}.coulomb_velocity_scale")


class MomentumObserver(LeafSystem):
    """Estimates the external torque from the generalized momentum p = D(q) q̇.

    Equations (18)–(24) of the paper, with friction τ_fric = B q̇ (+ optional
    smoothed Coulomb friction, + an optional friction law of
    ``friction.joint_friction``) from the nominal model::

        p       = D(q) q̇                                              (18)
        dp̂/dt   = τ_a + Cᵀ(q, q̇) q̇ − G(q) − τ_fric + r,              (23)
        r       = K_p (p − p̂)                                          (22)
        τ̂_ext  = r,   so that  dr/dt = K_p (τ_ext − r)                (24)

    Sign convention: τ_ext is the generalized force the environment exerts on
    the robot, D q̈ + C q̇ + G + τ_fric = τ_a + τ_ext. ``Cᵀ q̇`` is the
    transpose term (the gradient of kinetic energy in q), not Drake's bias
    term C q̇.

    τ_a must be the torque the actuators deliver: after saturation and
    including any gravity compensation the robot adds itself. Fed the
    commanded torque instead, every saturated instant reads as an external
    torque.

    The state is initialised by :meth:`set_initial_momentum` (the diagram does
    this) to p̂(0) = p(0), so the start does not look like a collision.

    Members: with the nominal model of K robots (``EnsembleNominalModel``)
    the system is K observers on a leading member axis, the same equations
    evaluated on arrays (K, n), with the model terms of all members from
    one call. ``config`` is then one config (the same numbers for every
    member) or a list of K (member k's K_p, Coulomb friction and friction
    law); the members share ``coriolis_transpose`` and whether a friction
    law exists (and its model), else ValueError naming the field. With a
    :class:`NominalModel` (one robot) K = 1 and ``config`` is one config
    (or a list of one).

    Ports (K members of n joints, member-major: entry k n + i is joint i of
    member k; K = 1 for one robot):

    - input ``x`` [2Kn]: plant state (q [rad] of every member, then q̇
      [rad/s] of every member);
    - input ``tau_applied`` [Kn, N·m]: the torque the actuators deliver;
    - output ``tau_ext_hat`` [Kn, N·m]: τ̂_ext; it depends only on ``x`` and
      the observer state, never on ``tau_applied``, so there is no algebraic
      loop through the controller.

    State: ``p_hat`` [Kn, N·m·s] (continuous time; see below for the sampled mode).

    Sampled-data mode (``sample_period`` h > 0, as the robot's 1 kHz loop):
    the observer is a discrete-time system in the loop. At every t_k it
    integrates eq. (23) over the past period exactly, with what was held
    there (τ_a, which the sampled controller and gravity compensation hold,
    and the model terms of the previous sample), then samples x_k and
    publishes the residual, held until t_{k+1}::

        c       = τ_a[t_{k−1}, t_k) + g(x_{k−1}),   g = Cᵀq̇ − G − τ_fric,
        p̂(t_k) = p_{k−1} + c/K_p + (p̂(t_{k−1}) − p_{k−1} − c/K_p) e^{−K_p h},
        τ̂_ext  = r_k = K_p (p(x_k) − p̂(t_k)),

    the solution of dp̂/dt = c + K_p (p_{k−1} − p̂) over [t_{k−1}, t_k].
    Discrete state: [p̂, p(x_k), g(x_k), t_k] (3Kn + 1) and r_k (Kn), a
    group of its own that the output port reads without a Python call; no
    continuous state. Per period that is one set of mass matrices, bias and gravity
    terms, and nothing in the derivative evaluations. Drake evaluates every
    sampling event at t_k from the state before the events, so a controller
    sampling at t_k reads r_{k−1}: the feed-forward is one period (1 ms)
    late, against the observer's own time constant 1/K_p (0.31 s on the
    Baxter).

    With ``hold_applied_torque`` (for a discrete plant fed the controller's
    direct output, see ``controllers.base``) the torque the plant applies
    over [t_k, t_{k+1}) is the input's value at t_k itself, so the observer
    samples τ_a at t_k with x_k and integrates the next period with it;
    the first group is then [p̂, p(x_k), g(x_k), t_k, τ_a(t_k)] (4Kn + 1).

    With ``coriolis_transpose: sample_difference`` (sampled mode only) the
    Ḋ q̇ of g(x_k) is (D(q_k) − D(q_{k−1})) q̇_k / h, from the mass matrix
    of the previous sample, held with it (K n² more state entries): one mass
    matrix per period instead of three. That is Ḋ half a period back,
    an error (h/2) D̈ q̇ of the order of the hold's own, g(x_k) standing
    for g over [t_k, t_{k+1}); the first sample takes the central
    difference.
    """

    def __init__(self, model: NominalModel | EnsembleNominalModel,
                 config: MomentumObserverConfig | list[MomentumObserverConfig],
                 sample_period: float = 0.0, hold_applied_torque: bool = False):
        super().__init__()
        n = model.n
        self._model = model
        self._set_parameters(model, config)
        self._n = n
        Kn = self._K * n
        self._x = self.DeclareVectorInputPort("x", 2 * Kn)
        self._tau = self.DeclareVectorInputPort("tau_applied", Kn)
        self._sample_period = float(sample_period)
        self._hold_tau = bool(hold_applied_torque) and self._sample_period > 0
        # The sampled state: [p̂, p, g, t_k], then τ_a if held, then D(q_k)
        # for the sample difference; and r_k.
        self._t_index = 3 * Kn
        self._tau_start = 3 * Kn + 1
        self._D_start = self._tau_start + (Kn if self._hold_tau else 0)
        self._sample_size = self._D_start + (Kn * n if self._sample_difference else 0)
        if self._sample_period > 0:
            self._declare_sampled()
        else:
            self._declare_continuous()

    def _set_parameters(self, model, config) -> None:
        """The members' numbers: arrays of the model's shape, (n,) for one
        robot, (K, n) for the ensemble's (scalars (K, 1))."""
        n = model.n
        configs, _ = member_configs(config, "observer")
        K = getattr(model, "num_members", None)
        stacked = K is not None
        if stacked and len(configs) == 1:
            configs = configs * K
        self._K = K if stacked else 1
        if len(configs) != self._K:
            raise ValueError(f"observer: {len(configs)} configs for {self._K} members")
        self._stacked = stacked
        self._shape = (K, n) if stacked else (n,)
        mode = same_for_all([c.coriolis_transpose for c in configs],
                            "observer.coriolis_transpose")
        self._sample_difference = mode == "sample_difference"
        self._K_p = joint_values([c.K_p for c in configs], n, stacked)
        self._tau_c = joint_values([c.coulomb_friction for c in configs], n, stacked)
        self._v_c = scalar_values([c.coulomb_velocity_scale for c in configs], stacked)
        self._has_coulomb = bool(np.any(self._tau_c > 0))
        laws = [c.friction for c in configs]
        if same_for_all([law is None for law in laws], "observer.friction"):
            self._law = None
        elif stacked:
            self._law = FrictionLaw(laws, n, where="observer.friction")
        else:
            self._law = FrictionLaw(laws[0], n)

    def _declare_sampled(self) -> None:
        # Eq. (23) over a full period h: p̂(t_k) = e p̂ + (1 − e) p + γ c
        # with e = e^{−K_p h} and γ = (1 − e)/K_p (the sample difference's
        # update; see _p_hat_after).
        self._decay_h = np.exp(-self._K_p * self._sample_period)
        self._one_minus_decay_h = -np.expm1(-self._K_p * self._sample_period)
        self._gain_h = self._one_minus_decay_h / self._K_p
        self._held_index = self.DeclareDiscreteState(self._sample_size)
        self._estimate_index = self.DeclareDiscreteState(self._K * self._n)
        self.DeclarePeriodicDiscreteUpdateEvent(
            self._sample_period, 0.0,
            lambda context, state: self._write_sampled_update(
                context, state.get_mutable_value(self._held_index),
                state.get_mutable_value(self._estimate_index)),
        )
        self.DeclareStateOutputPort("tau_ext_hat", self._estimate_index)

    def _declare_continuous(self) -> None:
        Kn = self._K * self._n
        self.DeclareContinuousState(Kn)
        estimate_prerequisites = {self.input_port_ticket(self._x.get_index()),
                                  self.xc_ticket()}
        # g(x) and r = K_p (p(x) − p̂), computed once per plant and
        # observer state for the output and the derivatives.
        self._terms_cache = self.DeclareCacheEntry(
            description="model terms g and residual r at the plant and observer state",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(object()),
                calc=lambda context, value: value.set_value(self._terms(context)),
            ),
            prerequisites_of_calc=estimate_prerequisites,
        )
        self.DeclareVectorOutputPort(
            "tau_ext_hat", Kn, self._calc_estimate,
            prerequisites_of_calc=estimate_prerequisites,
        )

    @property
    def num_members(self) -> int:
        return self._K

    @property
    def K_p(self) -> np.ndarray:
        return self._K_p.copy()

    def _split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, q̇) of a plant state, each of the model's shape."""
        Kn = self._K * self._n
        x = np.asarray(x, dtype=float)
        return self._view(x[:Kn]), self._view(x[Kn:])

    def _view(self, flat: np.ndarray) -> np.ndarray:
        """Kn entries as the model's shape (K, n); themselves for one robot."""
        return flat.reshape(self._shape) if self._stacked else flat

    def _flat(self, a: np.ndarray) -> np.ndarray:
        """An array of the model's shape as Kn entries."""
        return a.reshape(-1) if self._stacked else a

    def momentum(self, x: np.ndarray) -> np.ndarray:
        """p = D(q) q̇ of the nominal model at plant state x (the model's shape)."""
        return self._model.momentum(*self._split(x))

    def friction(self, v: np.ndarray) -> np.ndarray:
        """τ_fric(q̇) of the nominal model [N·m]."""
        tau = self._model.damping * v
        if self._has_coulomb:
            tau = tau + self._coulomb(v)
        if self._law is not None:
            tau = tau + self._law(v)
        return tau

    def _coulomb(self, v: np.ndarray) -> np.ndarray:
        """The smoothed Coulomb part τ_c tanh(q̇/v_c) of τ_fric."""
        return self._tau_c * np.tanh(v / self._v_c)

    def model_terms(self, x: np.ndarray) -> np.ndarray:
        """g = Cᵀ(q, q̇) q̇ − G(q) − τ_fric(q̇) of eq. (23) at plant state x [N·m]."""
        return self._momentum_and_model_terms(*self._split(x))[1]

    def _momentum_and_model_terms(self, q, v) -> tuple[np.ndarray, np.ndarray]:
        p, coriolis_t, G = self._model.observer_terms(q, v)
        return p, coriolis_t - G - self.friction(v)

    def _write_sample(self, x: np.ndarray, p_hat: np.ndarray, t: float, out: np.ndarray,
                      estimate: np.ndarray, previous: np.ndarray | None = None) -> None:
        """Writes the sample [p̂, p(x_k), g(x_k), t_k] at x = x_k into ``out``
        and r_k into ``estimate`` (the model terms from ``previous``, the
        last sample, when it is dt > 0 back and the sample difference is on)."""
        Kn = self._K * self._n
        q, v = self._split(x)
        if self._sample_difference:
            dt = t - previous[self._t_index] if previous is not None else 0.0
            if dt > 0:
                # Cᵀq̇ − G − Bq̇, then the Coulomb part of τ_fric.
                D_previous = previous[self._D_start:].reshape(self._shape + (self._n,))
                p, g, D = self._model.sample_terms(q, v, D_previous, dt)
                if self._has_coulomb:
                    g -= self._coulomb(v)
                if self._law is not None:
                    g -= self._law(v)
            else:
                p, g = self._momentum_and_model_terms(q, v)
                D = self._model.mass_matrix(q)
            out[self._D_start:] = D.reshape(-1)
        else:
            p, g = self._momentum_and_model_terms(q, v)
        out[:Kn] = self._flat(p_hat)
        out[Kn:2 * Kn] = self._flat(p)
        out[2 * Kn:3 * Kn] = self._flat(g)
        out[self._t_index] = t
        r = self._view(estimate)
        np.subtract(p, p_hat, out=r)
        r *= self._K_p

    def _write_sampled_update(self, context, out: np.ndarray, estimate: np.ndarray) -> None:
        """Writes into ``out`` and ``estimate`` the state after the sampling
        event at the context's time: eq. (23) over the past period, then the
        new sample."""
        Kn = self._K * self._n
        held = context.get_discrete_state(self._held_index).value()
        p_hat, p = self._view(held[:Kn]), self._view(held[Kn:2 * Kn])
        g, t_last = self._view(held[2 * Kn:3 * Kn]), held[self._t_index]
        t = context.get_time()
        tau = self._view(held[self._tau_start:self._tau_start + Kn] if self._hold_tau
                         else self._tau.Eval(context))
        if self._sample_difference:
            p_hat_now = self._p_hat_after(p_hat, p, g, tau, t - t_last)
        else:
            c_over_K = (tau + g) / self._K_p
            decay = np.exp(-self._K_p * (t - t_last))
            p_hat_now = p + c_over_K + (p_hat - p - c_over_K) * decay
        if self._hold_tau:
            out[self._tau_start:self._tau_start + Kn] = self._tau.Eval(context)
        self._write_sample(self._x.Eval(context), p_hat_now, t, out, estimate, previous=held)
    def _p_hat_after(self, p_hat, p, g, tau, dt: float) -> np.ndarray:
        """Eq. (23)'s solution over dt as the sample difference's update
        computes it, p̂ e + (1 − e) p + γ (τ_a + g) with e = e^{−K_p dt} and
        γ = (1 − e)/K_p (the same solution as the central difference's
        update, rearranged; precomputed for dt = h)."""
        h = self._sample_period
        if abs(dt - h) <= 1e-9 * h:
            decay, one_minus_decay, gain = (self._decay_h, self._one_minus_decay_h,
                                            self._gain_h)
        else:
            decay = np.exp(-self._K_p * dt)
            one_minus_decay = -np.expm1(-self._K_p * dt)
            gain = one_minus_decay / self._K_p
        p_hat_now = p_hat * decay
        p_hat_now += one_minus_decay * p
        p_hat_now += gain * (tau + g)
        return p_hat_now

    def p_hat(self, context) -> np.ndarray:
        """p̂ [N·m·s] of the model's shape ((n,) or (K, n)): the continuous
        state, or when sampled p̂(t_k) of the last sample."""
        Kn = self._K * self._n
        if self._sample_period > 0:
            held = context.get_discrete_state(self._held_index).value()
            return held[:Kn].reshape(self._shape).copy()
        return context.get_continuous_state_vector().CopyToVector().reshape(self._shape)

    def set_initial_momentum(self, context, x0: np.ndarray) -> None:
        """Sets p̂ = p(x0) in this system's ``context`` (when sampled, the
        sample at x0 and the context's time: p(x0), g(x0) and r = 0)."""
        x0 = np.asarray(x0, dtype=float)
        p0 = self.momentum(x0)
        if self._sample_period > 0:
            sample, estimate = np.zeros(self._sample_size), np.zeros(self._K * self._n)
            self._write_sample(x0, p0, context.get_time(), sample, estimate)
            context.SetDiscreteState(self._held_index, sample)
            context.SetDiscreteState(self._estimate_index, estimate)
        else:
            context.SetContinuousState(self._flat(p0))

    def _terms(self, context) -> tuple[np.ndarray, np.ndarray]:
        """(g(x), r = K_p (p(x) − p̂)) at this context (continuous time),
        of the model's shape."""
        p, g = self._momentum_and_model_terms(*self._split(self._x.Eval(context)))
        p_hat = self._view(context.get_continuous_state_vector().value())
        return g, self._K_p * (p - p_hat)

    def _calc_estimate(self, context, output) -> None:
        output.SetFromVector(self._flat(self._terms_cache.Eval(context)[1]))

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        if self._sample_period > 0:
            return  # no continuous state
        g, r = self._terms_cache.Eval(context)
        tau = self._view(self._tau.Eval(context))
        derivatives.get_mutable_vector().SetFromVector(self._flat(tau + g + r))
