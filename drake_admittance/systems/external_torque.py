"""A configurable external torque applied to the robot over a time window."""

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_admittance.common.member_axis import (
    joint_values,
    member_configs,
    same_for_all,
    scalar_values,
)
from drake_admittance.common.validation import allow_inf, per_joint


class _Window:
    """The time window t_on ≤ t < t_off; ``t_off: .inf`` never closes it."""

    def check(self, n: int, where: str) -> None:
        if not self.t_on >= 0:
            raise ValueError(f"{where}.t_on: must be >= 0, got {self.t_on}")
        if not self.t_off > self.t_on:
            raise ValueError(
                f"{where}.t_off: must be later than t_on ({self.t_on}), got {self.t_off}")
        for name in self._PER_JOINT:
            per_joint(getattr(self, name), n, f"{where}.{name}")


@allow_inf("t_off")
@dataclass
class LinearStateTorque(_Window):
    """The paper's environment law (section IV-C): τ_ext = a·q̇ + b·q per joint."""

    # Velocity coefficient per joint.
    a: list[float] = field(default_factory=lambda: [0.3])  # [N·m·s/rad]
    # Position coefficient per joint.
    b: list[float] = field(default_factory=lambda: [0.2])  # [N·m/rad]
    # Start of the window in which the torque acts.
    t_on: float = 13.0  # [s]
    # End of the window.
    t_off: float = 15.0  # [s]

    _PER_JOINT = ("a", "b")


@allow_inf("t_off")
@dataclass
class ConstantTorque(_Window):
    """τ_ext = value per joint."""

    # Torque per joint.
    value: list[float] = field(default_factory=lambda: [0.0])  # [N·m]
    # Start of the window in which the torque acts.
    t_on: float = 0.0  # [s]
    # End of the window.
    t_off: float = float("inf")  # [s]

    _PER_JOINT = ("value",)


@allow_inf("t_off")
@dataclass
class SinusoidalTorque(_Window):
    """τ_ext = amplitude · sin(frequency · (t − t_on)) per joint."""

    # Amplitude per joint.
    amplitude: list[float] = field(default_factory=lambda: [0.0])  # [N·m]
    # Angular frequency per joint.
    frequency: list[float] = field(default_factory=lambda: [1.0])  # [rad/s]
    # Start of the window in which the torque acts (phase zero there).
    t_on: float = 0.0  # [s]
    # End of the window.
    t_off: float = float("inf")  # [s]

    _PER_JOINT = ("amplitude", "frequency")


ExternalTorqueConfig = LinearStateTorque | ConstantTorque | SinusoidalTorque


class ExternalTorqueSource(LeafSystem):
    """Outputs the external generalized torque applied to the robot.

    The torque acts for t_on ≤ t < t_off and is zero otherwise. The linear
    law reads the plant state, the others depend on time only.

    Members: ``config`` is one config (one robot) or a list of K, the
    sources of K members on a leading member axis, each with its own
    numbers and window; the members share the kind of law (ValueError
    naming ``external_torque`` otherwise). The state is read only while
    some member's window is open.

    Ports (K members of n joints, member-major: entry k n + i is joint i of
    member k; K = 1 for one config): input ``x`` [2Kn] (plant state: q of
    every member, then q̇ of every member); output ``tau_ext`` [Kn, N·m],
    the generalized force on the robot (same sign convention as
    MomentumObserver).
    """

    def __init__(self, n: int, config: ExternalTorqueConfig | list[ExternalTorqueConfig]):
        super().__init__()
        configs, stacked = member_configs(config, "external_torque")
        kind = same_for_all([type(c) for c in configs], "external_torque")
        self._n, self._K = n, len(configs)
        self._shape = (self._K, n) if stacked else (n,)
        self._kind = kind
        self._x = self.DeclareVectorInputPort("x", 2 * self._K * n)
        # The windows: floats for one config, (K, 1) for K.
        self._t_on = scalar_values([c.t_on for c in configs], stacked)
        self._t_off = scalar_values([c.t_off for c in configs], stacked)
        self._first = float(np.min(self._t_on))
        self._last = float(np.max(self._t_off))
        self._zeros = np.zeros(self._shape)
        self._reads_state = kind is LinearStateTorque
        if self._reads_state:
            self._a = joint_values([c.a for c in configs], n, stacked)
            self._b = joint_values([c.b for c in configs], n, stacked)
            prerequisites = {self.time_ticket(), self.input_port_ticket(self._x.get_index())}
        elif kind is ConstantTorque:
            self._value = joint_values([c.value for c in configs], n, stacked)
            prerequisites = {self.time_ticket()}
        elif kind is SinusoidalTorque:
            self._amp = joint_values([c.amplitude for c in configs], n, stacked)
            self._freq = joint_values([c.frequency for c in configs], n, stacked)
            prerequisites = {self.time_ticket()}
        else:
            raise TypeError(f"unknown external torque type {kind.__name__}")
        self.DeclareVectorOutputPort("tau_ext", self._K * n, self._calc,
                                     prerequisites_of_calc=prerequisites)

    @property
    def num_members(self) -> int:
        return self._K

    def acts_at(self, t: float) -> bool | np.ndarray:
        """Whether t is in the window t_on ≤ t < t_off where the torque
        acts: a bool for one config, per member (K, 1) for K."""
        return (self._t_on <= t) & (t < self._t_off)

    def torque(self, t: float, x: np.ndarray | None) -> np.ndarray:
        """τ_ext at time t and plant state x, of shape (n,) for one config
        or (K, n) for K (x unused outside every window and by the laws of
        time only)."""
        if not self._first <= t < self._last:
            return self._zeros.copy()
        active = self.acts_at(t)
        if not np.any(active):
            return self._zeros.copy()
        if self._reads_state:
            q, v = np.asarray(x, dtype=float).reshape((2,) + self._shape)
            tau = self._a * v + self._b * q
        elif self._kind is ConstantTorque:
            tau = self._value.copy()
        else:
            tau = self._amp * np.sin(self._freq * (t - self._t_on))
        if self._K > 1:
            tau = np.where(active, tau, 0.0)
        return tau

    def _calc(self, context, output) -> None:
        # The state only where the linear law acts: outside every window
        # the torque is zero and the input is not evaluated.
        t = context.get_time()
        reads = self._reads_state and self._first <= t < self._last and np.any(self.acts_at(t))
        x = self._x.Eval(context) if reads else None
        output.SetFromVector(self.torque(t, x).reshape(-1))
