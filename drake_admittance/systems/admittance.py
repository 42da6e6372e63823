"""Joint-space admittance model (eqs. 8–11 in joint space, Remark 1)."""

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Adder, Demultiplexer, LinearSystem

from drake_admittance.common.validation import (
    choices,
    per_joint,
    require_nonnegative,
    require_positive,
)
from drake_admittance.systems.dead_band import dead_band_system

ADMITTANCE_FORMS = ("MCK", "CK", "K")


@choices(form=ADMITTANCE_FORMS)
@dataclass
class AdmittanceConfig:
    """Desired mass, damping and stiffness of the joint-space admittance model.

    ``form`` selects the full model "MCK" (eq. 10 in joint space) or the
    reduced forms of Remark 1, "CK" (damping–stiffness) and "K" (stiffness).
    """

    # "MCK", "CK" or "K" (see above).
    form: str = "MCK"
    # Desired inertia per joint.
    M_d: list[float] = field(default_factory=lambda: [5.0])  # [kg·m²]
    # Desired damping per joint.
    C_d: list[float] = field(default_factory=lambda: [10.0])  # [N·m·s/rad]
    # Desired stiffness per joint.
    K_d: list[float] = field(default_factory=lambda: [20.0])  # [N·m/rad]
    # Dead band on τ̂_ext before the model, per joint [N·m]: the model is fed
    # sign(τ̂) max(|τ̂| − d, 0), continuous (systems.dead_band). 0: none.
    dead_band: list[float] = field(default_factory=lambda: [0.0])

    def check(self, n: int, where: str) -> None:
        require_nonnegative(per_joint(self.dead_band, n, f"{where}.dead_band"),
                            f"{where}.dead_band")
        # The gains a form uses must be > 0; the others only need n entries.
        used = {"MCK": ("M_d", "C_d", "K_d"), "CK": ("C_d", "K_d"), "K": ("K_d",)}[self.form]
        for name in ("M_d", "C_d", "K_d"):
            values = per_joint(getattr(self, name), n, f"{where}.{name}")
            if name in used:
                require_positive(values, f"{where}.{name}")


