"""Task-space (Cartesian) admittance, eqs. (2)–(10), mapped back to joint
space by differential inverse kinematics.

The paper writes the admittance model at the end effector,

    M_d(ẍ_r − ẍ_d) + C_d(ẋ_r − ẋ_d) + K_d(x_r − x_d) = f            (8)

and maps it to joint space through x = φ(q), ẋ = J q̇ (eqs. 2–5, 9–10).
Eq. (10) needs J⁻ᵀ, which a 7-joint arm (J is 6×7 or 3×7) does not have.
This module builds the form that works on a redundant arm, as one Drake
Diagram with the port contract of the joint-space admittance slot::

    x, τ̂_ext ─▶ WrenchEstimator ─f̂──────────────┐
    q_d, q̇_d, q̈_d ─▶ DesiredPose ─x_d, ẋ_d, ẍ_d─▶ TaskSpaceAdmittance
                        │                          │ x_r, ẋ_r, ẍ_r
                        └─R_d, ω_d, ω̇_d───────────▶ DifferentialIKReference
    q_d, q̇_d, q̈_d ────────────────────────────────▶    ─▶ q_r, v_r, a_r

- :class:`~drake_admittance.task_space.wrench_estimate.WrenchEstimator`:
  f̂ = (Jᵀ)⁺ τ̂_ext (damped least squares).
- :class:`DesiredPose`: x_d = φ(q_d), ẋ_d = J q̇_d, ẍ_d = J q̈_d + J̇ q̇_d
  (eqs. 2, 4, 5), or a Cartesian trajectory x_d(t)
  (``position_trajectory``), and the desired orientation R_d with ω_d, ω̇_d.
- :class:`TaskSpaceAdmittance`: eq. (8) on e = x_r − x_d (per axis, world
  frame), right-hand side +f̂ (the package's sign convention: the reference
  yields in the direction the environment pushes; steady state
  e = K_d⁻¹ f̂).
- :class:`DifferentialIKReference`: q_r from Drake's
  ``DoDifferentialInverseKinematics`` at a fixed period, with the joint
  limits of the model; the null space holds the posture q_d.

Task-space vectors are ordered translation first ([x, y, z] in m, then
rotation in rad), all expressed in world, at the origin of the robot's end
frame (``left_gripper`` on the Baxter).
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    Demultiplexer,
    LinearSystem,
    Multiplexer,
)

from drake_admittance.common.validation import (
    choices,
    per_joint,
    require_nonnegative,
    require_positive,
)
from drake_admittance.systems.admittance import sampled_state_space, state_space
from drake_admittance.systems.trajectory import SinusoidTrajectory, TrajectoryConfig
from drake_admittance.task_space.wrench_estimate import (
    WRENCH_KINDS,
    task_jacobian,
)

ORIENTATION_MODES = ("held", "free", "compliant")
IK_SOLVERS = ("qp", "interior_closed_form")


@choices(wrench=WRENCH_KINDS, orientation=ORIENTATION_MODES, ik_solver=IK_SOLVERS)
@dataclass
class TaskSpaceAdmittanceConfig:
    """The Cartesian admittance model at the end frame and its mapping to
    joint space (see the module docstring).

    Written ``admittance: !TaskSpaceAdmittanceConfig {...}`` in a scenario.
    """

    # Desired mass, damping and stiffness per world axis x, y, z (1 or 3
    # entries): [kg], [N·s/m], [N/m].
    M_d: list[float] = field(default_factory=lambda: [1.0])
    # Desired damping per world axis [N·s/m].
    C_d: list[float] = field(default_factory=lambda: [20.0])
    # Desired stiffness per world axis [N/m].
    K_d: list[float] = field(default_factory=lambda: [100.0])
    # Wrench estimate: "translational" (f̂ a 3-D force, J = J_v) or "full"
    # (f̂ = [force; moment], J = [J_v; J_ω]).
    wrench: str = "translational"
    # Orientation of the end frame: "held" (the IK tracks the orientation of
    # φ(q_d), rigidly), "free" (only the position is constrained; the
    # orientation follows the null-space posture), "compliant" (a rotational
    # admittance on the rotation-vector error; needs wrench "full").
    orientation: str = "held"
    # Rotational admittance per world axis, used by "compliant": [kg·m²],
    # [N·m·s/rad], [N·m/rad].
    M_d_rot: list[float] = field(default_factory=lambda: [0.05])
    # Rotational damping per world axis [N·m·s/rad].
    C_d_rot: list[float] = field(default_factory=lambda: [1.0])
    # Rotational stiffness per world axis [N·m/rad].
    K_d_rot: list[float] = field(default_factory=lambda: [5.0])
    # Damped least squares of the wrench estimate and of a_r: damping grows
    # as σ_min(J) falls below damping_threshold [m/rad], up to max_damping.
    damping_threshold: float = 0.05
    # Largest damping λ_max of the damped least squares.
    max_damping: float = 0.05
    # Period of the differential-IK update [s].
    ik_period: float = 0.001
    # Cartesian feedback of the IK: V = ẋ_r + k_p (x_r − φ(q_r)) [1/s], and
    # the same on the rotation-vector error of the orientation [1/s].
    ik_position_gain: float = 100.0
    # Feedback gain on the orientation's rotation-vector error [1/s]. Each IK
    # gain times ik_period must be < 1.
    ik_orientation_gain: float = 100.0
    # Null-space posture gain K [1/s]: the null-space velocity is drawn to
    # q̇_d + K (q_d − q_r).
    joint_centering_gain: float = 10.0
    # How each IK update finds v_k: "qp", Drake's DoDifferentialInverseKinematics
    # QP at every update; "interior_closed_form", that QP's optimum in closed
    # form when it lies inside every limit (no constraint active), the QP
    # otherwise (DifferentialIKReference). The study preset selects the second.
    ik_solver: str = "qp"
    # A Cartesian trajectory for the end frame's position x_d(t) [m, world]:
    # offset + Σ amplitude·sin(frequency·t + phase) per axis x, y, z (1 or 3
    # entries each). None: x_d = φ(q_d). The orientation and the null-space
    # posture still come from q_d; start it at φ(q_d(0)) to avoid a jump.
    position_trajectory: TrajectoryConfig | None = None
    # Dead band on the wrench estimate f̂ before eq. (8), per wrench axis
    # (1, or 3 with wrench translational, 6 with full) [N, then N·m]: the
    # model is fed sign(f̂) max(|f̂| − d, 0) (systems.dead_band). 0: none.
    dead_band: list[float] = field(default_factory=lambda: [0.0])

    # The position trajectory is per world axis, not per joint.
    SIZES = {"position_trajectory": 3}

    def check(self, n: int, where: str) -> None:
        if self.orientation == "compliant" and self.wrench != "full":
            raise ValueError(
                f"{where}.orientation: 'compliant' needs wrench: full (a moment estimate)")
        for name in ("M_d", "C_d", "K_d", "M_d_rot", "C_d_rot", "K_d_rot"):
            require_positive(per_joint(getattr(self, name), 3, f"{where}.{name}"),
                             f"{where}.{name}")
        for name in ("damping_threshold", "ik_period", "ik_position_gain",
                     "ik_orientation_gain"):
            value = getattr(self, name)
            if not value > 0:
                raise ValueError(f"{where}.{name}: must be > 0, got {value}")
        axes = 3 if self.wrench == "translational" else 6
        require_nonnegative(per_joint(self.dead_band, axes, f"{where}.dead_band"),
                            f"{where}.dead_band")
        for name in ("max_damping", "joint_centering_gain"):
            value = getattr(self, name)
            if not value >= 0:
                raise ValueError(f"{where}.{name}: must be >= 0, got {value}")
        if self.ik_position_gain * self.ik_period >= 1.0:
            raise ValueError(
                f"{where}.ik_position_gain: k_p·ik_period must be < 1 for a stable "
                f"sampled feedback, got {self.ik_position_gain * self.ik_period:g}")
        if self.ik_orientation_gain * self.ik_period >= 1.0:
            raise ValueError(
                f"{where}.ik_orientation_gain: k·ik_period must be < 1 for a stable "
                f"sampled feedback, got {self.ik_orientation_gain * self.ik_period:g}")


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """The rotation vector θ (axis·angle, rad) of a rotation matrix, so that
    R = exp([θ]×)."""
    aa = RotationMatrix(np.asarray(R, dtype=float)).ToAngleAxis()
    return aa.angle() * aa.axis()


def rotation_from_vector(theta: np.ndarray) -> np.ndarray:
    """exp([θ]×) by Rodrigues' formula."""
    theta = np.asarray(theta, dtype=float)
    angle = float(np.linalg.norm(theta))
    if angle < 1e-12:
        return np.eye(3)
    k = theta / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * (K @ K)


