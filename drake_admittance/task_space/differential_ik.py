"""The joint reference q_r, q̇_r, q̈_r that realises a Cartesian reference:
Drake's ``DoDifferentialInverseKinematics`` at a fixed period, or the QP's
optimum in closed form when no limit is active (see
:mod:`drake_admittance.task_space.admittance` for the chain)."""

import numpy as np
from pydrake.multibody.inverse_kinematics import (
    DifferentialInverseKinematicsParameters,
    DifferentialInverseKinematicsStatus,
    DoDifferentialInverseKinematics,
)
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import LeafSystem

from drake_admittance.task_space.admittance import (
    TaskSpaceAdmittanceConfig,
    _Kinematics,
    rotation_from_vector,
    rotation_vector,
)
from drake_admittance.task_space.wrench_estimate import (
    damped_pinv_transpose,
)


class DifferentialIKReference(LeafSystem):
    """The joint reference q_r, q̇_r, q̈_r that realises a Cartesian reference,
    by Drake's ``DoDifferentialInverseKinematics`` at a fixed period h.

    At each update t_k (period ``ik_period``; also at initialization, where
    q_r = q_d, v_r = q̇_d, a_r = q̈_d):

    1. q_k = q_{k−1} + (t_k − t_{k−1}) v_{k−1} (the step the IK commanded).
    2. The commanded task velocity, feed-forward plus feedback so that
       q_r follows x_r without drift::

           V = [ ẋ_r + k_p (x_r − φ(q_k)) ;  ω_t + k_R θ(R_t φ_R(q_k)ᵀ) ]

       with the orientation rows only for ``orientation`` "held" (target
       R_t = R_d, ω_t = ω_d: the orientation of φ(q_d), rigidly) and
       "compliant" (R_t = exp([θ]×) R_d, ω_t = ω_d + θ̇). "free" uses the 3
       position rows only, and the orientation follows the posture.
    3. v_k from the QP of ``DoDifferentialInverseKinematics`` with J = J(q_k)
       (world frame, the rows of V), the model's joint position limits
       (q_k + h v_k within them) and velocity limits. Its null-space cost
       draws v_k to K (q_nominal − q_k); with q_nominal = q_d + q̇_d/K that
       is q̇_d + K (q_d − q_k), so the redundant arm holds the posture q_d
       (and its rate) without drifting. If the QP fails, v_k = 0 (counted in
       the discrete state; see :meth:`num_failures`).

       With ``ik_solver: interior_closed_form`` the QP's optimum is first
       taken in closed form. Drake's program is: maximise α ∈ [0, 1] (cost
       −100 α) and minimise |P (v − v_c)|² with v_c = K (q_nominal − q_k)
       and the rows of P a basis of J's null space, subject to J v = α V
       and the position and velocity limits. The α term and the null-space
       term are decoupled (P v depends on the null-space part of v only,
       and J v on the rest), so without active limits the optimum is
       α = 1 and v = J⁺ V + (I − J⁺ J) v_c, J⁺ = Jᵀ(J Jᵀ)⁻¹, whatever basis
       P is (J⁺ is the undamped inverse of step 4 when λ = 0, else J Jᵀ
       is solved). When that v is strictly inside the position limits
       (q_k + h v) and the velocity limits, no constraint is active and it
       is the QP's optimum (OSQP, which polishes its solution, returns it
       to rounding); otherwise, or when J Jᵀ is singular, the QP is solved
       as with ``qp``. The count of updates that solved the QP is
       :meth:`num_qp_solves`.
    4. a_k = J⁺ (A − J̇(q_k, v_k) v_k) + (I − J⁺J) q̈_d, with A = [ẍ_r; ω̇_t],
       J⁺ damped as in the wrench estimate: the joint acceleration that
       realises the reference's acceleration, and the posture's acceleration
       in the null space. It is the analytic second-order IK of the
       feed-forward, not a difference of successive v_k (which would add a
       one-period delay and the step-to-step jitter of the QP); it leaves
       out the derivative of the feedback term and of the limits, so it is
       not exactly dv_r/dt while a limit binds.

    Between updates the outputs are a first-order hold: q_r(t) = q_k +
    (t − t_k) v_k (continuous, so the controller sees no steps), v_r = v_k,
    a_r = a_k. The outputs depend on the state and time only, never on the
    inputs (no algebraic loop).

    Ports (n joints): inputs ``reference`` [x_r, ẋ_r, ẍ_r] [9], for
    "compliant" [x_r, ẋ_r, ẍ_r, θ, θ̇, θ̈] [18] (TaskSpaceAdmittance's
    ``reference``), ``orientation`` [R_d (9, row-major), ω_d, ω̇_d] [15]
    (the end of DesiredPose's ``motion``), ``desired`` [q_d, q̇_d, q̈_d]
    [3n]; outputs ``q_r`` [n, rad], ``v_r`` [n, rad/s], ``a_r`` [n, rad/s²].
    Each update evaluates the three inputs once.

    Discrete state: ``[q_k, v_k, a_k, t_k]`` [3n + 1], the number of
    failed QPs [1] and the number of updates that solved the QP [1].
    """

    def __init__(self, plant: MultibodyPlant, frame_name: str, config: TaskSpaceAdmittanceConfig,
                 position_limits: tuple[np.ndarray, np.ndarray] | None = None):
        super().__init__()
        self._kin = _Kinematics(plant, frame_name)
        n = self._kin.n
        self._n = n
        self._config = config
        self._h = float(config.ik_period)
        self._mode = config.orientation
        self._rows = 3 if self._mode == "free" else 6
        if position_limits is None:
            position_limits = (plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits())
        self._params = DifferentialInverseKinematicsParameters(n, n)
        self._params.set_time_step(self._h)
        self._params.set_joint_position_limits(
            (np.asarray(position_limits[0], float), np.asarray(position_limits[1], float)))
        self._params.set_joint_velocity_limits(
            (plant.GetVelocityLowerLimits(), plant.GetVelocityUpperLimits()))
        self._params.set_joint_centering_gain(config.joint_centering_gain * np.eye(n))
        self._closed_form = config.ik_solver == "interior_closed_form"
        # [position; velocity] limits, as the closed form checks them.
        self._lower_limits = np.concatenate([np.asarray(position_limits[0], float),
                                             plant.GetVelocityLowerLimits()])
        self._upper_limits = np.concatenate([np.asarray(position_limits[1], float),
                                             plant.GetVelocityUpperLimits()])

        self._reference = self.DeclareVectorInputPort(
            "reference", 18 if self._mode == "compliant" else 9)
        self._orientation = self.DeclareVectorInputPort("orientation", 15)
        self._desired = self.DeclareVectorInputPort("desired", 3 * n)
        self._identity = np.eye(n)
        self._state_index = self.DeclareDiscreteState(3 * n + 1)
        self._failures_index = self.DeclareDiscreteState(1)
        self._qp_solves_index = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(self._h, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        xd = {self.xd_ticket()}
        self.DeclareVectorOutputPort("q_r", n, self._calc_q_r,
                                     prerequisites_of_calc=xd | {self.time_ticket()})
        self.DeclareVectorOutputPort(
            "v_r", n, lambda c, o: o.SetFromVector(self._state(c)[n:2 * n]),
            prerequisites_of_calc=xd)
        self.DeclareVectorOutputPort(
            "a_r", n, lambda c, o: o.SetFromVector(self._state(c)[2 * n:3 * n]),
            prerequisites_of_calc=xd)

    def _state(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state_index).CopyToVector()

    def _calc_q_r(self, context, output) -> None:
        s = self._state(context)
        n = self._n
        output.SetFromVector(s[:n] + (context.get_time() - s[-1]) * s[n:2 * n])

    def num_failures(self, context) -> int:
        """How many updates so far found no QP solution (and held v_k = 0)."""
        return int(context.get_discrete_state(self._failures_index).GetAtIndex(0))

    def num_qp_solves(self, context) -> int:
        """How many updates so far solved Drake's QP (every update with
        ``ik_solver: qp``; with ``interior_closed_form`` those whose
        closed-form optimum left a limit)."""
        return int(context.get_discrete_state(self._qp_solves_index).GetAtIndex(0))

    def _initialize(self, context, discrete_state) -> None:
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(
            np.concatenate([self._desired.Eval(context), [context.get_time()]]))
        discrete_state.get_mutable_vector(self._failures_index).SetAtIndex(0, 0.0)
        discrete_state.get_mutable_vector(self._qp_solves_index).SetAtIndex(0, 0.0)

    def interior_velocity(self, q: np.ndarray, V: np.ndarray, J: np.ndarray,
                          nominal: np.ndarray, J_pinv: np.ndarray | None = None
                          ) -> np.ndarray | None:
        """The QP's optimum J⁺ V + (I − J⁺ J) K (q_nominal − q) when it lies
        strictly inside the position and velocity limits, else None (see
        ``ik_solver`` in the class docstring). ``J_pinv``: J⁺ when the caller
        has it (the undamped inverse of :meth:`step`), else J⁺ = Jᵀ(J Jᵀ)⁻¹."""
        v_c = self._config.joint_centering_gain * (nominal - q)
        if J_pinv is not None:
            v = v_c + J_pinv @ (V - J @ v_c)
        else:
            try:
                v = v_c + J.T @ np.linalg.solve(J @ J.T, V - J @ v_c)
            except np.linalg.LinAlgError:  # J Jᵀ singular: J has no full row rank
                return None
        # [q_k + h v, v] against the position limits, then the velocity limits.
        x = np.concatenate((q + self._h * v, v))
        if ((self._lower_limits < x) & (x < self._upper_limits)).all():
            return v
        return None

    def _targets(self, reference: np.ndarray, orientation: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(R_t, ω_t, ω̇_t) of the orientation rows, from the ``reference``
        and ``orientation`` input values."""
        R_d = orientation[:9].reshape(3, 3)
        w_d, wdot_d = orientation[9:12], orientation[12:15]
        if self._mode == "compliant":
            theta = reference[9:12]
            return (rotation_from_vector(theta) @ R_d, w_d + reference[12:15],
                    wdot_d + reference[15:18])
        return R_d, w_d, wdot_d

    def step(self, q: np.ndarray, v_prev: np.ndarray, reference: np.ndarray,
             orientation: np.ndarray, desired: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, bool, bool]:
        """(v_k, a_k, solved, by_qp) at q_k = ``q`` for the values of the
        ``reference``, ``orientation`` and ``desired`` inputs; ``by_qp``
        tells whether v_k came from Drake's QP."""
        cfg = self._config
        kin = self._kin
        n = self._n
        kin.set(q)
        p, R = kin.pose()
        J = kin.jacobian()[: self._rows]
        V = reference[3:6] + cfg.ik_position_gain * (reference[:3] - p)
        A = reference[6:9]
        if self._rows == 6:
            R_t, w_t, wdot_t = self._targets(reference, orientation)
            V = np.concatenate([V, w_t + cfg.ik_orientation_gain * rotation_vector(R_t @ R.T)])
            A = np.concatenate([A, wdot_t])
        K = cfg.joint_centering_gain
        q_d, v_d, a_d = desired[:n], desired[n:2 * n], desired[2 * n:]
        nominal = q_d + (v_d / K if K > 0 else 0.0)
        # The damped inverse of a_k (step 4); undamped (λ = 0) it is J⁺, which
        # the closed form of v_k uses too.
        W, _, lam2 = damped_pinv_transpose(J, cfg.damping_threshold, cfg.max_damping)
        J_pinv = W.T
        v = None
        if self._closed_form:
            v = self.interior_velocity(q, V, J, nominal, J_pinv if lam2 == 0 else None)
        by_qp = v is None
        solved = True
        if by_qp:
            self._params.set_nominal_joint_position(nominal)
            result = DoDifferentialInverseKinematics(q, v_prev, V, J, self._params)
            solved = (result.status != DifferentialInverseKinematicsStatus.kNoSolutionFound
                      and result.joint_velocities is not None)
            v = (np.asarray(result.joint_velocities, dtype=float).reshape(-1) if solved
                 else np.zeros(n))
        kin.set_velocities(v)  # q_k is set: its position kinematics stay cached
        bias = kin.bias()[: self._rows]
        a = J_pinv @ (A - bias) + (self._identity - J_pinv @ J) @ a_d
        return v, a, solved, by_qp

    def _update(self, context, discrete_state) -> None:
        n = self._n
        s = self._state(context)
        t = context.get_time()
        q = s[:n] + (t - s[-1]) * s[n:2 * n]
        v, a, solved, by_qp = self.step(
            q, s[n:2 * n], self._reference.Eval(context), self._orientation.Eval(context),
            self._desired.Eval(context))
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(
            np.concatenate([q, v, a, [t]]))
        if not solved:
            failures = discrete_state.get_mutable_vector(self._failures_index)
            failures.SetAtIndex(0, failures.GetAtIndex(0) + 1.0)
        if by_qp:
            solves = discrete_state.get_mutable_vector(self._qp_solves_index)
            solves.SetAtIndex(0, solves.GetAtIndex(0) + 1.0)
