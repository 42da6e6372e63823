"""The nominal rigid-body model that the observer, the gravity compensation and
the model-based baselines evaluate, in the paper's notation.

    D(q) q̈ + C(q, q̇) q̇ + G(q) + B q̇ = τ_a + τ_ext                      (7)

Drake writes the same dynamics as M(q) v̇ + C(q, v) v = τ_g(q) + τ_app, so
D = M, ``C q̇`` is Drake's bias term and G = −τ_g. B is the diagonal joint
damping of the nominal model file.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.autodiffutils import ExtractGradient, InitializeAutoDiff
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import MultibodyForces

from drake_admittance.plant.robot_plant import RobotSpec, joint_damping


class NominalModel:
    """D(q), C(q, q̇) q̇, Cᵀ(q, q̇) q̇, G(q) and B of a finalized nominal plant.

    The plant's context is created once and reused: it is a scratch cache,
    not state, so a NominalModel must not be shared between simulations that
    run concurrently in threads.
    """

    def __init__(self, plant: MultibodyPlant, spec: RobotSpec):
        if plant.num_positions() != spec.num_joints or plant.num_velocities() != spec.num_joints:
            raise ValueError(
                f"nominal plant: expected {spec.num_joints} positions and velocities, got "
                f"{plant.num_positions()} and {plant.num_velocities()}"
            )
        self.plant = plant
        self.spec = spec
        self.n = spec.num_joints
        self.damping = joint_damping(plant, spec)
        self._context = plant.CreateDefaultContext()
        self._forces = MultibodyForces(plant)
        self._zero_acceleration = np.zeros(self.n)
        self._plant_ad = plant.ToAutoDiffXd()
        self._context_ad = self._plant_ad.CreateDefaultContext()

    def _set(self, q: np.ndarray, v: np.ndarray | None = None) -> None:
        self.plant.SetPositions(self._context, q)
        if v is not None:
            self.plant.SetVelocities(self._context, v)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """D(q) [kg·m², n×n]."""
        self._set(q)
        return self.plant.CalcMassMatrix(self._context)

    def momentum(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """p = D(q) q̇ [N·m·s]."""
        return self.mass_matrix(q) @ v

    def coriolis(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """C(q, q̇) q̇ [N·m]: Drake's bias term with gravity excluded."""
        self._set(q, v)
        return self.plant.CalcBiasTerm(self._context)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """G(q) = −τ_g(q) [N·m], the torque that holds the arm still."""
        self._set(q)
        return -self.plant.CalcGravityGeneralizedForces(self._context)

    def coriolis_transpose(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Cᵀ(q, q̇) q̇ [N·m], which equals ∂/∂q (½ q̇ᵀ D(q) q̇).

        Uses Cᵀ q̇ = Ḋ q̇ − C q̇ (from Ḋ = C + Cᵀ). Ḋ q̇ is the derivative of
        D(q) q̇ along q̇ at fixed q̇, taken by a central difference of two mass
        matrices over ±ε = 1e-5 rad along q̇/‖q̇‖; its error (truncation
        ~ε², round-off ~1e-16/ε) is about 1e-9 N·m at a few rad/s, and it costs two mass
        matrices instead of an automatic-differentiation pass that is about
        twenty times slower (see :meth:`kinetic_energy_gradient`, the exact
        check used in the tests).
        """
        return self.observer_terms(q, v)[1]

    def observer_terms(self, q: np.ndarray, v: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p = D(q) q̇, Cᵀ(q, q̇) q̇, G(q)) at one state, with one setting of
        the plant context (see :meth:`coriolis_transpose` for Cᵀ q̇)."""
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        plant, context = self.plant, self._context
        plant.SetPositionsAndVelocities(context, np.concatenate([q, v]))
        p = plant.CalcMassMatrix(context) @ v
        G = -plant.CalcGravityGeneralizedForces(context)
        speed = math.sqrt(v @ v)  # ‖q̇‖, as np.linalg.norm computes it
        if speed == 0.0:
            return p, np.zeros(self.n), G
        C_v = plant.CalcBiasTerm(context)
        eps = 1.0e-5
        step = (eps / speed) * v
        plant.SetPositions(context, q + step)
        D_plus = plant.CalcMassMatrix(context)
        plant.SetPositions(context, q - step)
        D_minus = plant.CalcMassMatrix(context)
        D_dot_v = ((D_plus - D_minus) @ v) * (speed / (2.0 * eps))
        return p, D_dot_v - C_v, G

    def sample_terms(self, q: np.ndarray, v: np.ndarray, D_previous: np.ndarray, dt: float
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p, Cᵀ q̇ − G − B q̇, D(q)) at one state (q, q̇) of a sampled
        trajectory, with Ḋ ≈ (D(q) − D_previous)/dt, the backward difference
        of the mass matrices of two successive samples dt apart, instead of
        the two extra mass matrices of :meth:`observer_terms`: one mass
        matrix per sample. Its error, (dt/2) D̈ q̇ to first order, is of the
        order of the sampled observer's own: holding the model terms over a
        period (see ``MomentumObserver``).

        The rest is one inverse dynamics: Drake's at zero acceleration, with
        the plant's force elements as applied forces, is
        C q̇ − τ_g − τ_damping = C q̇ + G + B q̇ for a model whose only
        force elements are gravity and the joint damping, as the shipped
        robots' are (another force element, such as a joint spring, would
        enter the observer's model terms here, and not in
        :meth:`observer_terms`), so::

            Cᵀ q̇ − G − B q̇ = Ḋ q̇ − (C q̇ + G + B q̇),
            Ḋ q̇ ≈ (D(q) q̇ − D_previous q̇) / dt.
        """
        plant, context, forces = self.plant, self._context, self._forces
        plant.SetPositionsAndVelocities(context, np.concatenate([q, v]))
        D = plant.CalcMassMatrix(context)
        plant.CalcForceElementsContribution(context, forces)
        bias = plant.CalcInverseDynamics(context, self._zero_acceleration, forces)
        p = D @ v
        g = np.subtract(p, D_previous @ v)
        g /= dt
        g -= bias
        return p, g, D

    def kinetic_energy_gradient(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """∂/∂q (½ q̇ᵀ D(q) q̇), by automatic differentiation in all n
        directions. Slower than :meth:`coriolis_transpose`; kept as the
        independent check of it."""
        q_ad = InitializeAutoDiff(np.asarray(q, dtype=float)).reshape(-1)
        self._plant_ad.SetPositions(self._context_ad, q_ad)
        M_ad = self._plant_ad.CalcMassMatrix(self._context_ad)
        energy = 0.5 * (v @ M_ad @ v)
        return ExtractGradient(np.array([energy])).reshape(-1)

    def mass_matrix_gradient(self, q: np.ndarray) -> np.ndarray:
        """∂D/∂q_k as an array [k, i, j], by automatic differentiation."""
        q_ad = InitializeAutoDiff(np.asarray(q, dtype=float)).reshape(-1)
        self._plant_ad.SetPositions(self._context_ad, q_ad)
        M_ad = self._plant_ad.CalcMassMatrix(self._context_ad)
        n = self.n
        grad = ExtractGradient(M_ad.reshape(-1)).reshape(n, n, n)  # [i, j, k]
        return np.transpose(grad, (2, 0, 1))

    def coriolis_matrix_times(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """C(q, q̇) a with the Christoffel-symbol C, for which Ḋ − 2C is
        skew-symmetric::

            C_ij = Σ_k Γ_ijk q̇_k,  Γ_ijk = ½(∂D_ij/∂q_k + ∂D_ik/∂q_j − ∂D_jk/∂q_i)
        """
        dD = self.mass_matrix_gradient(q)  # [k, i, j]
        term1 = np.einsum("kij,k,j->i", dD, v, a)
        term2 = np.einsum("jik,k,j->i", dD, v, a)
        term3 = np.einsum("ijk,k,j->i", dD, v, a)
        return 0.5 * (term1 + term2 - term3)