class _Kinematics:
    """Forward kinematics, Jacobian and bias acceleration of one frame of a
    nominal plant, on a private scratch context."""

    def __init__(self, plant: MultibodyPlant, frame_name: str):
        self.plant = plant
        self.context = plant.CreateDefaultContext()
        self.frame = plant.GetFrameByName(frame_name)
        self.n = plant.num_positions()

    def set(self, q, v=None) -> None:
        self.plant.SetPositions(self.context, np.asarray(q, dtype=float))
        if v is not None:
            self.set_velocities(v)

    def set_velocities(self, v) -> None:
        self.plant.SetVelocities(self.context, np.asarray(v, dtype=float))

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        X = self.frame.CalcPoseInWorld(self.context)
        return X.translation().copy(), X.rotation().matrix().copy()

    def jacobian(self) -> np.ndarray:
        """[J_v; J_ω] [6×n]."""
        return task_jacobian(self.plant, self.context, self.frame, "full")

    def bias(self) -> np.ndarray:
        """J̇ v = [a_bias (3); α_bias (3)] at the set (q, v) [m/s², rad/s²]."""
        world = self.plant.world_frame()
        A = self.plant.CalcBiasSpatialAcceleration(
            self.context, JacobianWrtVariable.kV, self.frame, np.zeros(3), world, world)
        return np.concatenate([A.translational(), A.rotational()])


def _slices(layout) -> dict[str, slice]:
    out, start = {}, 0
    for name, size in layout:
        out[name] = slice(start, start + size)
        start += size
    return out


# DesiredPose's ``motion`` output: the desired end-frame motion in one vector.
MOTION_LAYOUT = (("x_d", 3), ("xdot_d", 3), ("xddot_d", 3), ("R_d", 9), ("w_d", 3), ("wdot_d", 3))
MOTION_SLICES = _slices(MOTION_LAYOUT)
MOTION_SIZE = sum(size for _, size in MOTION_LAYOUT)


class DesiredPose(LeafSystem):
    """The desired end-frame motion from the desired joint trajectory.

    Eqs. (2), (4), (5)::

        x_d = φ(q_d),  ẋ_d = J(q_d) q̇_d,  ẍ_d = J(q_d) q̈_d + J̇(q_d, q̇_d) q̇_d

    for the position (J̇ q̇ from Drake's bias acceleration), and likewise
    R_d, ω_d, ω̇_d for the orientation. Computed once per context (the
    ``motion`` output, which Drake caches); the model's scratch context is
    reused.

    With ``position`` (a 3-D :class:`SinusoidTrajectory`, the config's
    ``position_trajectory``) the position part comes from that Cartesian
    trajectory of time instead, x_d(t), ẋ_d(t), ẍ_d(t) exactly; the
    orientation part still from q_d. Any source with the same ``motion``
    output can replace this system in :func:`make_task_space_admittance`.

    Ports (n joints): inputs ``q_d`` [n, rad], ``v_d`` [n, rad/s], ``a_d``
    [n, rad/s²]; outputs ``x_d`` [3, m], ``xdot_d`` [3, m/s], ``xddot_d``
    [3, m/s²], ``R_d`` [9] (rotation matrix, row-major), ``w_d`` [3, rad/s],
    ``wdot_d`` [3, rad/s²], all in world, and ``motion`` [24], all of them
    in one vector in that order (:data:`MOTION_LAYOUT`). No state.
    """

    def __init__(self, plant: MultibodyPlant, frame_name: str,
                 position: SinusoidTrajectory | None = None):
        super().__init__()
        self._kin = _Kinematics(plant, frame_name)
        self._position = position
        n = self._kin.n
        ports = [self.DeclareVectorInputPort(name, n) for name in ("q_d", "v_d", "a_d")]
        tickets = {self.input_port_ticket(p.get_index()) for p in ports}
        if position is not None:
            tickets.add(self.time_ticket())
        self._q, self._v, self._a = ports
        self._motion = self.DeclareVectorOutputPort(
            "motion", MOTION_SIZE,
            lambda c, o: o.SetFromVector(self._compute(c)), prerequisites_of_calc=tickets)
        for name, part in MOTION_SLICES.items():
            self.DeclareVectorOutputPort(
                name, part.stop - part.start,
                lambda c, o, part=part: o.SetFromVector(self._motion.Eval(c)[part]),
                prerequisites_of_calc=tickets)

    def motion(self, q, v, a) -> dict[str, np.ndarray]:
        """The output values for (q_d, q̇_d, q̈_d)."""
        kin = self._kin
        kin.set(q, v)
        p, R = kin.pose()
        J = kin.jacobian()
        V = J @ np.asarray(v, dtype=float)
        A = J @ np.asarray(a, dtype=float) + kin.bias()
        return {"x_d": p, "xdot_d": V[:3], "xddot_d": A[:3], "R_d": R.reshape(-1),
                "w_d": V[3:], "wdot_d": A[3:]}

    def _compute(self, context) -> np.ndarray:
        motion = self.motion(self._q.Eval(context), self._v.Eval(context), self._a.Eval(context))
        if self._position is not None:
            x, xdot, xddot = self._position.value(context.get_time())
            motion.update(x_d=x, xdot_d=xdot, xddot_d=xddot)
        return np.concatenate([motion[name] for name in MOTION_SLICES])


class TaskSpaceAdmittance(Diagram):
    """Eq. (8) at the end frame: bends x_d into x_r so the hand yields to the
    estimated wrench.

    With e = x_r − x_d (world frame, per axis, all matrices diagonal)::

        M_d ë + C_d ė + K_d e = +f̂                                   (8)

    The paper writes −f with its own force convention; here f̂ is the
    environment's force on the robot (see WrenchEstimator), and +f̂ makes
    the reference yield in the direction it is pushed: steady state
    e = K_d⁻¹ f̂, on the pushed axis only (the axes are decoupled).

    With ``rotational`` True the state also holds a rotation-vector
    deviation θ of the reference orientation, R_r = exp([θ]×) R_d, with the
    same model on the moment: M_d,rot θ̈ + C_d,rot θ̇ + K_d,rot θ = m̂. θ̇ is
    taken as ω_r − ω_d (exact to first order in θ: the reference
    orientation is meant to deviate by small angles).

    ẍ_r = ẍ_d + ë comes from the model's own dynamics, never from numerical
    differentiation. With f̂ = 0 and a zero initial state, x_r ≡ x_d.

    Built from Drake's C++ blocks, so that no Python runs in the
    integrator's derivative evaluations: eq. (8) is a ``LinearSystem``
    (subsystem ``model``; input f̂, output [e, ė, ë] and with ``rotational``
    [θ, θ̇, θ̈]), and an ``Adder`` puts x_d, ẋ_d, ẍ_d on it.

    With ``sample_period`` h > 0 (a discrete plant that steps with the
    sampled loop, and an f̂ held over each period), the ``model`` is
    Drake's discrete-time ``LinearSystem`` of eq. (8)'s exact solution
    over one period, as the joint admittance's (``JointAdmittance``,
    ``discrete_time``; :func:`~drake_admittance.systems.admittance.sampled_state_space`):
    state z_k = [e, ė](t_{k−1}), z_{k+1} = Φ(h) z_k + Γ(h) f̂_k, output
    C Φ(h) z_k + (C Γ(h) + D) f̂_k. At every sample time that is the
    output of the continuous model fed the same held f̂, solved exactly
    instead of integrated, and the integrator carries none of its state.
    Between samples it shows the next sample's value, as the discrete plant
    shows its next state. Its state starts at zero, the continuous model's
    zero start under f̂(0) = 0 (the observer starts at a zero estimate).

    Ports: inputs ``x_d`` [3, m], ``xdot_d`` [3, m/s], ``xddot_d`` [3, m/s²],
    ``f_hat`` [3 or 6; force N, then moment N·m]; outputs ``x_r`` [3, m],
    ``xdot_r`` [3, m/s], ``xddot_r`` [3, m/s²], and with ``rotational``:
    ``theta`` [3, rad], ``theta_dot`` [3, rad/s], ``theta_ddot`` [3, rad/s²];
    ``reference``, those outputs in one vector ([x_r, ẋ_r, ẍ_r] [9], or
    [x_r, ẋ_r, ẍ_r, θ, θ̇, θ̈] [18]). Only the first 3 (or 6) entries of
    ``f_hat`` are used.

    State: ``[e, ė]`` [6], or ``[e, θ, ė, θ̇]`` [12] with ``rotational``;
    discrete with ``sample_period`` (those entries one period earlier).
    """

    def __init__(self, M_d, C_d, K_d, *, f_size: int = 3, rotational: bool = False,
                 M_d_rot=(0.05,), C_d_rot=(1.0,), K_d_rot=(5.0,), sample_period: float = 0.0):
        super().__init__()
        gains = [per_joint(g, 3) for g in (M_d, C_d, K_d)]
        if rotational:
            if f_size != 6:
                raise ValueError("orientation: 'compliant' needs a 6-D wrench")
            rot = [per_joint(g, 3) for g in (M_d_rot, C_d_rot, K_d_rot)]
            gains = [np.concatenate([a, b]) for a, b in zip(gains, rot, strict=True)]
        M, C, self._K = gains
        k = 6 if rotational else 3
        builder = DiagramBuilder()
        self._sample_period = float(sample_period)
        if self._sample_period > 0:
            model = LinearSystem(
                *admittance_state_space(M, C, self._K, f_size, self._sample_period),
                time_period=self._sample_period)
        else:
            model = LinearSystem(*admittance_state_space(M, C, self._K, f_size))
        self._model = builder.AddNamedSystem("model", model)
        desired = builder.AddNamedSystem(
            "desired", Multiplexer([3, 3, 3] + ([9] if rotational else [])))
        adder = builder.AddNamedSystem("add_desired", Adder(2, 3 * k))
        split = builder.AddNamedSystem("split", Demultiplexer(3 * k, 3))
        for i, name in enumerate(("x_d", "xdot_d", "xddot_d")):
            builder.ExportInput(desired.get_input_port(i), name)
        if rotational:
            zeros = builder.AddNamedSystem("no_desired_rotation", ConstantVectorSource(np.zeros(9)))
            builder.Connect(zeros.get_output_port(), desired.get_input_port(3))
        builder.ExportInput(self._model.get_input_port(), "f_hat")
        builder.Connect(self._model.get_output_port(), adder.get_input_port(0))
        builder.Connect(desired.get_output_port(), adder.get_input_port(1))
        builder.Connect(adder.get_output_port(), split.get_input_port())
        names = ("x_r", "xdot_r", "xddot_r", "theta", "theta_dot", "theta_ddot")
        for i in range(k):  # 3k outputs in blocks of 3: x_r, ẋ_r, ẍ_r (, θ, θ̇, θ̈)
            builder.ExportOutput(split.get_output_port(i), names[i])
        builder.ExportOutput(adder.get_output_port(), "reference")
        builder.BuildInto(self)

    @property
    def stiffness(self) -> np.ndarray:
        return self._K.copy()

    @property
    def sample_period(self) -> float:
        """h [s] of the discrete-time model; 0 in continuous time."""
        return self._sample_period

    def deviation(self, context) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(e, ė, ë), each [3] (or [6] with the rotational part), in this
        system's ``context``."""
        y = self._model.get_output_port().Eval(self.GetSubsystemContext(self._model, context))
        blocks = y.reshape(-1, 3, 3)  # [position (, rotation)] × [e, ė, ë] × axis
        return tuple(blocks[:, i].reshape(-1) for i in range(3))


