"""Joint-space admittance model (eqs. 8–11 in joint space, Remark 1)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from drake_admittance.validation import per_joint, require_nonnegative, require_positive

ADMITTANCE_FORMS = ("MCK", "CK", "K")


@dataclass
class AdmittanceConfig:
    """Desired mass, damping and stiffness of the joint-space admittance model.

    ``form`` selects the full model "MCK" (eq. 10 in joint space) or the
    reduced forms of Remark 1, "CK" (damping–stiffness) and "K" (stiffness).
    """

    form: str = "MCK"
    M_d: list[float] = field(default_factory=lambda: [5.0])  # [kg·m²]
    C_d: list[float] = field(default_factory=lambda: [10.0])  # [N·m·s/rad]
    K_d: list[float] = field(default_factory=lambda: [20.0])  # [N·m/rad]


class JointAdmittance(LeafSystem):
    """Bends the desired trajectory q_d into the reference q_r so the arm
    yields to the estimated external torque.

    With e = q_r − q_d, the model is, per form (all matrices diagonal)::

        MCK:  M_d ë + C_d ė + K_d e = τ̂_ext          (joint-space eq. 10)
        CK:          C_d ė + K_d e = τ̂_ext          (Remark 1, eq. 11)
        K:                 K_d e = τ̂_ext          (Remark 1, eq. 11)

    Sign convention: τ̂_ext is the estimated generalized force of the
    environment on the robot (see MomentumObserver). The paper writes −τ_ext
    with its own force convention; with this convention the right-hand side
    +τ̂_ext makes the robot yield in the direction it is pushed, so the
    steady state under a constant torque is e = K_d⁻¹ τ̂_ext.

    With τ̂_ext = 0 and a zero initial state, q_r ≡ q_d.

    Outputs q̈_r come from the model's own dynamics, never from numerical
    differentiation. The reduced forms have fewer states, and their higher
    derivatives would need dτ̂_ext/dt, which no causal system has without the
    joint acceleration; they treat τ̂_ext as quasi-static there:

    - CK: state e; ė = C_d⁻¹(τ̂ − K_d e) exactly, ë = −C_d⁻¹ K_d ė.
    - K: no state; e = K_d⁻¹ τ̂, and ė = ë = 0.

    Ports (n joints): inputs ``q_d`` [n, rad], ``v_d`` [n, rad/s], ``a_d``
    [n, rad/s²], ``tau_ext_hat`` [n, N·m]; outputs ``q_r`` [n, rad], ``v_r``
    [n, rad/s], ``a_r`` [n, rad/s²].

    State (MCK): ``[e, ė]`` [2n]; (CK): ``e`` [n]; (K): none.

    Sampled-data mode (``sample_period`` h > 0, for a τ̂_ext held over each
    period [t_k, t_{k+1}) as the sampled momentum observer holds it): the
    model is linear with a constant input between samples, so it is solved
    in closed form instead of being integrated. The state is discrete,
    ``[e_k(, ė_k), t_k]``, the model's state at the last sample; at any
    time t ≥ t_k the outputs are the exact solution from it under the
    input's present value (which is the one held since t_k)::

        MCK:  [e; ė](t) = Φ(t − t_k) [e_k; ė_k] + Γ(t − t_k) τ̂,
              Φ(Δ) = exp(AΔ), Γ(Δ) = A⁻¹(Φ(Δ) − I) b per joint,
              A = [[0, 1], [−K_d/M_d, −C_d/M_d]], b = [0, 1/M_d];
        CK:   e(t) = e^{−aΔ} e_k + (1 − e^{−aΔ}) τ̂/K_d,  a = K_d/C_d,

    with ė and ë from the model as above. At t_{k+1} the event stores the
    solution there, so the sampled model equals the continuous one fed the
    same held τ̂_ext, with no continuous state for the integrator to carry.
    Fed an input that varies within a period, it holds the value the input
    has at the end of each period over that period.
    """

    def __init__(self, n: int, config: AdmittanceConfig, sample_period: float = 0.0):
        super().__init__()
        if config.form not in ADMITTANCE_FORMS:
            raise ValueError(
                f"admittance.form: must be one of {', '.join(ADMITTANCE_FORMS)}, "
                f"got '{config.form}'"
            )
        self._n = n
        self._form = config.form
        self._M_d = per_joint(config.M_d, n, "admittance.M_d")
        self._C_d = per_joint(config.C_d, n, "admittance.C_d")
        self._K_d = per_joint(config.K_d, n, "admittance.K_d")
        if self._form == "MCK":
            require_positive(self._M_d, "admittance.M_d")
        if self._form in ("MCK", "CK"):
            require_positive(self._C_d, "admittance.C_d")
        require_positive(self._K_d, "admittance.K_d")

        self._q_d = self.DeclareVectorInputPort("q_d", n)
        self._v_d = self.DeclareVectorInputPort("v_d", n)
        self._a_d = self.DeclareVectorInputPort("a_d", n)
        self._tau = self.DeclareVectorInputPort("tau_ext_hat", n)
        require_nonnegative([sample_period], "control_period")
        num_states = {"MCK": 2 * n, "CK": n, "K": 0}[self._form]
        self._num_states = num_states
        self._sample_period = float(sample_period) if num_states else 0.0
        tau_ticket = {self.input_port_ticket(self._tau.get_index())}
        qd = {self.input_port_ticket(self._q_d.get_index())}
        vd = {self.input_port_ticket(self._v_d.get_index())}
        ad = {self.input_port_ticket(self._a_d.get_index())}
        if self._sample_period > 0:
            self._held_index = self.DeclareDiscreteState(num_states + 1)
            self.DeclarePeriodicDiscreteUpdateEvent(
                self._sample_period, 0.0, self._store_solution)
            self.DeclareInitializationDiscreteUpdateEvent(self._start_at_context_time)
            # [e, ė, ë] at the context's time, for the three outputs and the
            # event: one product of a solution matrix (over 0 and h, the usual
            # cases, precomputed) with the held state and τ̂.
            self._solution_h = self._solution_matrix(self._sample_period)
            self._solution_0 = self._solution_matrix(0.0)
            self._deviation_cache = self.DeclareCacheEntry(
                description="closed-form deviation e, ė, ë at the context time",
                value_producer=ValueProducer(
                    allocate=lambda: AbstractValue.Make(object()),
                    calc=lambda context, value: value.set_value(
                        self._sampled_deviation(context)),
                ),
                prerequisites_of_calc={
                    self.discrete_state_ticket(self._held_index), self.time_ticket(),
                } | tau_ticket,
            )
            state = {self._deviation_cache.ticket()}
            tickets = {"q_r": qd | state, "v_r": vd | state, "a_r": ad | state}
        else:
            if num_states:
                self.DeclareContinuousState(num_states)
            xc = {self.xc_ticket()} if num_states else set()
            # The K form's q_r depends on τ̂_ext; the CK form's v_r and a_r do.
            tickets = {
                "q_r": qd | xc | (tau_ticket if self._form == "K" else set()),
                "v_r": vd | xc | (tau_ticket if self._form == "CK" else set()),
                "a_r": ad | xc | (tau_ticket if self._form != "K" else set()),
            }
        self.DeclareVectorOutputPort("q_r", n, self._calc_q_r,
                                     prerequisites_of_calc=tickets["q_r"])
        self.DeclareVectorOutputPort("v_r", n, self._calc_v_r,
                                     prerequisites_of_calc=tickets["v_r"])
        self.DeclareVectorOutputPort("a_r", n, self._calc_a_r,
                                     prerequisites_of_calc=tickets["a_r"])

    @property
    def form(self) -> str:
        return self._form

    @property
    def sample_period(self) -> float:
        """h [s]; 0 in continuous time (and always for the K form, which has
        no state)."""
        return self._sample_period

    def deviation(self, context) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Returns (e, ė, ë) = q_r − q_d and its first two derivatives."""
        n = self._n
        if self._form == "K":
            e = self._tau.Eval(context) / self._K_d
            return e, np.zeros(n), np.zeros(n)
        if self._sample_period > 0:
            return tuple(self._deviation_cache.Eval(context).reshape(3, n))
        return self._deviation_from(self._state(context), self._tau.Eval(context))

    def _deviation_from(self, x: np.ndarray, tau: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(e, ė, ë) from the model's state x ([e, ė] or e) under τ̂ = tau."""
        n = self._n
        if self._form == "CK":
            e = x
            e_dot = (tau - self._K_d * e) / self._C_d
            return e, e_dot, -self._K_d * e_dot / self._C_d
        e, e_dot = x[:n], x[n:]
        e_ddot = (tau - self._C_d * e_dot - self._K_d * e) / self._M_d
        return e, e_dot, e_ddot

    def _propagator(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(Φ, Γ) of the closed-form solution over dt ≥ 0 (module docstring):
        x(t_k + dt) = Φ x(t_k) + Γ τ̂ per joint, with Φ [n, 2, 2] and Γ [n, 2]
        for MCK, or Φ, Γ [n] for CK."""
        if self._form == "CK":
            decay = np.exp(-(self._K_d / self._C_d) * dt)
            return decay, (1.0 - decay) / self._K_d
        k, c = self._K_d / self._M_d, self._C_d / self._M_d
        # exp(A dt) = e^{s dt} [f I + g (A − s I)] with s = −c/2 the mean of
        # A's eigenvalues s ± d, d² = c²/4 − k: f = cosh(d dt), g = sinh(d dt)/d
        # (cos and sin/ω for d = iω).
        s = -0.5 * c
        d2 = s * s - k
        w = np.sqrt(np.abs(d2))
        wt = w * dt
        small = wt < 1e-4
        safe_w = np.where(small, 1.0, w)
        f = np.where(d2 > 0, np.cosh(wt), np.cos(wt))
        g = np.where(d2 > 0, np.sinh(wt), np.sin(wt)) / safe_w
        # Near d = 0: cosh/cos ≈ 1 + d²dt²/2, sinh/d ≈ dt (1 + d²dt²/6).
        f = np.where(small, 1.0 + 0.5 * d2 * dt * dt, f)
        g = np.where(small, dt * (1.0 + d2 * dt * dt / 6.0), g)
        scale = np.exp(s * dt)
        Phi = np.empty((self._n, 2, 2))
        Phi[:, 0, 0] = scale * (f - s * g)
        Phi[:, 0, 1] = scale * g
        Phi[:, 1, 0] = -scale * k * g
        Phi[:, 1, 1] = scale * (f - (c + s) * g)
        # Γ = A⁻¹ (Φ − I) b, b = [0, 1/M_d], A⁻¹ = [[−c, −1], [k, 0]] / k.
        Gamma = np.empty((self._n, 2))
        Gamma[:, 0] = (-c * Phi[:, 0, 1] - (Phi[:, 1, 1] - 1.0)) / (k * self._M_d)
        Gamma[:, 1] = Phi[:, 0, 1] / self._M_d
        return Phi, Gamma

    def _solution_matrix(self, dt: float) -> np.ndarray:
        """P(dt) [3n, s + n] with [e, ė, ë](t_k + dt) = P(dt) [x_k, τ̂] for the
        state x_k (s entries) held at t_k and a constant τ̂."""
        n = self._n
        K, C = self._K_d, self._C_d
        Phi, Gamma = self._propagator(dt)
        if self._form == "CK":
            e = np.hstack([np.diag(Phi), np.diag(Gamma)])
            e_dot = (np.hstack([np.zeros((n, n)), np.eye(n)]) - K[:, None] * e) / C[:, None]
            return np.vstack([e, e_dot, -(K / C)[:, None] * e_dot])
        e = np.hstack([np.diag(Phi[:, 0, 0]), np.diag(Phi[:, 0, 1]), np.diag(Gamma[:, 0])])
        e_dot = np.hstack([np.diag(Phi[:, 1, 0]), np.diag(Phi[:, 1, 1]), np.diag(Gamma[:, 1])])
        tau = np.hstack([np.zeros((n, 2 * n)), np.eye(n)])
        e_ddot = (tau - C[:, None] * e_dot - K[:, None] * e) / self._M_d[:, None]
        return np.vstack([e, e_dot, e_ddot])

    def _sampled_deviation(self, context) -> np.ndarray:
        held = context.get_discrete_state(self._held_index).value()
        dt = context.get_time() - held[-1]
        h = self._sample_period
        if abs(dt - h) <= 1e-9 * h:
            P = self._solution_h
        elif dt == 0.0:
            P = self._solution_0
        else:
            P = self._solution_matrix(dt)
        y = np.empty(P.shape[1])
        y[:-self._n] = held[:-1]
        y[-self._n:] = self._tau.Eval(context)
        return P @ y

    def _store_solution(self, context, discrete_state) -> None:
        held = discrete_state.get_mutable_value(self._held_index)
        held[:-1] = self._deviation_cache.Eval(context)[: self._num_states]
        held[-1] = context.get_time()

    def _start_at_context_time(self, context, discrete_state) -> None:
        # The held state stays; its time becomes the start time.
        held = discrete_state.get_mutable_value(self._held_index)
        held[-1] = context.get_time()

    def _state(self, context) -> np.ndarray:
        return context.get_continuous_state_vector().CopyToVector()

    def _calc_q_r(self, context, output) -> None:
        if self._sample_period > 0:
            e = self._deviation_cache.Eval(context)[: self._n]
        elif self._form == "K":
            e = self._tau.Eval(context) / self._K_d
        else:
            e = self._state(context)[: self._n]
        output.SetFromVector(self._q_d.Eval(context) + e)

    def _calc_v_r(self, context, output) -> None:
        if self._sample_period > 0:
            e_dot = self._deviation_cache.Eval(context)[self._n: 2 * self._n]
        elif self._form == "K":
            e_dot = np.zeros(self._n)
        elif self._form == "CK":
            e_dot = (self._tau.Eval(context) - self._K_d * self._state(context)) / self._C_d
        else:
            e_dot = self._state(context)[self._n:]
        output.SetFromVector(self._v_d.Eval(context) + e_dot)

    def _calc_a_r(self, context, output) -> None:
        if self._sample_period > 0:
            e_ddot = self._deviation_cache.Eval(context)[2 * self._n:]
        else:
            e_ddot = self.deviation(context)[2]
        output.SetFromVector(self._a_d.Eval(context) + e_ddot)

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        if self._form == "K" or self._sample_period > 0:
            return
        e, e_dot, e_ddot = self.deviation(context)
        if self._form == "CK":
            derivatives.get_mutable_vector().SetFromVector(e_dot)
        else:
            derivatives.get_mutable_vector().SetFromVector(np.concatenate([e_dot, e_ddot]))
