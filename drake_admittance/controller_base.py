"""The port contract shared by every controller in the diagram.

Every controller, shipped or written by a user, declares (n joints):

- inputs ``q_r`` [n, rad], ``v_r`` [n, rad/s], ``a_r`` [n, rad/s²]: the
  reference and its derivatives (the admittance model's output, or q_d);
- input ``x`` [2n]: the plant state (q [rad], q̇ [rad/s]);
- input ``tau_ext_hat`` [n, N·m]: the estimated external torque;
- input ``xi`` [n, N·m]: the saturation compensator's state (zeros when the
  compensator is off);
- output ``tau`` [n, N·m]: the command before saturation;
- output ``e_v`` [n, rad/s]: e_v = q̇_r + K (q_r − q) − q̇, the compensator's
  input.

A controller may ignore inputs it does not need; they are still connected.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

CONTROLLER_INPUTS = ("q_r", "v_r", "a_r", "x", "tau_ext_hat", "xi")
CONTROLLER_OUTPUTS = ("tau", "e_v")


class ControllerBase(LeafSystem):
    """Declares the controller port contract; subclasses implement
    :meth:`CalcTorque` and, if they have one, their own state.

    ``K`` is the per-joint gain of the sliding variable e_v.
    """

    def __init__(self, n: int, K: np.ndarray):
        super().__init__()
        self._n = n
        self._K = np.asarray(K, dtype=float)
        self._q_r = self.DeclareVectorInputPort("q_r", n)
        self._v_r = self.DeclareVectorInputPort("v_r", n)
        self._a_r = self.DeclareVectorInputPort("a_r", n)
        self._x = self.DeclareVectorInputPort("x", 2 * n)
        self._tau_ext_hat = self.DeclareVectorInputPort("tau_ext_hat", n)
        self._xi = self.DeclareVectorInputPort("xi", n)

    def _declare_outputs(self, tau_prerequisites) -> None:
        """Declares ``tau`` with the given prerequisites and ``e_v``, which
        depends on q_r, v_r and x only."""
        self.DeclareVectorOutputPort(
            "tau", self._n, self._calc_tau, prerequisites_of_calc=set(tau_prerequisites)
        )
        self.DeclareVectorOutputPort(
            "e_v",
            self._n,
            self._calc_e_v,
            prerequisites_of_calc={
                self.input_port_ticket(p.get_index()) for p in (self._q_r, self._v_r, self._x)
            },
        )

    def _tickets(self, *ports) -> set:
        return {self.input_port_ticket(p.get_index()) for p in ports}

    @property
    def num_joints(self) -> int:
        return self._n

    def errors(self, context) -> dict[str, np.ndarray]:
        """e_q, e_v, α and α̇ of eq. (25) from the context's inputs."""
        n = self._n
        x = self._x.Eval(context)
        q, v = x[:n], x[n:]
        q_r = self._q_r.Eval(context)
        v_r = self._v_r.Eval(context)
        a_r = self._a_r.Eval(context)
        e_q = q_r - q
        alpha = v_r + self._K * e_q
        return {
            "q": q,
            "v": v,
            "e_q": e_q,
            "alpha": alpha,
            "e_v": alpha - v,
            "alpha_dot": a_r + self._K * (v_r - v),
        }

    def _calc_e_v(self, context, output) -> None:
        n = self._n
        x = self._x.Eval(context)
        e_q = self._q_r.Eval(context) - x[:n]
        output.SetFromVector(self._v_r.Eval(context) + self._K * e_q - x[n:])

    def _calc_tau(self, context, output) -> None:
        output.SetFromVector(self.CalcTorque(context))

    def CalcTorque(self, context) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError
