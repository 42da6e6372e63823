"""Joint friction laws τ_f(q̇), per joint, for the simulated robot and the
observer's model.

Two models (``JointFrictionConfig.model``), each multiplied by ``scale``:

- ``coulomb_viscous``: a Coulomb level F_c, an optional Stribeck bump of
  height F_s above it that fades over the Stribeck velocity v_s, and a
  viscous coefficient b (on top of the model file's joint damping, which
  the plant applies itself), the sign regularized by tanh at v_reg::

      τ_f = (F_c + F_s exp(−(q̇/v_s)²)) tanh(q̇/v_reg) + b q̇

  so the static (breakaway) level is F_c + F_s, reached for |q̇| ≫ v_reg
  and |q̇| ≪ v_s. tanh reaches 0.76 of the level at q̇ = v_reg and 0.995
  at 3 v_reg.
- ``gaz_sigmoid``: the model identified for the Franka Emika Panda by Gaz,
  Cognetti, Oliva, Robuffo Giordano and De Luca, "Dynamic identification of
  the Franka Emika Panda robot with retrieval of feasible parameters using
  penalty-based optimization", IEEE RA-L 4(4), 2019::

      τ_f = φ1/(1 + exp(−φ2 (q̇ + φ3))) − φ1/(1 + exp(−φ2 φ3))

  which is 0 at rest and tends to φ1 (1 − σ(φ2 φ3)) for q̇ → +∞ and to
  −φ1 σ(φ2 φ3) for q̇ → −∞ (σ the logistic function). The preset
  ``panda_gaz2019`` holds their published φ (:data:`PRESETS`).

τ_f is the torque friction takes from the joint: the joint receives −τ_f
(friction opposes motion). :func:`friction_system` is the law as Drake's
``SymbolicVectorSystem`` from the plant state x = [q, q̇] to −τ_f (no
Python during a simulation); :class:`FrictionLaw` evaluates τ_f with
numpy, for the observer and the tests.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.symbolic import Variable, exp, tanh
from pydrake.systems.primitives import SymbolicVectorSystem

from drake_admittance.common.validation import (
    choices,
    per_joint,
    require_nonnegative,
    require_positive,
)

MODELS = ("coulomb_viscous", "gaz_sigmoid")

# Gaz et al. 2019, the friction parameters of the Panda's joints 1..7 as
# their published code gives them (FrankaEmikaPandaDynModel, franka_model.h:
# FI_1i, FI_2i, FI_3i); rounded to three digits they are the values usually
# quoted: φ1 [N·m], φ2 [s/rad], φ3 [rad/s].
PANDA_GAZ2019 = {
    "phi1": [0.54615, 0.87224, 0.64068, 1.2794, 0.83904, 0.30301, 0.56489],
    "phi2": [5.1181, 9.0657, 10.136, 5.5903, 8.3469, 17.133, 10.336],
    "phi3": [0.039533, 0.025882, -0.04607, 0.036194, 0.026226, -0.021047, 0.0035526],
}
PRESETS = {"panda_gaz2019": PANDA_GAZ2019}


@choices(model=MODELS, preset=("",) + tuple(PRESETS))
@dataclass
class JointFrictionConfig:
    """A joint friction law τ_f(q̇) per joint (see the module docstring);
    per-joint lists take one entry for every joint, or one per joint."""

    # "coulomb_viscous" or "gaz_sigmoid".
    model: str = "coulomb_viscous"
    # coulomb_viscous: Coulomb level F_c per joint [N·m].
    coulomb: list[float] = field(default_factory=lambda: [0.0])
    # coulomb_viscous: viscous coefficient b per joint, on top of the model
    # file's joint damping [N·m·s/rad].
    viscous: list[float] = field(default_factory=lambda: [0.0])
    # coulomb_viscous: Stribeck bump F_s per joint, the static level's excess
    # over F_c [N·m]; 0: none.
    stribeck_level: list[float] = field(default_factory=lambda: [0.0])
    # coulomb_viscous: Stribeck velocity v_s per joint [rad/s], > 0.
    stribeck_velocity: list[float] = field(default_factory=lambda: [0.05])
    # coulomb_viscous: regularization velocity v_reg of tanh(q̇/v_reg)
    # [rad/s], > 0. The law's slope at rest is F_c/v_reg: on the discrete
    # plant, which applies it explicitly, keep h·F_c/(v_reg·M_jj) below 1.
    regularization_velocity: float = 0.01
    # gaz_sigmoid: "" (use phi1..phi3) or a preset name ("panda_gaz2019").
    preset: str = ""
    # gaz_sigmoid: φ1 per joint [N·m], ≥ 0 (ignored with a preset).
    phi1: list[float] = field(default_factory=lambda: [0.0])
    # gaz_sigmoid: φ2 per joint [s/rad], ≥ 0 (ignored with a preset).
    phi2: list[float] = field(default_factory=lambda: [0.0])
    # gaz_sigmoid: φ3 per joint [rad/s], any sign (ignored with a preset).
    phi3: list[float] = field(default_factory=lambda: [0.0])
    # Factor on the whole law, ≥ 0 (1.3: a model 30 % above the identified one).
    scale: float = 1.0

    def check(self, n: int, where: str) -> None:
        require_nonnegative(self.scale, f"{where}.scale")
        if self.model == "coulomb_viscous":
            for name in ("coulomb", "viscous", "stribeck_level"):
                require_nonnegative(per_joint(getattr(self, name), n, f"{where}.{name}"),
                                    f"{where}.{name}")
            require_positive(per_joint(self.stribeck_velocity, n, f"{where}.stribeck_velocity"),
                             f"{where}.stribeck_velocity")
            require_positive(self.regularization_velocity, f"{where}.regularization_velocity")
            if self.preset:
                raise ValueError(f"{where}.preset: a preset is a gaz_sigmoid parameter set; "
                                 f"model is {self.model}")
            return
        if self.preset:
            size = len(PRESETS[self.preset]["phi1"])
            if size != n:
                raise ValueError(f"{where}.preset: {self.preset} has {size} joints, the robot "
                                 f"has {n}")
            return
        for name in ("phi1", "phi2"):
            require_nonnegative(per_joint(getattr(self, name), n, f"{where}.{name}"),
                                f"{where}.{name}")
        per_joint(self.phi3, n, f"{where}.phi3")


class FrictionLaw:
    """τ_f(q̇) of a validated :class:`JointFrictionConfig` for n joints, or
    of a list of K of them: the laws of K members side by side, every
    parameter an array (K, n) (scalars (K, 1)), evaluated at velocities
    (K, n). The members share the ``model`` (ValueError naming
    ``{where}.model`` otherwise)."""

    def __init__(self, config: JointFrictionConfig | list[JointFrictionConfig], n: int,
                 where: str = "friction"):
        configs = config if isinstance(config, list) else [config]
        self.model = configs[0].model
        if any(c.model != self.model for c in configs):
            raise ValueError(f"{where}.model: must be the same for every member")
        self.n = n
        if isinstance(config, list):
            laws = [FrictionLaw(c, n) for c in configs]
            names = (("coulomb", "viscous", "stribeck_level", "stribeck_velocity")
                     if self.model == "coulomb_viscous" else ("phi1", "phi2", "phi3", "offset"))
            for name in names:
                setattr(self, name, np.array([getattr(law, name) for law in laws]))
            if self.model == "coulomb_viscous":
                self.v_reg = np.array([[law.v_reg] for law in laws])
                self.has_stribeck = any(law.has_stribeck for law in laws)
            return
        s = float(config.scale)
        if self.model == "coulomb_viscous":
            self.coulomb = s * per_joint(config.coulomb, n)
            self.viscous = s * per_joint(config.viscous, n)
            self.stribeck_level = s * per_joint(config.stribeck_level, n)
            self.stribeck_velocity = per_joint(config.stribeck_velocity, n)
            self.v_reg = float(config.regularization_velocity)
            self.has_stribeck = bool(np.any(self.stribeck_level > 0))
        else:
            phi = PRESETS[config.preset] if config.preset else {
                "phi1": config.phi1, "phi2": config.phi2, "phi3": config.phi3}
            self.phi1 = s * per_joint(phi["phi1"], n)
            self.phi2 = per_joint(phi["phi2"], n)
            self.phi3 = per_joint(phi["phi3"], n)
            # The offset φ1 σ(φ2 φ3) that makes τ_f(0) = 0.
            self.offset = self.phi1 / (1.0 + np.exp(-self.phi2 * self.phi3))

    def __call__(self, v: np.ndarray) -> np.ndarray:
        """τ_f at joint velocities ``v`` [n, rad/s] (or [N, n]; [K, n] for
        K members) [N·m]."""
        v = np.asarray(v, dtype=float)
        if self.model == "coulomb_viscous":
            level = self.coulomb
            if self.has_stribeck:
                level = level + self.stribeck_level * np.exp(-(v / self.stribeck_velocity) ** 2)
            return level * np.tanh(v / self.v_reg) + self.viscous * v
        return self.phi1 / (1.0 + np.exp(-self.phi2 * (v + self.phi3))) - self.offset

    def max_slope(self) -> np.ndarray:
        """An upper bound of dτ_f/dq̇ per joint [N·m·s/rad]: (F_c + F_s)/v_reg
        + b (tanh's slope at rest; the Stribeck factor is flat there), or
        φ1 φ2/4 (the logistic function's steepest slope)."""
        if self.model == "coulomb_viscous":
            return (self.coulomb + self.stribeck_level) / self.v_reg + self.viscous
        return 0.25 * self.phi1 * self.phi2

    def symbolic(self, v: list[Variable]) -> list:
        """τ_f as pydrake.symbolic expressions of the velocity variables
        (a law of one config)."""
        out = []
        for i, vi in enumerate(v):
            if self.model == "coulomb_viscous":
                level = float(self.coulomb[i])
                if self.stribeck_level[i] > 0:
                    level = level + float(self.stribeck_level[i]) * exp(
                        -(vi / float(self.stribeck_velocity[i])) ** 2)
                out.append(level * tanh(vi / self.v_reg) + float(self.viscous[i]) * vi)
            else:
                out.append(float(self.phi1[i]) / (1.0 + exp(
                    -float(self.phi2[i]) * (vi + float(self.phi3[i])))) - float(self.offset[i]))
        return out


def friction_system(config: JointFrictionConfig, n: int,
                    continuous: bool = False) -> SymbolicVectorSystem:
    """Drake's SymbolicVectorSystem with input x = [q, q̇] [2n] and output
    −τ_f(q̇) [n, N·m], the generalized force friction applies to the joints
    (direct feedthrough).

    Drake's SymbolicVectorSystem refuses to compute time derivatives
    without a continuous state, which a diagram with continuous states asks
    of every subsystem. For such a diagram (``continuous``) the system
    carries one unused continuous state with zero derivative (it adds
    nothing to the integrator's error estimate); else none."""
    x = [Variable(f"x{i}") for i in range(2 * n)]
    tau_f = FrictionLaw(config, n).symbolic(x[n:])
    output = [-t for t in tau_f]
    if continuous:
        unused = Variable("unused")
        return SymbolicVectorSystem(state=[unused], input=x, dynamics=[0.0 * unused],
                                    output=output)
    return SymbolicVectorSystem(input=x, output=output)
