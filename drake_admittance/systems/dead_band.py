"""A continuous dead band (soft thresholding) on an estimate, per entry."""

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Adder, Gain, Saturation


def soft_threshold(x: np.ndarray, d: np.ndarray) -> np.ndarray:
    """sign(x) max(|x| − d, 0) = x − clamp(x, −d, d), per entry: zero for
    |x| ≤ d, x reduced by d in magnitude beyond; continuous, slope 0 or 1."""
    x = np.asarray(x, dtype=float)
    return x - np.clip(x, -d, d)


def dead_band_system(levels: np.ndarray) -> Diagram:
    """y = x − clamp(x, −d, d) per entry (:func:`soft_threshold`), d =
    ``levels`` ≥ 0, from Drake's primitives: a ``Saturation`` at ±d, a
    ``Gain`` of −1 and an ``Adder`` (no state, direct feedthrough, no
    Python in a simulation). Ports: input ``x``, output ``y``, the levels'
    size."""
    d = np.asarray(levels, dtype=float)
    n = d.size
    builder = DiagramBuilder()
    clamp = builder.AddNamedSystem("clamp", Saturation(-d, d))
    negate = builder.AddNamedSystem("negate", Gain(-1.0, n))
    total = builder.AddNamedSystem("sum", Adder(2, n))
    builder.ExportInput(clamp.get_input_port(), "x")
    builder.ConnectInput("x", total.get_input_port(0))
    builder.Connect(clamp.get_output_port(), negate.get_input_port())
    builder.Connect(negate.get_output_port(), total.get_input_port(1))
    builder.ExportOutput(total.get_output_port(), "y")
    return builder.Build()
