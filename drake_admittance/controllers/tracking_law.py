"""The tracking law (26) that the adaptive and the known-model controllers
share, and the stability limit of its sampled-data loop.

Eq. (26), coupling sign corrected (see AdaptiveNNController)::

    τ = s e_q + [D̂ α̇ + Ĉ α + Ĝ] − τ̂_ext + K_v (e_v + ξ) + K_s sgn(e_v)

The bracket is the controller's model of the robot (the networks, or the
nominal model); everything else is common.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drake_admittance.common.validation import per_joint, require_nonnegative, require_positive
from drake_admittance.controllers.members import require_shared

ROBUST_TERMS = ("sign", "boundary_layer", "none")


@dataclass(frozen=True)
class TrackingGains:
    """The validated per-joint gains of eq. (26): arrays [n], or [K, n] for
    K members (:func:`member_tracking_gains`), every operation elementwise."""

    K: np.ndarray  # sliding-variable gain [1/s]
    K_v: np.ndarray  # feedback gain [N·m·s/rad]
    K_s: np.ndarray  # robust gain [N·m]
    phi: np.ndarray  # boundary-layer width φ [rad/s]
    robust_term: str  # one of ROBUST_TERMS
    e_q_coupling: float = 1.0  # s
    tau_ext_feedforward: bool = True

    def robust(self, e_v: np.ndarray) -> np.ndarray:
        """K_s sgn(e_v) ("sign"), K_s tanh(e_v/φ) ("boundary_layer") or 0."""
        if self.robust_term == "sign":
            return self.K_s * np.sign(e_v)
        if self.robust_term == "boundary_layer":
            return self.K_s * np.tanh(e_v / self.phi)
        return np.zeros_like(e_v)

    def velocity_gain(self) -> np.ndarray:
        """The slope of the law in e_v at e_v = 0 that the sampled loop
        sees: K_v + K_s/φ with the boundary layer, K_v otherwise (the sign
        term kicks instead; see :func:`sampled_loop_factors`)."""
        if self.robust_term == "boundary_layer":
            return self.K_v + self.K_s / self.phi
        return self.K_v


def check_tracking_gains(config, n: int, where: str) -> None:
    """A controller config's check of K (> 0), K_v (> 0), K_s (≥ 0) and the
    boundary width φ (> 0), per joint; ``robust_term`` is one of
    ROBUST_TERMS by the config's ``choices``."""
    require_positive(per_joint(config.K, n, f"{where}.K"), f"{where}.K")
    require_positive(per_joint(config.K_v, n, f"{where}.K_v"), f"{where}.K_v")
    require_nonnegative(per_joint(config.K_s, n, f"{where}.K_s"), f"{where}.K_s")
    require_positive(per_joint(config.boundary_width, n, f"{where}.boundary_width"),
                     f"{where}.boundary_width")


def tracking_gains(config, n: int) -> TrackingGains:
    """The per-joint gains of a validated controller config that has K, K_v,
    K_s, robust_term, boundary_width, tau_ext_feedforward and, optionally,
    e_q_coupling (default +1)."""
    return TrackingGains(
        K=per_joint(config.K, n), K_v=per_joint(config.K_v, n),
        K_s=per_joint(config.K_s, n), phi=per_joint(config.boundary_width, n),
        robust_term=config.robust_term,
        e_q_coupling=float(getattr(config, "e_q_coupling", 1.0)),
        tau_ext_feedforward=bool(config.tau_ext_feedforward),
    )


def member_tracking_gains(configs: list, n: int, where: str = "controller") -> TrackingGains:
    """The gains of K validated controller configs (see :func:`tracking_gains`)
    stacked on a leading member axis, arrays [K, n]; ``robust_term``,
    ``e_q_coupling`` and ``tau_ext_feedforward`` are structure, equal across
    members (else ValueError naming the field)."""
    require_shared(configs, ("robust_term", "e_q_coupling", "tau_ext_feedforward"), where)
    gains = [tracking_gains(c, n) for c in configs]
    return TrackingGains(
        K=np.stack([g.K for g in gains]), K_v=np.stack([g.K_v for g in gains]),
        K_s=np.stack([g.K_s for g in gains]), phi=np.stack([g.phi for g in gains]),
        robust_term=gains[0].robust_term, e_q_coupling=gains[0].e_q_coupling,
        tau_ext_feedforward=gains[0].tau_ext_feedforward,
    )


def tracking_torque(gains: TrackingGains, e_q: np.ndarray, e_v: np.ndarray,
                    model_terms: np.ndarray, xi: np.ndarray,
                    tau_ext_hat: np.ndarray | None) -> np.ndarray:
    """Eq. (26): τ = s e_q + model_terms + K_v (e_v + ξ) + robust(e_v) − τ̂_ext
    (the last term only with ``tau_ext_feedforward``; ``tau_ext_hat`` may be
    None then)."""
    # In place, in the order written (s = 1 multiplies by nothing).
    tau = e_q + model_terms if gains.e_q_coupling == 1.0 else (
        gains.e_q_coupling * e_q + model_terms)
    feedback = np.add(e_v, xi)
    feedback *= gains.K_v
    tau += feedback
    tau += gains.robust(e_v)
    if gains.tau_ext_feedforward:
        tau -= tau_ext_hat
    return tau


def sampled_loop_factors(gains: TrackingGains, period: float,
                         mass_matrix: np.ndarray) -> np.ndarray:
    """The sampled-data loop's stability factors a_j (not in the paper).

    With the command held over a period h, the velocity loop of joint j is
    close to v_{k+1} = (1 − a_j) v_k with::

        a_j = h · (D⁻¹)_jj · (K_v + K_s/φ)_j     (boundary layer; K_v alone
                                                 for "none" and "sign")

    It is stable only for a_j < 2 (ringing from a_j > 1). ``mass_matrix`` is
    D(q) at the posture of interest.
    """
    inv_inertia = np.diag(np.linalg.inv(np.asarray(mass_matrix, dtype=float)))
    return float(period) * inv_inertia * gains.velocity_gain()


# The condition on sampled_loop_factors, as the warnings state it.
SAMPLED_LOOP_CONDITION = "(K_v + K_s/φ)·h·(D⁻¹)_jj < 2"
