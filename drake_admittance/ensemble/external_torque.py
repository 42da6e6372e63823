"""The paper's environment torque over a leading member axis."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_admittance.common.validation import per_joint
from drake_admittance.systems.external_torque import LinearStateTorque


class EnsembleLinearStateTorque(LeafSystem):
    """K :class:`LinearStateTorque` sources (``systems.external_torque``'s
    ExternalTorqueSource) in one LeafSystem: τ_ext = a q̇ + b q for member
    k while t_on,k ≤ t < t_off,k, zero otherwise, each member with its own
    a, b and window. The state is read only while some member's window is
    open. Ports: input ``x`` [2Kn] (the ensemble plant's state), output
    ``tau_ext`` [Kn]."""

    def __init__(self, n: int, configs: list[LinearStateTorque]):
        super().__init__()
        if not all(isinstance(c, LinearStateTorque) for c in configs):
            raise ValueError("external_torque: the ensemble prototype has the linear "
                             "state law only")
        self._K, self._n = len(configs), n
        self._a = np.array([per_joint(c.a, n) for c in configs])
        self._b = np.array([per_joint(c.b, n) for c in configs])
        self._t_on = np.array([c.t_on for c in configs])
        self._t_off = np.array([c.t_off for c in configs])
        self._zeros = np.zeros(self._K * n)
        # Before the first window opens and after the last one closes.
        self._first, self._last = float(self._t_on.min()), float(self._t_off.max())
        self._x = self.DeclareVectorInputPort("x", 2 * self._K * n)
        self.DeclareVectorOutputPort(
            "tau_ext", self._K * n, self._calc,
            prerequisites_of_calc={self.time_ticket(),
                                   self.input_port_ticket(self._x.get_index())})

    def acts_at(self, t: float) -> np.ndarray:
        """Per member, whether t is in its window (K,)."""
        return (self._t_on <= t) & (t < self._t_off)

    def _calc(self, context, output) -> None:
        t = context.get_time()
        if not self._first <= t < self._last:
            output.SetFromVector(self._zeros)
            return
        active = self.acts_at(t)
        if not active.any():
            output.SetFromVector(self._zeros)
            return
        q, v = self._x.Eval(context).reshape(2, self._K, self._n)
        tau = self._a * v + self._b * q
        tau[~active] = 0.0
        output.SetFromVector(tau.reshape(-1))
