"""A continuous dead band (soft thresholding) on an estimate, per entry."""

import numpy as np
from pydrake.symbolic import Variable, max, min
from pydrake.systems.primitives import SymbolicVectorSystem


def soft_threshold(x: np.ndarray, d: np.ndarray) -> np.ndarray:
    """sign(x) max(|x| − d, 0) = x − clamp(x, −d, d), per entry: zero for
    |x| ≤ d, x reduced by d in magnitude beyond; continuous, slope 0 or 1."""
    x = np.asarray(x, dtype=float)
    return x - np.clip(x, -d, d)


def dead_band_system(levels: np.ndarray) -> SymbolicVectorSystem:
    """Drake's SymbolicVectorSystem y = x − min(max(x, −d), d) per entry
    (:func:`soft_threshold`), d = ``levels`` ≥ 0; input and output of the
    levels' size, no state, direct feedthrough (no Python in a simulation)."""
    x = [Variable(f"x{i}") for i in range(len(levels))]
    y = [xi - min(max(xi, -float(d)), float(d)) for xi, d in zip(x, levels, strict=True)]
    return SymbolicVectorSystem(input=x, output=y)
