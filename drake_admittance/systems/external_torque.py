"""A configurable external torque applied to the robot over a time window."""

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import LeafSystem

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

    Ports (n joints): input ``x`` [2n] (plant state); output ``tau_ext``
    [n, N·m], the generalized force on the robot (same sign convention as
    MomentumObserver).
    """

    def __init__(self, n: int, config: ExternalTorqueConfig):
        super().__init__()
        self._n = n
        self._config = config
        self._x = self.DeclareVectorInputPort("x", 2 * n)
        self._reads_state = isinstance(config, LinearStateTorque)
        if self._reads_state:
            self._a = per_joint(config.a, n)
            self._b = per_joint(config.b, n)
            prerequisites = {self.time_ticket(), self.input_port_ticket(self._x.get_index())}
        elif isinstance(config, ConstantTorque):
            self._value = per_joint(config.value, n)
            prerequisites = {self.time_ticket()}
        elif isinstance(config, SinusoidalTorque):
            self._amp = per_joint(config.amplitude, n)
            self._freq = per_joint(config.frequency, n)
            prerequisites = {self.time_ticket()}
        else:
            raise TypeError(f"unknown external torque type {type(config).__name__}")
        self.DeclareVectorOutputPort("tau_ext", n, self._calc, prerequisites_of_calc=prerequisites)

    def acts_at(self, t: float) -> bool:
        """Whether t is in the window t_on ≤ t < t_off where the torque acts."""
        return self._config.t_on <= t < self._config.t_off

    def torque(self, t: float, x: np.ndarray | None) -> np.ndarray:
        """τ_ext at time t and plant state x (x unused outside the window
        and by the laws of time only)."""
        c = self._config
        n = self._n
        if not self.acts_at(t):
            return np.zeros(n)
        if self._reads_state:
            return self._a * x[n:] + self._b * x[:n]
        if isinstance(c, ConstantTorque):
            return self._value.copy()
        return self._amp * np.sin(self._freq * (t - c.t_on))

    def _calc(self, context, output) -> None:
        # The state only where the linear law acts: outside its window the
        # torque is zero and the input is not evaluated.
        t = context.get_time()
        x = self._x.Eval(context) if self._reads_state and self.acts_at(t) else None
        output.SetFromVector(self.torque(t, x))
