"""The adaptive RBF neural-network controller's gains (eqs. 25–26, 31–32)."""

from dataclasses import dataclass, field

import numpy as np

from drake_admittance.common.validation import (
    choices,
    per_joint,
    require_nonnegative,
    require_positive,
)
from drake_admittance.controllers.rbf import RbfConfig
from drake_admittance.controllers.tracking_law import ROBUST_TERMS, check_tracking_gains

WEIGHT_UPDATES = ("continuous", "per_period")


@dataclass
class NetworkGains:
    """Learning rate Θ and σ-modification δ of one network, per joint (row i)."""

    # Learning rate Θ per joint.
    theta: list[float] = field(default_factory=lambda: [0.01])
    # σ-modification δ per joint: the weights' leakage −Θδŵ.
    delta: list[float] = field(default_factory=lambda: [15.0])

    def check(self, n: int, where: str) -> None:
        require_positive(per_joint(self.theta, n, f"{where}.theta"), f"{where}.theta")
        require_nonnegative(per_joint(self.delta, n, f"{where}.delta"), f"{where}.delta")


@choices(robust_term=ROBUST_TERMS, weight_update=WEIGHT_UPDATES)
@dataclass
class AdaptiveNNConfig:
    """Gains of the adaptive RBF controller; the defaults are the paper's
    (section IV-A) where they are scalar."""

    # Sliding-variable gain K [1/s] in e_v = ė_q + K e_q.
    K: list[float] = field(default_factory=lambda: [10.0])
    # Feedback gain K_v [N·m·s/rad]; Baxter: [5, 6, 5, 4, 1, 1, 1].
    K_v: list[float] = field(default_factory=lambda: [5.0])
    # Robust gain K_s [N·m].
    K_s: list[float] = field(default_factory=lambda: [2.0])
    # "sign": the literal K_s sgn(e_v); "boundary_layer": K_s tanh(e_v / φ);
    # "none": no robust term.
    robust_term: str = "boundary_layer"
    # Boundary-layer width φ [rad/s] per joint. Narrower is closer to sgn but
    # stiffer: in continuous time on the Baxter (wrist inertia ~1e-3 kg·m²)
    # 0.05 costs ~19,000 integrator steps per simulated second, 0.2 ~5,300,
    # 1.0 ~1,700; with a sampled controller (control_period h) it must keep
    # (K_v + K_s/φ)·h/I < 2 on every joint (tracking_law.sampled_loop_factors).
    boundary_width: list[float] = field(default_factory=lambda: [0.2])
    # Coefficient of e_q in eq. (26). +1 makes the Lyapunov cross terms cancel
    # (see AdaptiveNNController); the paper prints −1.
    e_q_coupling: float = 1.0
    # Subtract the estimated external torque, as eq. (26) does.
    tau_ext_feedforward: bool = True
    # How the weights follow the update laws (31)-(32): "continuous" (the
    # default): continuous states under the error-controlled integrator;
    # "per_period" (sampled controller only, control_period > 0): the exact
    # solution over each period as discrete state (AdaptiveNNController).
    weight_update: str = "continuous"
    # Update-law gains of the inertia network D̂(q).
    D: NetworkGains = field(default_factory=NetworkGains)
    # Update-law gains of the Coriolis network Ĉ(q, q̇).
    C: NetworkGains = field(default_factory=NetworkGains)
    # Update-law gains of the gravity network Ĝ(q).
    G: NetworkGains = field(default_factory=NetworkGains)
    # Layout of the networks' Gaussian nodes.
    rbf: RbfConfig = field(default_factory=RbfConfig)

    def check(self, n: int, where: str) -> None:
        check_tracking_gains(self, n, where)


def position_ranges(
    rbf: RbfConfig, limits: tuple[np.ndarray, np.ndarray], n: int
) -> tuple[np.ndarray, np.ndarray]:
    """The RBF position range: the config's, or the joint limits (±π where
    infinite)."""
    if rbf.q_min or rbf.q_max:
        return per_joint(rbf.q_min, n), per_joint(rbf.q_max, n)
    lower = np.where(np.isfinite(limits[0]), limits[0], -np.pi)
    upper = np.where(np.isfinite(limits[1]), limits[1], np.pi)
    return lower, upper
