"""The task-space admittance chain (wrench estimate, desired pose, eq. (8),
differential IK) as one Diagram with the port contract of the joint-space
admittance slot."""


import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    Demultiplexer,
    Multiplexer,
)

from drake_admittance.common.validation import per_joint
from drake_admittance.systems.dead_band import dead_band_system
from drake_admittance.systems.trajectory import SinusoidTrajectory
from drake_admittance.task_space.admittance import (
    DesiredPose,
    TaskSpaceAdmittance,
    TaskSpaceAdmittanceConfig,
)
from drake_admittance.task_space.differential_ik import DifferentialIKReference
from drake_admittance.task_space.wrench_estimate import (
    WrenchEstimator,
)


def make_task_space_admittance(plant: MultibodyPlant, frame_name: str,
                               config: TaskSpaceAdmittanceConfig,
                               position_limits: tuple[np.ndarray, np.ndarray] | None = None,
                               sample_period: float = 0.0, discrete_time: bool = False) -> Diagram:
    """The task-space admittance chain as one Diagram with the port contract
    of the joint-space admittance slot (see diagram.py).

    ``plant`` is the nominal model (kinematics only), ``frame_name`` the end
    frame. Exported ports: inputs ``q_d``, ``v_d``, ``a_d`` [n], ``tau_ext_hat``
    [n], ``x`` [2n]; outputs ``q_r``, ``v_r``, ``a_r`` [n] and, for logging,
    ``f_hat`` [3 or 6], ``x_r`` [3], ``x_d`` [3], ``sigma_min`` [1]. Its
    subsystems are named ``wrench_estimate``, ``desired_pose``,
    ``task_admittance`` and ``differential_ik``. With ``sample_period``
    h > 0 (the diagram's ``control_period``) the wrench estimate holds its
    pseudo-inverse from the samples q_k (see :class:`WrenchEstimator`); with
    ``discrete_time`` as well (a discrete plant that steps with the sampled
    loop, and a held estimate τ̂_ext), eq. (8) is Drake's discrete-time
    ``LinearSystem`` of its exact solution per period (see
    :class:`TaskSpaceAdmittance`).
    """
    builder = DiagramBuilder()
    wrench = builder.AddNamedSystem("wrench_estimate", WrenchEstimator(
        plant, frame_name, config.wrench, config.damping_threshold, config.max_damping,
        sample_period=sample_period))
    position = None
    if config.position_trajectory is not None:
        position = SinusoidTrajectory(3, config.position_trajectory)
    pose = builder.AddNamedSystem("desired_pose", DesiredPose(plant, frame_name, position))
    n = plant.num_positions()
    rotational = config.orientation == "compliant"
    admittance = builder.AddNamedSystem("task_admittance", TaskSpaceAdmittance(
        config.M_d, config.C_d, config.K_d, f_size=3 if config.wrench == "translational" else 6,
        rotational=rotational, M_d_rot=config.M_d_rot, C_d_rot=config.C_d_rot,
        K_d_rot=config.K_d_rot,
        sample_period=sample_period if discrete_time else 0.0))
    ik = builder.AddNamedSystem("differential_ik",
                                DifferentialIKReference(plant, frame_name, config, position_limits))
    # DesiredPose's motion, split in C++: [x_d, ẋ_d, ẍ_d] to the admittance,
    # [R_d, ω_d, ω̇_d] to the IK.
    split = builder.AddNamedSystem("split_desired_pose", Demultiplexer([3, 3, 3, 15]))
    joint_motion = builder.AddNamedSystem("desired_joint_motion", Multiplexer([n] * 3))
    for i, name in enumerate(("q_d", "v_d", "a_d")):
        builder.ExportInput(pose.GetInputPort(name), name)
        builder.ConnectInput(name, joint_motion.get_input_port(i))
    builder.ExportInput(wrench.GetInputPort("tau_ext_hat"), "tau_ext_hat")
    builder.ExportInput(wrench.GetInputPort("x"), "x")
    dead_band = per_joint(config.dead_band, 3 if config.wrench == "translational" else 6)
    if np.any(dead_band > 0):
        band = builder.AddNamedSystem("dead_band", dead_band_system(dead_band))
        builder.Connect(wrench.GetOutputPort("f_hat"), band.get_input_port())
        builder.Connect(band.get_output_port(), admittance.GetInputPort("f_hat"))
    else:
        builder.Connect(wrench.GetOutputPort("f_hat"), admittance.GetInputPort("f_hat"))
    builder.Connect(pose.GetOutputPort("motion"), split.get_input_port())
    for i, name in enumerate(("x_d", "xdot_d", "xddot_d")):
        builder.Connect(split.get_output_port(i), admittance.GetInputPort(name))
    builder.Connect(split.get_output_port(3), ik.GetInputPort("orientation"))
    builder.Connect(admittance.GetOutputPort("reference"), ik.GetInputPort("reference"))
    builder.Connect(joint_motion.get_output_port(), ik.GetInputPort("desired"))
    for name in ("q_r", "v_r", "a_r"):
        builder.ExportOutput(ik.GetOutputPort(name), name)
    builder.ExportOutput(wrench.GetOutputPort("f_hat"), "f_hat")
    builder.ExportOutput(admittance.GetOutputPort("x_r"), "x_r")
    builder.ExportOutput(split.get_output_port(0), "x_d")
    builder.ExportOutput(wrench.GetOutputPort("sigma_min"), "sigma_min")
    diagram = builder.Build()
    diagram.set_name("task_space_admittance")
    return diagram