class JointAdmittance(Diagram):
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

    Every form is linear in (state, τ̂_ext). In continuous time the model is
    Drake's ``LinearSystem`` (subsystem ``model``) with state x ([e, ė], e or
    none), input τ̂_ext and output [e, ė, ë] = C x + D τ̂_ext; a
    ``Demultiplexer`` and three ``Adder`` blocks add q_d, q̇_d, q̈_d. Nothing
    of it runs in Python during a simulation.

    Sampled-data mode (``sample_period`` h > 0, for a τ̂_ext held over each
    period, as the sampled momentum observer holds it): the ``model`` is
    :class:`SampledAdmittanceModel`, the same model solved in closed form
    per period (no continuous state), with the same output.

    With ``discrete_time`` as well (a discrete plant that steps with the
    sampled loop), the ``model`` is Drake's discrete-time ``LinearSystem``
    with the same closed form (:func:`sampled_state_space`): state
    z_k = x_{k−1}, z_{k+1} = Φ z_k + Γ τ̂_k and output
    [e, ė, ë] = CΦ z_k + (CΓ + D) τ̂_k, which at every sample time is the
    output of :class:`SampledAdmittanceModel`, computed in C++. Between
    samples it shows the next sample's value, as the discrete plant shows
    its next state. Its state starts at zero, which is the closed form's
    zero start with τ̂(0) = 0 (the observer starts at a zero estimate).

    With a ``dead_band`` d > 0 the model is fed sign(τ̂) max(|τ̂| − d, 0)
    (subsystem ``dead_band``, Drake's Saturation, Gain and Adder) instead of τ̂.

    Ports (n joints): inputs ``q_d`` [n, rad], ``v_d`` [n, rad/s], ``a_d``
    [n, rad/s²], ``tau_ext_hat`` [n, N·m]; outputs ``q_r`` [n, rad], ``v_r``
    [n, rad/s], ``a_r`` [n, rad/s²].

    State (MCK): ``[e, ė]`` [2n]; (CK): ``e`` [n]; (K): none; when sampled,
    the discrete ``[x_k, t_k]`` instead (see :class:`SampledAdmittanceModel`).
    """

    def __init__(self, n: int, config: AdmittanceConfig, sample_period: float = 0.0,
                 discrete_time: bool = False):
        super().__init__()
        self._form = config.form
        M_d = per_joint(config.M_d, n)
        C_d = per_joint(config.C_d, n)
        K_d = per_joint(config.K_d, n)
        # The K form has no state: there is nothing to sample.
        self._sample_period = float(sample_period) if self._form != "K" else 0.0
        builder = DiagramBuilder()
        self._discrete_time = bool(discrete_time) and self._sample_period > 0
        if self._discrete_time:
            model = LinearSystem(
                *sampled_state_space(self._form, M_d, C_d, K_d, self._sample_period),
                time_period=self._sample_period)
        elif self._sample_period > 0:
            model = SampledAdmittanceModel(self._form, M_d, C_d, K_d, self._sample_period)
        else:
            model = LinearSystem(*state_space(self._form, M_d, C_d, K_d))
        builder.AddNamedSystem("model", model)
        split = builder.AddNamedSystem("split", Demultiplexer([n, n, n]))
        builder.Connect(model.get_output_port(), split.get_input_port())
        # r = d + e for (q_r, q_d), (q̇_r, q̇_d), (q̈_r, q̈_d) in turn.
        pairs = (("q_d", "q_r"), ("v_d", "v_r"), ("a_d", "a_r"))
        adders = [builder.AddNamedSystem(f"sum_{r}", Adder(2, n)) for _, r in pairs]
        for adder, (desired, _) in zip(adders, pairs, strict=True):
            builder.ExportInput(adder.get_input_port(0), desired)
        dead_band = per_joint(config.dead_band, n)
        if np.any(dead_band > 0):
            band = builder.AddNamedSystem("dead_band", dead_band_system(dead_band))
            builder.Connect(band.get_output_port(), model.get_input_port())
            builder.ExportInput(band.get_input_port(), "tau_ext_hat")
        else:
            builder.ExportInput(model.get_input_port(), "tau_ext_hat")
        for k, (adder, (_, reference)) in enumerate(zip(adders, pairs, strict=True)):
            builder.Connect(split.get_output_port(k), adder.get_input_port(1))
            builder.ExportOutput(adder.get_output_port(), reference)
        builder.BuildInto(self)

    @property
    def form(self) -> str:
        return self._form

    @property
    def sample_period(self) -> float:
        """h [s]; 0 in continuous time (and always for the K form)."""
        return self._sample_period

    @property
    def discrete_time(self) -> bool:
        """Whether the sampled model is Drake's discrete ``LinearSystem``."""
        return self._discrete_time


def state_space(form: str, M_d: np.ndarray, C_d: np.ndarray, K_d: np.ndarray):
    """(A, B, C, D) of the admittance form with output [e, ė, ë] and input
    τ̂_ext (see :class:`JointAdmittance`): dx/dt = A x + B τ̂_ext,
    [e, ė, ë] = C x + D τ̂_ext."""
    n = M_d.size
    eye, zero = np.eye(n), np.zeros((n, n))
    if form == "K":
        # e = K_d⁻¹ τ̂, ė = ë = 0; no state.
        return (np.zeros((0, 0)), np.zeros((0, n)), np.zeros((3 * n, 0)),
                np.vstack([np.diag(1.0 / K_d), zero, zero]))
    if form == "CK":
        # ė = C_d⁻¹(τ̂ − K_d e), ë = −C_d⁻¹ K_d ė.
        A = np.diag(-K_d / C_d)
        B = np.diag(1.0 / C_d)
        return A, B, np.vstack([eye, A, A @ A]), np.vstack([zero, B, A @ B])
    # MCK: ë = M_d⁻¹(τ̂ − C_d ė − K_d e).
    A = np.block([[zero, eye], [np.diag(-K_d / M_d), np.diag(-C_d / M_d)]])
    B = np.vstack([zero, np.diag(1.0 / M_d)])
    return A, B, np.vstack([np.eye(2 * n), A[n:]]), np.vstack([zero, zero, B[n:]])


class SampledAdmittanceModel(LeafSystem):
    """The MCK or CK admittance model of :class:`JointAdmittance` for a
    τ̂_ext held over each period [t_k, t_{k+1}), solved in closed form.

    The model is linear with a constant input between samples, so instead of
    being integrated it is propagated exactly. The state is discrete,
    ``[x_k, t_k]``: the model's state x ([e, ė] or e) at the last sample and
    that sample's time. At any time t ≥ t_k the output [e, ė, ë] is the exact
    solution from it under the input's present value (the one held since
    t_k)::

        MCK:  [e; ė](t) = Φ(t − t_k) [e_k; ė_k] + Γ(t − t_k) τ̂,
              Φ(Δ) = exp(AΔ), Γ(Δ) = A⁻¹(Φ(Δ) − I) b per joint,
              A = [[0, 1], [−K_d/M_d, −C_d/M_d]], b = [0, 1/M_d];
        CK:   e(t) = e^{−aΔ} e_k + (1 − e^{−aΔ}) τ̂/K_d,  a = K_d/C_d,

    and the output is the continuous model's, y = C x + D τ̂ (see
    :func:`state_space`). At t_{k+1} the periodic event stores the
    solution there (Drake evaluates it from the state before the events, so
    τ̂ is still the value held over the period that ends), and an
    initialization event sets t_k to the start time. The model thus equals
    the continuous one fed the same held τ̂_ext, with nothing for the
    integrator to carry. Fed an input that varies within a period, it holds
    over each period the value the input has at its end.

    Ports: input ``tau_ext_hat`` [n, N·m]; output ``deviation`` [e, ė, ë]
    [3n].
    """

    def __init__(self, form: str, M_d: np.ndarray, C_d: np.ndarray, K_d: np.ndarray,
                 sample_period: float):
        super().__init__()
        if form not in ("MCK", "CK"):
            raise ValueError(f"admittance.form: a sampled model is MCK or CK, got '{form}'")
        require_positive([sample_period], "control_period")
        self._form = form
        self._M_d, self._C_d, self._K_d = M_d, C_d, K_d
        _, _, self._C, self._D = state_space(form, M_d, C_d, K_d)
        n = self._n = K_d.size
        self._num_states = 2 * n if form == "MCK" else n
        self._sample_period = float(sample_period)
        self._tau = self.DeclareVectorInputPort("tau_ext_hat", n)
        self._held_index = self.DeclareDiscreteState(self._num_states + 1)
        self.DeclarePeriodicDiscreteUpdateEvent(
            self._sample_period, 0.0, self._store_solution)
        self.DeclareInitializationDiscreteUpdateEvent(self._start_at_context_time)
        # [e, ė, ë] = P(Δ) [x_k, τ̂]: one product with a solution matrix,
        # precomputed for the usual Δ = h and 0. The output port's own cache
        # serves the event too.
        self._solution_h = self._solution_matrix(self._sample_period)
        self._solution_0 = self._solution_matrix(0.0)
        self._deviation_port = self.DeclareVectorOutputPort(
            "deviation", 3 * n,
            lambda context, output: output.SetFromVector(self._deviation(context)),
            prerequisites_of_calc={
                self.discrete_state_ticket(self._held_index), self.time_ticket(),
                self.input_port_ticket(self._tau.get_index()),
            },
        )

    @property
    def sample_period(self) -> float:
        return self._sample_period

    def _propagator(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        return closed_form_propagator(self._form, self._M_d, self._C_d, self._K_d, dt)

    def _solution_matrix(self, dt: float) -> np.ndarray:
        """P(dt) [3n, s + n] with [e, ė, ë](t_k + dt) = P(dt) [x_k, τ̂] for the
        state x_k (s entries) held at t_k and a constant τ̂: x(t_k + dt) =
        Φ x_k + Γ τ̂ and y = C x + D τ̂, so P = [CΦ, CΓ + D]."""
        Phi_x, Gamma_x = _block_propagator(self._form, *self._propagator(dt))
        return np.hstack([self._C @ Phi_x, self._C @ Gamma_x + self._D])

    def _deviation(self, context) -> np.ndarray:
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
        held[:-1] = self._deviation_port.Eval(context)[: self._num_states]
        held[-1] = context.get_time()

    def _start_at_context_time(self, context, discrete_state) -> None:
        # The held state stays; its time becomes the start time.
        discrete_state.get_mutable_value(self._held_index)[-1] = context.get_time()


def closed_form_propagator(form: str, M_d: np.ndarray, C_d: np.ndarray,
                           K_d: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(Φ, Γ) of the MCK or CK model's closed-form solution over dt ≥ 0
    under a constant τ̂ (see :class:`SampledAdmittanceModel`):
    x(t_k + dt) = Φ x(t_k) + Γ τ̂ per joint, with Φ [n, 2, 2] and Γ [n, 2]
    for MCK, or Φ, Γ [n] for CK."""
    if form == "CK":
        decay = np.exp(-(K_d / C_d) * dt)
        return decay, (1.0 - decay) / K_d
    k, c = K_d / M_d, C_d / M_d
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
    Phi = np.empty((K_d.size, 2, 2))
    Phi[:, 0, 0] = scale * (f - s * g)
    Phi[:, 0, 1] = scale * g
    Phi[:, 1, 0] = -scale * k * g
    Phi[:, 1, 1] = scale * (f - (c + s) * g)
    # Γ = A⁻¹ (Φ − I) b, b = [0, 1/M_d], A⁻¹ = [[−c, −1], [k, 0]] / k.
    Gamma = np.empty((K_d.size, 2))
    Gamma[:, 0] = (-c * Phi[:, 0, 1] - (Phi[:, 1, 1] - 1.0)) / (k * M_d)
    Gamma[:, 1] = Phi[:, 0, 1] / M_d
    return Phi, Gamma


def sampled_state_space(form: str, M_d: np.ndarray, C_d: np.ndarray, K_d: np.ndarray,
                        h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C, D) of the discrete-time system z_{k+1} = A z_k + B τ̂_k,
    [e, ė, ë]_k = C z_k + D τ̂_k with z_k = x(t_{k−1}): A = Φ(h), B = Γ(h),
    C = C_c Φ(h), D = C_c Γ(h) + D_c, where (C_c, D_c) are the continuous
    model's output matrices (:func:`state_space`) and Φ, Γ its closed-form
    propagator over one period (:func:`closed_form_propagator`)."""
    _, _, C_c, D_c = state_space(form, M_d, C_d, K_d)
    Phi, Gamma = closed_form_propagator(form, M_d, C_d, K_d, h)
    Phi_x, Gamma_x = _block_propagator(form, Phi, Gamma)
    return Phi_x, Gamma_x, C_c @ Phi_x, C_c @ Gamma_x + D_c


def _block_propagator(form: str, Phi: np.ndarray, Gamma: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Φ, Γ per joint as matrices on the model's state ([e, ė] or e)."""
    if form == "CK":
        return np.diag(Phi), np.diag(Gamma)
    Phi_x = np.block([[np.diag(Phi[:, 0, 0]), np.diag(Phi[:, 0, 1])],
                      [np.diag(Phi[:, 1, 0]), np.diag(Phi[:, 1, 1])]])
    return Phi_x, np.vstack([np.diag(Gamma[:, 0]), np.diag(Gamma[:, 1])])
