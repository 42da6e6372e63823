"""Auxiliary system that compensates actuator saturation (eqs. 29–30)."""

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_admittance.common.member_axis import (
    joint_values,
    member_configs,
    same_for_all,
    scalar_values,
)
from drake_admittance.common.validation import (
    choices,
    per_joint,
    require_nonnegative,
    require_positive,
)

COMPENSATOR_LAWS = ("paper", "paper_literal", "anti_windup")


@choices(law=COMPENSATOR_LAWS)
@dataclass
class SaturationCompensatorConfig:
    """Gains of the auxiliary system ξ.

    ``law`` is one of:

    - "paper": eq. (30) as its continuous dynamics behave, realised robustly
      (see SaturationCompensator);
    - "paper_literal": eq. (30) as printed (with the ξ factor restored), the
      ‖ξ‖² denominator floored at μ²; stiff, for comparison only;
    - "anti_windup": the simpler auxiliary system ξ̇ = −K_ξ ξ + Δτ.
    """

    # "paper", "paper_literal" or "anti_windup" (see above).
    law: str = "paper"
    # Per-joint gain K_ξ [1/s]; the paper's Test B uses [25, 0, 0, 0, 0, 0, 0].
    K_xi: list[float] = field(default_factory=lambda: [25.0])
    # Radius μ of the ball ‖ξ‖ ≤ μ [N·m]. The paper only calls it "small".
    mu: float = 0.05
    # "paper" law: fraction of μ over which the outward motion is faded out
    # as ξ approaches the sphere ‖ξ‖ = μ.
    boundary_fraction: float = 0.2
    # "paper" law: rate at which a ξ outside the ball returns to it [1/s]
    # (the printed law's ~1e8 1/s, capped).
    return_rate: float = 1000.0

    def check(self, n: int, where: str) -> None:
        require_nonnegative(per_joint(self.K_xi, n, f"{where}.K_xi"), f"{where}.K_xi")
        require_positive(self.mu, f"{where}.mu")
        if not 0.0 < self.boundary_fraction <= 1.0:
            raise ValueError(
                f"{where}.boundary_fraction: must be in (0, 1], got {self.boundary_fraction}")
        require_positive(self.return_rate, f"{where}.return_rate")


def _smoothstep(u):
    u = _minimum(_maximum(u, 0.0), 1.0)
    return u * u * (3.0 - 2.0 * u)


# The scalar operations of the law on the member axis: per member arrays
# (K, 1) for K members, Python floats for one (as fast as the builtins).

def _dot(a: np.ndarray, b: np.ndarray):
    """a · b per member: a float for vectors (n,), (K, 1) for (K, n)."""
    if a.ndim == 1:
        return float(a @ b)
    return np.einsum("ki,ki->k", a, b)[:, None]


def _sqrt(a):
    return np.sqrt(a) if isinstance(a, np.ndarray) else math.sqrt(a)


def _maximum(a, b):
    return np.maximum(a, b) if isinstance(a, np.ndarray) else max(a, b)


def _minimum(a, b):
    return np.minimum(a, b) if isinstance(a, np.ndarray) else min(a, b)


def _any(condition) -> bool:
    return bool(condition.any()) if isinstance(condition, np.ndarray) else condition


def _where(condition, a, b):
    if isinstance(condition, np.ndarray):
        return np.where(condition, a, b)
    return a if condition else b


