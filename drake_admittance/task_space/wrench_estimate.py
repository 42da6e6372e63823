"""End-effector wrench estimated from the observer's joint torque (eq. 6
inverted with a damped pseudo-inverse)."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import LeafSystem, ValueProducer

WRENCH_KINDS = ("translational", "full")
# Drake's spatial rows [ω; v] reordered to this package's [v; ω].
_TRANSLATION_FIRST = [3, 4, 5, 0, 1, 2]


def task_jacobian(plant: MultibodyPlant, context, frame, rows: str) -> np.ndarray:
    """The Jacobian of the origin of ``frame`` in world, with respect to v.

    ``rows`` "translational": J_v [3×n] (m/rad), ẋ = J_v q̇;
    "full": [J_v; J_ω] [6×n], translational rows first, then angular
    (rad/rad) — the order of every task-space vector in this package,
    the reverse of Drake's [ω; v] spatial-vector order.
    """
    world = plant.world_frame()
    if rows == "translational":
        return plant.CalcJacobianTranslationalVelocity(
            context, JacobianWrtVariable.kV, frame, np.zeros(3), world, world)
    J = plant.CalcJacobianSpatialVelocity(
        context, JacobianWrtVariable.kV, frame, np.zeros(3), world, world)
    return J[_TRANSLATION_FIRST]


def damping_schedule(sigma_min: float, threshold: float, max_damping: float) -> float:
    """λ² of the damped least squares (Nakamura & Hanafusa 1986, Maciejewski &
    Klein 1988)::

        λ² = 0                                  if σ_min ≥ ε
        λ² = (1 − (σ_min/ε)²) λ_max²            otherwise

    so the inverse is exact away from singularities and the damping grows
    smoothly to λ_max² as σ_min → 0. ε = ``threshold``, λ_max = ``max_damping``
    (both in the units of J's singular values).
    """
    if sigma_min >= threshold:
        return 0.0
    return (1.0 - (sigma_min / threshold) ** 2) * max_damping**2


def damped_pinv_transpose(J: np.ndarray, threshold: float, max_damping: float
                          ) -> tuple[np.ndarray, float, float]:
    """W = (J Jᵀ + λ²I)⁻¹ J, the damped least-squares inverse of Jᵀ (and
    Wᵀ the damped pseudo-inverse of J), with λ² from :func:`damping_schedule`.

    Returns (W, σ_min, λ²). Through the SVD J = U Σ Vᵀ:
    W = U diag(σ_i / (σ_i² + λ²)) Vᵀ.
    """
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    sigma_min = float(s[-1])
    lam2 = damping_schedule(sigma_min, threshold, max_damping)
    gains = s / (s * s + lam2) if lam2 > 0 else 1.0 / s
    return (U * gains) @ Vt, sigma_min, lam2


def damped_pinv_transpose_apply(J: np.ndarray, tau: np.ndarray, threshold: float,
                                max_damping: float) -> tuple[np.ndarray, float, float]:
    """f = (J Jᵀ + λ²I)⁻¹ J τ, the damped least-squares solution of Jᵀ f = τ.

    Returns (f, σ_min, λ²) (see :func:`damped_pinv_transpose`). With λ = 0
    and τ = Jᵀ f₀ it returns f₀ exactly (J has full row rank).
    """
    W, sigma_min, lam2 = damped_pinv_transpose(J, threshold, max_damping)
    return W @ tau, sigma_min, lam2


class WrenchEstimator(LeafSystem):
    """f̂ = (Jᵀ)⁺ τ̂_ext at the robot's end frame, from the observer's estimate.

    Eq. (6) of the paper, τ_ext = Jᵀ(q) f, inverted. J is 3×n or 6×n and n = 7
    for the Baxter, so Jᵀ has more rows than columns and no inverse:
    the estimate is the damped least-squares solution of Jᵀ f = τ̂_ext,

        f̂ = (J Jᵀ + λ² I)⁻¹ J τ̂_ext,

    with λ² from :func:`damping_schedule` (zero away from singularities, so
    f̂ = (J Jᵀ)⁻¹ J τ̂_ext there). The part of τ̂_ext outside the range of Jᵀ
    (a torque no wrench at the end frame can make, e.g. a push on the
    elbow) is discarded.

    Sign convention: τ̂_ext is the environment's generalized force on the
    robot, so f̂ is the force (and moment) the environment applies to the
    robot at the end frame's origin, expressed in world.

    ``wrench`` "translational": J = J_v (3×n), f̂ = force [3, N]; it
    attributes all of τ̂_ext to a pure force at the end frame's origin.
    "full": J = [J_v; J_ω] (6×n), f̂ = [force (3, N); moment (3, N·m)] (the
    package's translational-first order); it separates a moment from the
    force, at the price of a worse-conditioned J (its σ_min mixes m/rad and
    rad/rad).

    J is evaluated on the nominal model at the measured q (the model's own
    context, reused: a scratch cache), once per context (a cache entry).

    Ports (n joints): inputs ``x`` [2n] (q [rad], q̇ [rad/s]), ``tau_ext_hat``
    [n, N·m]; outputs ``f_hat`` [3 or 6] and ``sigma_min`` [1] (smallest
    singular value of J at q, m/rad for "translational"). No state.

    With ``sample_period`` h > 0 (the sampled-data loop) the damped
    pseudo-inverse is computed at the samples q_k = q(t_k) and held, as the
    robot's 1 kHz loop would: f̂ = W_k τ̂_ext with
    W_k = (J Jᵀ + λ² I)⁻¹ J at q_k (discrete state [W_k, σ_min(q_k)], set
    at initialization too). τ̂_ext is read live, so f̂ follows the
    observer's estimate without a further delay; since that estimate is
    held as well, f̂ is constant between samples and costs nothing in the
    derivative evaluations.
    """

    def __init__(self, plant: MultibodyPlant, frame_name: str, wrench: str = "translational",
                 damping_threshold: float = 0.05, max_damping: float = 0.05,
                 sample_period: float = 0.0):
        super().__init__()
        self._plant = plant
        self._context = plant.CreateDefaultContext()
        self._frame = plant.GetFrameByName(frame_name)
        self._wrench = wrench
        self._threshold = float(damping_threshold)
        self._max_damping = float(max_damping)
        n = plant.num_positions()
        self._n = n
        self._k = 3 if wrench == "translational" else 6
        self._x = self.DeclareVectorInputPort("x", 2 * n)
        self._tau = self.DeclareVectorInputPort("tau_ext_hat", n)
        x_ticket = self.input_port_ticket(self._x.get_index())
        tau_ticket = self.input_port_ticket(self._tau.get_index())
        self._sample_period = float(sample_period)
        if self._sample_period > 0:
            self._held = self.DeclareDiscreteState(self._k * n + 1)
            self.DeclarePeriodicDiscreteUpdateEvent(self._sample_period, 0.0, self._sample)
            self.DeclareInitializationDiscreteUpdateEvent(self._sample)
            held = {self.discrete_state_ticket(self._held)}
            self.DeclareVectorOutputPort(
                "f_hat", self._k,
                lambda c, o: o.SetFromVector(self._held_inverse(c) @ self._tau.Eval(c)),
                prerequisites_of_calc=held | {tau_ticket})
            self.DeclareVectorOutputPort(
                "sigma_min", 1,
                lambda c, o: o.SetFromVector(c.get_discrete_state(self._held).value()[-1:]),
                prerequisites_of_calc=held)
            return
        self._cache = self.DeclareCacheEntry(
            description="damped least-squares wrench",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(object()),
                calc=lambda context, value: value.set_value(self._compute(context)),
            ),
            prerequisites_of_calc={x_ticket, tau_ticket},
        )
        self.DeclareVectorOutputPort(
            "f_hat", self._k, lambda c, o: o.SetFromVector(self._cache.Eval(c)[0]),
            prerequisites_of_calc={x_ticket, tau_ticket})
        self.DeclareVectorOutputPort(
            "sigma_min", 1, self._calc_sigma, prerequisites_of_calc={x_ticket})

    @property
    def wrench(self) -> str:
        return self._wrench

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """J(q) [3×n or 6×n] of the estimate (see :func:`task_jacobian`)."""
        self._plant.SetPositions(self._context, np.asarray(q, dtype=float))
        return task_jacobian(self._plant, self._context, self._frame, self._wrench)

    def estimate(self, q: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, float, float]:
        """(f̂, σ_min, λ²) at configuration q for joint torque τ."""
        return damped_pinv_transpose_apply(
            self.jacobian(q), np.asarray(tau, dtype=float), self._threshold, self._max_damping)

    def _sample(self, context, discrete_state) -> None:
        W, sigma_min, _ = damped_pinv_transpose(
            self.jacobian(self._x.Eval(context)[: self._n]), self._threshold, self._max_damping)
        discrete_state.get_mutable_vector(self._held).SetFromVector(
            np.concatenate([W.ravel(), [sigma_min]]))

    def _held_inverse(self, context) -> np.ndarray:
        return context.get_discrete_state(self._held).value()[:-1].reshape(self._k, self._n)

    def _compute(self, context):
        x = self._x.Eval(context)
        return self.estimate(x[: self._n], self._tau.Eval(context))

    def _calc_sigma(self, context, output) -> None:
        x = self._x.Eval(context)
        s = np.linalg.svd(self.jacobian(x[: self._n]), compute_uv=False)
        output.SetFromVector([s[-1]])
