"""The sensor models as Drake systems (all sampled at the control period h).

- Encoders: Drake's ``RotaryEncoders``, q_m = ⌊q / δ⌋ δ with δ = 2π/ticks.
- Position noise: q_m + σ_q w_k, w_k ~ N(0, 1) from Drake's ``RandomSource``
  (a new draw every h, held between draws), through a ``Gain`` and an
  ``Adder``.
- Velocity: the finite difference of the measured positions through a
  first-order low-pass at f_c, the discrete-time ``LinearSystem``
  (:func:`velocity_filter`)::

      v_k = α v_{k−1} + (1 − α)(q_m,k − q_m,k−1)/h,   α = exp(−2π f_c h),

  with state z_k = [q_m,k−1, v_{k−1}] and output v_k = C z_k + D q_m,k, so
  at t_k it gives the estimate from that instant's q_m,k.
- Torque noise: the torque the observer is fed, τ_m = τ_a + σ_τ w_k.
- Actuation delay: Drake's ``DiscreteTimeDelay`` of N updates at period h
  between the controller side and the plant's actuation input.

Nothing of it runs in Python during a simulation.
"""

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import Adder, Gain, LinearSystem, RandomSource


def velocity_filter(n: int, h: float, cutoff_hz: float) -> LinearSystem:
    """The finite difference and low-pass of the module docstring as a
    discrete LinearSystem of period h: input q_m [n], output v [n], state
    [q_m,k−1, v_{k−1}] [2n]."""
    alpha = float(np.exp(-2.0 * np.pi * cutoff_hz * h))
    g = (1.0 - alpha) / h
    eye, zero = np.eye(n), np.zeros((n, n))
    C = np.hstack([-g * eye, alpha * eye])
    D = g * eye
    A = np.vstack([np.hstack([zero, zero]), C])
    B = np.vstack([eye, D])
    return LinearSystem(A, B, C, D, time_period=h)


def add_noise(builder: DiagramBuilder, name: str, signal: OutputPort, std: np.ndarray,
              h: float) -> tuple[OutputPort, RandomSource]:
    """signal + std ⊙ w_k (elementwise) with w_k ~ N(0, I) drawn every h (RandomSource
    ``name``, seeded through the context). Returns the noisy port and the
    source."""
    n = std.size
    source = builder.AddNamedSystem(name, RandomSource(RandomDistribution.kGaussian, n, h))
    gain = builder.AddNamedSystem(f"{name}_std", Gain(np.asarray(std, dtype=float)))
    total = builder.AddNamedSystem(f"{name}_sum", Adder(2, n))
    builder.Connect(source.get_output_port(), gain.get_input_port())
    builder.Connect(signal, total.get_input_port(0))
    builder.Connect(gain.get_output_port(), total.get_input_port(1))
    return total.get_output_port(), source


def noise_seeds(seed: int, count: int) -> list[int]:
    """``count`` independent 32-bit seeds from one scenario seed
    (numpy's SeedSequence), one per noise source."""
    return [int(s) for s in np.random.SeedSequence(seed).generate_state(count)]
