"""The nominal model's terms for every member of an ensemble from one call.

The members' nominal robots are the model instances ``member{k}::…`` of
one plant (``ensemble.plant.make_ensemble_nominal_plant``), so its mass matrix is
block-diagonal and its bias, gravity and inverse-dynamics terms are the
members' terms side by side. Each method here is the batched form of the
:class:`plant.nominal_model.NominalModel` method of the same name, with
arrays of shape (K, n) (K members, n joints) and (K, n, n) for mass
matrices: the same signatures, so that the momentum observer takes either.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex, MultibodyForces

from drake_admittance.plant.robot_plant import RobotSpec

# The central difference's step along q̇ [rad], as NominalModel.observer_terms.
_EPS = 1.0e-5


class EnsembleNominalModel:
    """D(q), Cᵀ(q, q̇) q̇, G(q), B and the sample terms of K nominal models
    in one plant. Like NominalModel, it holds one scratch context, so it
    must not be shared between simulations that run concurrently."""

    def __init__(self, plant: MultibodyPlant, spec: RobotSpec, num_members: int):
        n, K = spec.num_joints, num_members
        if plant.num_positions() != K * n or plant.num_velocities() != K * n:
            raise ValueError(f"ensemble nominal plant: expected {K * n} positions and "
                             f"velocities, got {plant.num_positions()}")
        self.plant, self.spec, self.n, self.num_members = plant, spec, n, K
        instances = member_instances(plant, K)
        # B per member (K, n), from each member's own model file.
        self.damping = np.array([[plant.GetJointByName(name, instance).default_damping()
                                  for name in spec.joint_names] for instance in instances])
        self._context = plant.CreateDefaultContext()
        self._forces = MultibodyForces(plant)
        self._zero_acceleration = np.zeros(K * n)
        self._members = np.arange(K)

    def blocks(self, M: np.ndarray) -> np.ndarray:
        """The members' diagonal blocks (K, n, n) of a block-diagonal
        (K n, K n) matrix."""
        K, n, k = self.num_members, self.n, self._members
        return M.reshape(K, n, K, n)[k, :, k, :]

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """D(q_k) per member (K, n, n) for positions q (K, n)."""
        self.plant.SetPositions(self._context, q.reshape(-1))
        return self.blocks(self.plant.CalcMassMatrix(self._context))

    def momentum(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """p = D(q_k) q̇_k per member (K, n)."""
        return _times(self.mass_matrix(q), v)

    def observer_terms(self, q: np.ndarray, v: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p = D q̇, Cᵀ q̇, G) per member (K, n), as
        NominalModel.observer_terms: Ḋ q̇ by a central difference of two mass
        matrices over ±ε along each member's own q̇/‖q̇‖ (all members in
        the same two calls), Cᵀ q̇ = 0 for a member at rest."""
        plant, context = self.plant, self._context
        plant.SetPositionsAndVelocities(context, np.concatenate([q.reshape(-1), v.reshape(-1)]))
        D = self.blocks(plant.CalcMassMatrix(context))
        p = _times(D, v)
        G = -plant.CalcGravityGeneralizedForces(context).reshape(q.shape)
        speed = np.sqrt(np.einsum("ki,ki->k", v, v))
        moving = speed > 0.0
        if not moving.any():
            return p, np.zeros_like(q), G
        C_v = plant.CalcBiasTerm(context).reshape(q.shape)
        scale = np.divide(_EPS, speed, out=np.zeros_like(speed), where=moving)
        step = scale[:, None] * v
        plant.SetPositions(context, (q + step).reshape(-1))
        D_plus = self.blocks(plant.CalcMassMatrix(context))
        plant.SetPositions(context, (q - step).reshape(-1))
        D_minus = self.blocks(plant.CalcMassMatrix(context))
        D_dot_v = _times(D_plus - D_minus, v) * (speed / (2.0 * _EPS))[:, None]
        coriolis_t = np.where(moving[:, None], D_dot_v - C_v, 0.0)
        return p, coriolis_t, G

    def sample_terms(self, q: np.ndarray, v: np.ndarray, D_previous: np.ndarray, dt: float
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p, Cᵀ q̇ − G − B q̇, D) per member, as NominalModel.sample_terms:
        one mass matrix and one inverse dynamics at zero acceleration (with
        the force elements applied) for all members."""
        plant, context, forces = self.plant, self._context, self._forces
        plant.SetPositionsAndVelocities(context, np.concatenate([q.reshape(-1), v.reshape(-1)]))
        D = self.blocks(plant.CalcMassMatrix(context))
        plant.CalcForceElementsContribution(context, forces)
        bias = plant.CalcInverseDynamics(context, self._zero_acceleration, forces)
        p = _times(D, v)
        g = np.subtract(p, _times(D_previous, v))
        g /= dt
        g -= bias.reshape(q.shape)
        return p, g, D


def _times(D: np.ndarray, v: np.ndarray) -> np.ndarray:
    """D_k v_k per member: (K, n, n) times (K, n)."""
    return np.matmul(D, v[:, :, None])[:, :, 0]


def member_instances(plant: MultibodyPlant, num_members: int) -> list[ModelInstanceIndex]:
    """The model instances ``member{k}::…`` of a plant, k = 0 … K − 1."""
    by_member = {}
    for i in range(plant.num_model_instances()):
        name = plant.GetModelInstanceName(ModelInstanceIndex(i))
        head, _, _ = name.partition("::")
        if head.startswith("member") and head[6:].isdigit():
            by_member[int(head[6:])] = ModelInstanceIndex(i)
    if sorted(by_member) != list(range(num_members)):
        raise ValueError(f"ensemble plant: expected the model instances of members "
                         f"0 … {num_members - 1}, found {sorted(by_member)}")
    return [by_member[k] for k in range(num_members)]
