"""The gain conditions of the paper's stability proof (appendix, eq. 46).

The proof needs, with diagonal gains,

    K_v − I ≥ 0                 (e_v term)
    2 K_ξ − I − K_vᵀ K_v ≥ 0    (ξ term, only with the compensator)

and positive M_d, C_d, K_d (admittance) and K_p (observer). The positivity
conditions are input errors (the configs' own checks reject them before a
diagram is built); the two gain conditions above are warnings, not errors:
the paper's own Test B gains (K_ξ = 0 on six joints) violate the second.
"""

from __future__ import annotations

import numpy as np

from drake_admittance.common.validation import per_joint
from drake_admittance.controllers.adaptive_impedance import AdaptiveImpedanceConfig
from drake_admittance.controllers.adaptive_nn import AdaptiveNNConfig
from drake_admittance.controllers.computed_torque import ComputedTorqueConfig
from drake_admittance.controllers.tracking_law import (
    SAMPLED_LOOP_CONDITION,
    sampled_loop_factors,
    tracking_gains,
)


def _joints(mask: np.ndarray, names) -> str:
    return ", ".join(names[i] for i in np.flatnonzero(mask))


def stability_warnings(config, joint_names) -> list[str]:
    """Returns one message per violated condition, naming the joints and values.

    ``config`` is a validated DiagramConfig; ``joint_names`` the robot's
    joint names.
    """
    names = list(joint_names)
    n = len(names)
    warnings: list[str] = []
    controller = config.controller
    if isinstance(controller, AdaptiveImpedanceConfig):
        controller = controller.nn
    K_v = None
    if isinstance(controller, (AdaptiveNNConfig, ComputedTorqueConfig)):
        K_v = per_joint(controller.K_v, n)
        bad = K_v - 1.0 < 0
        if bad.any():
            warnings.append(
                f"stability: K_v − I ≥ 0 violated on {_joints(bad, names)} "
                f"(K_v = {K_v[bad].tolist()})"
            )
    if config.compensator is not None and K_v is not None:
        K_xi = per_joint(config.compensator.K_xi, n)
        margin = 2.0 * K_xi - 1.0 - K_v**2
        bad = margin < 0
        if bad.any():
            warnings.append(
                f"stability: 2K_ξ − I − K_vᵀK_v ≥ 0 violated on {_joints(bad, names)} "
                f"(2K_ξ − 1 − K_v² = {np.round(margin[bad], 6).tolist()})"
            )
    return warnings


def sampled_loop_warnings(config, mass_matrix: np.ndarray, joint_names) -> list[str]:
    """The sampled-data loop's own stability condition (not in the paper):
    a_j < 2 for the factors a_j of :func:`tracking_law.sampled_loop_factors`,
    with ``mass_matrix`` D(q) at the initial posture. With ``robust_term:
    sign`` every sample also kicks the joint velocity by about K_s·h·(D⁻¹)_jj, a limit cycle of that
    amplitude; it is reported where it exceeds 0.1 rad/s. Returns no message
    in continuous time or for controllers without these gains.
    """
    h = float(config.control_period)
    controller = config.controller
    if isinstance(controller, AdaptiveImpedanceConfig):
        controller = controller.nn
    if not h > 0 or not isinstance(controller, (AdaptiveNNConfig, ComputedTorqueConfig)):
        return []
    names = list(joint_names)
    n = len(names)
    gains = tracking_gains(controller, n)
    a = sampled_loop_factors(gains, h, mass_matrix)
    warnings = []
    bad = a >= 2.0
    if bad.any():
        warnings.append(
            f"stability: sampled loop {SAMPLED_LOOP_CONDITION} violated on "
            f"{_joints(bad, names)} ({np.round(a[bad], 3).tolist()} at control_period = {h:g} s): "
            "the held command makes these joints oscillate; widen controller.boundary_width "
            "or shorten control_period"
        )
    if controller.robust_term == "sign":
        inv_inertia = np.diag(np.linalg.inv(np.asarray(mass_matrix, dtype=float)))
        kick = gains.K_s * h * inv_inertia
        bad = kick > 0.1
        if bad.any():
            warnings.append(
                f"stability: sampled sgn(e_v) kicks {_joints(bad, names)} by "
                f"{np.round(kick[bad], 3).tolist()} rad/s per sample (K_s·h·(D⁻¹)_jj): "
                "expect a limit cycle of that size"
            )
    return warnings