class SaturationCompensator(LeafSystem):
    """The auxiliary state ξ that feeds K_v ξ into the control law (26).

    Printed eq. (30), with the ξ factor that the printed text lost restored
    (it is what makes the term a vector, and what eq. (43) uses)::

        ξ̇ = −K_ξ ξ − ((|e_vᵀ Δτ| + ½ ΔτᵀΔτ) / ‖ξ‖²) ξ + Δτ    if ‖ξ‖ > μ
        ξ̇ = 0                                                  if ‖ξ‖ ≤ μ

    with Δτ = Sat(τ) − τ (eq. 29). Sign convention: Δτ < 0 when the command
    exceeds the upper limit; ξ then goes negative and K_v ξ lowers the
    command.

    **Inside the ball.** Taken literally, ξ(0) = 0 never moves and the
    compensator never acts. Inside the ball this system uses
    ξ̇ = f(ξ) := −K_ξ ξ + Δτ (the outside law without its stiff radial
    term), so it engages from ξ(0) = 0 as soon as Δτ ≠ 0.

    **On the sphere ("paper" law).** The extra term −g ξ, with
    g = (|e_vᵀΔτ| + ½‖Δτ‖²)/‖ξ‖², is purely radial. Outside the ball it
    contracts ‖ξ‖ at a rate of order g ≈ 1e8 1/s (μ = 1e-3, Δτ = 10 N·m),
    while the inside law pushes ξ outward: the continuous dynamics slide on
    the sphere ‖ξ‖ = μ with the tangential part of f. This system
    implements that sliding motion directly::

        ξ̇ = f − σ(‖ξ‖) ξ̂ max(ξ̂ᵀf, 0) − λ max(‖ξ‖ − μ, 0) ξ̂,   ξ̂ = ξ/‖ξ‖

    σ rises smoothly (smoothstep) from 0 at ‖ξ‖ = (1 − w)μ to 1 at μ, so the
    outward component fades out before the sphere and the right-hand side is
    continuous; λ (``return_rate``) brings a ξ that starts outside back to
    the ball at a finite rate. The tangential dynamics equal the printed
    law's exactly, ‖ξ‖ ≤ μ is invariant, and nothing divides by ‖ξ‖².
    Hence |K_v ξ| ≤ K_v μ: the compensation is bounded by K_v μ per joint,
    whatever Δτ is.

    **"paper_literal".** The printed law outside the ball, with the
    denominator max(‖ξ‖², μ²), and f inside: a discontinuous, very stiff
    right-hand side, kept only to compare against.

    **"anti_windup".** ξ̇ = −K_ξ ξ + Δτ everywhere (no ball).

    Members: ``config`` is one config (one robot) or a list of K, the
    compensators of K members on a leading member axis (ξ, e_v, Δτ of shape
    (K, n), ‖ξ‖ per member), each with its own K_ξ, μ, boundary fraction
    and return rate; the members share the ``law`` (ValueError naming
    ``compensator.law`` otherwise).

    Ports (K members of n joints, member-major: entry k n + i is joint i of
    member k; K = 1 for one config): inputs ``e_v`` [Kn, rad/s],
    ``delta_tau`` [Kn, N·m]; output ``xi`` [Kn, N·m], which depends only on
    the state.

    State: ``xi`` [Kn], ξ(0) = 0.
    """

    def __init__(self, n: int,
                 config: SaturationCompensatorConfig | list[SaturationCompensatorConfig]):
        super().__init__()
        configs, stacked = member_configs(config, "compensator")
        self._n, self._K = n, len(configs)
        self._shape = (self._K, n) if stacked else (n,)
        self._law = same_for_all([c.law for c in configs], "compensator.law")
        self._K_xi = joint_values([c.K_xi for c in configs], n, stacked)
        # Floats for one config, (K, 1) for K.
        self._mu = scalar_values([c.mu for c in configs], stacked)
        self._w = scalar_values([c.boundary_fraction for c in configs], stacked)
        self._lambda = scalar_values([c.return_rate for c in configs], stacked)
        Kn = self._K * n
        self._e_v = self.DeclareVectorInputPort("e_v", Kn)
        self._delta_tau = self.DeclareVectorInputPort("delta_tau", Kn)
        self.DeclareContinuousState(Kn)
        self.DeclareVectorOutputPort(
            "xi", Kn, self._calc_xi, prerequisites_of_calc={self.xc_ticket()}
        )

    @property
    def num_members(self) -> int:
        return self._K

    @property
    def law(self) -> str:
        return self._law

    @property
    def mu(self) -> float | np.ndarray:
        """μ: a float for one config, per member (K, 1) for K."""
        return self._mu

    def _calc_xi(self, context, output) -> None:
        output.SetFromVector(context.get_continuous_state_vector().value())

    def xi_dot(self, xi: np.ndarray, e_v: np.ndarray, delta_tau: np.ndarray) -> np.ndarray:
        """The right-hand side ξ̇ for given ξ, e_v and Δτ (each (n,), or
        (K, n) for K members)."""
        f = -self._K_xi * xi + delta_tau
        if self._law == "anti_windup":
            return f
        rho = _sqrt(_dot(xi, xi))  # ‖ξ‖ per member, as np.linalg.norm computes it
        mu = self._mu
        if self._law == "paper_literal":
            if not _any(rho > mu):
                return f
            g = (abs(_dot(e_v, delta_tau)) + _dot(0.5 * delta_tau, delta_tau)) / _maximum(
                rho * rho, mu * mu)
            return _where(rho <= mu, f, f - g * xi)
        # "paper": the sliding motion on the sphere, see the class docstring;
        # f where ξ = 0.
        if not _any(rho > 0.0):
            return f
        at_zero = rho == 0.0
        xi_hat = xi / _where(at_zero, 1.0, rho)
        sigma = _smoothstep((rho - (1.0 - self._w) * mu) / (self._w * mu))
        outward = _maximum(_dot(xi_hat, f), 0.0)
        slide = f - (sigma * outward + self._lambda * _maximum(rho - mu, 0.0)) * xi_hat
        return _where(at_zero, f, slide)

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        shape = self._shape
        xi = context.get_continuous_state_vector().value().reshape(shape)
        xi_dot = self.xi_dot(xi, self._e_v.Eval(context).reshape(shape),
                             self._delta_tau.Eval(context).reshape(shape))
        derivatives.get_mutable_vector().SetFromVector(xi_dot.reshape(-1))
