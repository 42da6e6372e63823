"""Gaussian radial-basis-function features (eqs. 13–15)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class RbfConfig:
    """Layout of the RBF networks' hidden nodes.

    The default follows the convention common in this literature for
    "7 NN nodes for each input dimension": m = ``num_nodes`` centres, centre k
    having every input coordinate at the k-th of m evenly spaced points of
    that input's range (m nodes in all, not a lattice of m^dim nodes).
    """

    num_nodes: int = 7
    # Position range per joint [rad]; empty means the joint limits of the
    # nominal model (±π where a joint has none).
    q_min: list[float] = field(default_factory=list)
    q_max: list[float] = field(default_factory=list)
    # Velocity range ±v_max per joint for the C network's q̇ inputs [rad/s].
    v_max: float = 1.5
    # Width η of every Gaussian, relative to the distance between adjacent
    # centres (η = width_factor · ‖c_{k+1} − c_k‖).
    width_factor: float = 1.0


class RbfFeatures:
    """S(z) = [exp(−‖z − c_k‖² / η²)]_k for centres c_k on the diagonal of a box.

    ``lower`` and ``upper`` are the box corners (one entry per input). The
    feature vector has ``num_nodes`` entries and is bounded by √m (eq. 15).
    """

    def __init__(self, lower: np.ndarray, upper: np.ndarray, num_nodes: int, width_factor: float):
        lower = np.asarray(lower, dtype=float)
        upper = np.asarray(upper, dtype=float)
        if num_nodes < 1:
            raise ValueError(f"rbf.num_nodes: must be >= 1, got {num_nodes}")
        if not width_factor > 0:
            raise ValueError(f"rbf.width_factor: must be > 0, got {width_factor}")
        if np.any(~(upper > lower)):
            raise ValueError("rbf: every input range needs lower < upper")
        steps = np.linspace(0.0, 1.0, num_nodes)
        # centres[k] = lower + steps[k] (upper − lower)
        self.centres = lower[None, :] + steps[:, None] * (upper - lower)[None, :]
        spacing = np.linalg.norm(upper - lower) / max(num_nodes - 1, 1)
        self.width = width_factor * spacing
        self._inv_width_sq = 1.0 / self.width**2

    @property
    def num_nodes(self) -> int:
        return self.centres.shape[0]

    def __call__(self, z: np.ndarray) -> np.ndarray:
        d = z[None, :] - self.centres
        return np.exp(-np.einsum("kd,kd->k", d, d) * self._inv_width_sq)