def admittance_state_space(M, C, K, f_size: int, sample_period: float = 0.0
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C, D) of eq. (8) per axis, M ë + C ė + K e = f, for
    :class:`TaskSpaceAdmittance`'s ``LinearSystem``: the joint admittance's
    MCK model (:func:`~drake_admittance.systems.admittance.state_space`) over the
    axes, its input padded and its output regrouped. With ``sample_period``
    h > 0, the discrete-time model of its exact solution over one period
    instead (:func:`~drake_admittance.systems.admittance.sampled_state_space`),
    padded and regrouped alike.

    ``M``, ``C``, ``K`` [k] (k = 3, or 6 with the rotational axes); state
    [e, ė] [2k], input f [``f_size`` ≥ k, entries past k unused], output
    [e, ė, ë] per block of 3 axes: [e, ė, ë] [9] for k = 3,
    [e_1:3, ė_1:3, ë_1:3, e_4:6, ė_4:6, ë_4:6] [18] for k = 6.
    """
    M, C, K = (np.asarray(g, dtype=float) for g in (M, C, K))
    k = M.size
    if sample_period > 0:
        A, B, full_C, D = sampled_state_space("MCK", M, C, K, sample_period)
    else:
        A, B, full_C, D = state_space("MCK", M, C, K)
    B_padded = np.zeros((2 * k, f_size))
    B_padded[:, :k] = B
    full_D = np.zeros((3 * k, f_size))
    full_D[:, :k] = D
    # Rows of [e, ė, ë] in (quantity, axis) order, regrouped by blocks of 3 axes.
    order = [q * k + 3 * b + a for b in range(k // 3) for q in range(3) for a in range(3)]
    return A, B_padded, full_C[order], full_D[order]
