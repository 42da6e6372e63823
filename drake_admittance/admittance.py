"""Joint-space admittance model (eqs. 8–11 in joint space, Remark 1)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_admittance.validation import per_joint, require_positive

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
    """

    def __init__(self, n: int, config: AdmittanceConfig):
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
        num_states = {"MCK": 2 * n, "CK": n, "K": 0}[self._form]
        if num_states:
            self.DeclareContinuousState(num_states)
        xc = {self.xc_ticket()} if num_states else set()
        tau_ticket = {self.input_port_ticket(self._tau.get_index())}
        qd = {self.input_port_ticket(self._q_d.get_index())}
        vd = {self.input_port_ticket(self._v_d.get_index())}
        ad = {self.input_port_ticket(self._a_d.get_index())}
        # The K form's q_r depends on τ̂_ext; the CK form's v_r and a_r do.
        self.DeclareVectorOutputPort(
            "q_r", n, self._calc_q_r,
            prerequisites_of_calc=qd | xc | (tau_ticket if self._form == "K" else set()),
        )
        self.DeclareVectorOutputPort(
            "v_r", n, self._calc_v_r,
            prerequisites_of_calc=vd | xc | (tau_ticket if self._form == "CK" else set()),
        )
        self.DeclareVectorOutputPort(
            "a_r", n, self._calc_a_r,
            prerequisites_of_calc=ad | xc | (tau_ticket if self._form != "K" else set()),
        )

    @property
    def form(self) -> str:
        return self._form

    def deviation(self, context) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Returns (e, ė, ë) = q_r − q_d and its first two derivatives."""
        n = self._n
        if self._form == "K":
            e = self._tau.Eval(context) / self._K_d
            return e, np.zeros(n), np.zeros(n)
        x = context.get_continuous_state_vector().CopyToVector()
        if self._form == "CK":
            e = x
            tau = self._tau.Eval(context)
            e_dot = (tau - self._K_d * e) / self._C_d
            return e, e_dot, -self._K_d * e_dot / self._C_d
        e, e_dot = x[:n], x[n:]
        tau = self._tau.Eval(context)
        e_ddot = (tau - self._C_d * e_dot - self._K_d * e) / self._M_d
        return e, e_dot, e_ddot

    def _state(self, context) -> np.ndarray:
        return context.get_continuous_state_vector().CopyToVector()

    def _calc_q_r(self, context, output) -> None:
        if self._form == "K":
            e = self._tau.Eval(context) / self._K_d
        else:
            e = self._state(context)[: self._n]
        output.SetFromVector(self._q_d.Eval(context) + e)

    def _calc_v_r(self, context, output) -> None:
        if self._form == "K":
            e_dot = np.zeros(self._n)
        elif self._form == "CK":
            e_dot = (self._tau.Eval(context) - self._K_d * self._state(context)) / self._C_d
        else:
            e_dot = self._state(context)[self._n:]
        output.SetFromVector(self._v_d.Eval(context) + e_dot)

    def _calc_a_r(self, context, output) -> None:
        output.SetFromVector(self._a_d.Eval(context) + self.deviation(context)[2])

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        if self._form == "K":
            return
        e, e_dot, e_ddot = self.deviation(context)
        if self._form == "CK":
            derivatives.get_mutable_vector().SetFromVector(e_dot)
        else:
            derivatives.get_mutable_vector().SetFromVector(np.concatenate([e_dot, e_ddot]))
