"""The simulated robot: a MultibodyPlant (continuous-time by default) with a
contact obstacle.

The robot is any fixed-base arm from a URDF or SDF file
(``PlantConfig.robot``, a :class:`RobotDescription`; see ``robot_model``).
Four are shipped as descriptions of files in ``models/``, read by the same
code:

- ``baxter``: Baxter's left arm (joints s0, s1, e0, e1, w0, w1, w2), torso
  welded to the world, hand and gripper lumped into one end body
  (``models/baxter_left_arm.urdf``).
- ``planar``: a two-link revolute arm in a horizontal plane, for the paper's
  simulation studies of section IV-D (``models/planar_two_link.urdf``).
- ``iiwa14``: the KUKA LBR iiwa 14 (``models/iiwa14.urdf``).
- ``panda``: the Franka Panda arm without its gripper (``models/panda_arm.urdf``).

:func:`add_robot_plant` adds the simulated plant and its SceneGraph to a
DiagramBuilder; :func:`make_nominal_plant` builds the separate model the
controller and the observer use (never with the obstacle, and possibly with a
different payload).
"""

import dataclasses
from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import (
    Box,
    GeometryId,
    ProximityProperties,
    Role,
    RoleAssign,
    SceneGraph,
)
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph,
    ContactModel,
    CoulombFriction,
    DiscreteContactApproximation,
    MultibodyPlant,
)
from pydrake.multibody.tree import ModelInstanceIndex, SpatialInertia, UnitInertia
from pydrake.systems.framework import DiagramBuilder, InputPort, OutputPort
from pydrake.systems.primitives import Adder, PassThrough

from drake_admittance.common.validation import (
    check_fields,
    check_tree,
    choices,
    per_joint,
    require_count,
    require_nonnegative,
    require_positive,
)
from drake_admittance.friction.joint_friction import JointFrictionConfig
from drake_admittance.plant.robot_model import (
    RobotDescription,
    RobotSpec,
    add_robot_model,
    robot_spec,
    shipped_names,
)

BAXTER = robot_spec("baxter")
PLANAR = robot_spec("planar")
# The shipped robots' names (plant.robot may also be a RobotDescription).
ROBOTS = shipped_names()


def robot_name(robot: str | RobotDescription) -> str:
    """The short name of a robot (a shipped name, or the description's
    ``name``, else its model's)."""
    return robot if isinstance(robot, str) else robot_spec(robot).name


@dataclass
class ObstacleConfig:
    """A rigid box welded to the world."""

    # Full side lengths [m].
    size: list[float] = field(default_factory=lambda: [0.1, 0.1, 0.1])
    # Centre of the box in the world frame, p_WO [m].
    position: list[float] = field(default_factory=lambda: [0.5, 0.0, 0.0])
    # Orientation of the box, roll-pitch-yaw [deg].
    rpy_deg: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])

    def check(self, n: int, where: str) -> None:
        for name in ("size", "position", "rpy_deg"):
            require_count(getattr(self, name), 3, f"{where}.{name}")
        require_positive(self.size, f"{where}.size")


@dataclass
class ContactConfig:
    """Compliant point contact between the robot and the obstacle.

    The values are those of the contact pair: each geometry gets twice the
    stiffness, so Drake's series combination k₁k₂/(k₁+k₂) gives
    ``point_stiffness``, and the dissipation and friction combine to the
    values given here.
    """

    # Point-contact stiffness of the pair.
    point_stiffness: float = 1.0e4  # [N/m]
    # Hunt–Crossley dissipation of the pair.
    hunt_crossley_dissipation: float = 1.0  # [s/m]
    # Coulomb friction coefficient in sticking contact.
    static_friction: float = 0.3
    # Coulomb friction coefficient in sliding contact (≤ static_friction).
    dynamic_friction: float = 0.3
    # Stiction tolerance v_s of the continuous plant's Stribeck friction
    # [m/s]: the slip speed below which friction is regularized (Drake's
    # default 1e-3). Smaller is closer to Coulomb friction but makes sticking
    # contact stiff: its slope μ·f_n/v_s acts on the hand's small effective mass.
    stiction_tolerance: float = 1.0e-3
    # Dissipation time scale τ_d of the discrete plant's linear Kelvin–Voigt
    # normal force k (φ + τ_d φ̇) [s] (SAP; plant.time_step > 0 only). The
    # continuous plant's Hunt–Crossley force k φ (1 + d φ̇) has the damping
    # k d φ: τ_d = d φ matches it at penetration φ, and the default 5 ms is
    # d = 1 s/m at φ = 5 mm (50 N at the default stiffness).
    relaxation_time: float = 5.0e-3

    def check(self, n: int, where: str) -> None:
        for name in ("point_stiffness", "hunt_crossley_dissipation", "stiction_tolerance",
                     "relaxation_time"):
            require_positive(getattr(self, name), f"{where}.{name}")
        for name in ("static_friction", "dynamic_friction"):
            require_nonnegative(getattr(self, name), f"{where}.{name}")
        if self.dynamic_friction > self.static_friction:
            raise ValueError(
                f"{where}.dynamic_friction: must not exceed static_friction "
                f"({self.static_friction}), got {self.dynamic_friction}")


@choices(robot=tuple(ROBOTS))
@dataclass
class PlantConfig:
    """The simulated robot and its environment."""

    # A shipped robot ("baxter", "iiwa14", "panda" or "planar") or a
    # RobotDescription mapping {file, packages, base_link, joints, end_frame,
    # q0, ...}: any fixed-base arm from a URDF or SDF file (docs/robots.md).
    robot: RobotDescription | str = "baxter"
    # An optional box obstacle; None for free space.
    obstacle: ObstacleConfig | None = None
    # Contact parameters of the robot–obstacle pair.
    contact: ContactConfig = field(default_factory=ContactConfig)
    # An extra point-like mass at the end body [kg], part of the "unknown
    # dynamics" when the nominal model lacks it.
    payload_mass: float = 0.0
    # Where the payload sits, in the end body's frame [m].
    payload_position: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.05])
    # Factor on each link's mass and rotational inertia about its centre of
    # mass: one value for every link, or one per joint (entry i scales the
    # link that joint i moves and whatever is welded to that link, e.g. the
    # hand after the last joint). The payload is not scaled. On
    # ``nominal_plant`` it models an error of the controller's and observer's
    # model. Every entry must be > 0.
    link_mass_scale: list[float] = field(default_factory=lambda: [1.0])
    # 0: a continuous-time plant under the error-controlled integrator.
    # > 0 [s]: MultibodyPlant's discrete solver (SAP) at this time step, as
    # Drake's hardware simulations use; a different contact model (see
    # add_robot_plant and docs/study_mode.md).
    time_step: float = 0.0
    # None: no joint friction besides the model file's viscous damping.
    # Else a friction law applied to the joints through the plant's
    # applied-generalized-force input (see friction.joint_friction; wired by
    # diagram.build). Ignored in nominal_plant (the observer's model of it is
    # observer.friction).
    joint_friction: JointFrictionConfig | None = None

    def check(self, n: int, where: str) -> None:
        if not isinstance(self.robot, str):
            robot_spec(self.robot, where)  # a description: the model's checks
        require_nonnegative(self.payload_mass, f"{where}.payload_mass")
        require_nonnegative(self.time_step, f"{where}.time_step")
        require_count(self.payload_position, 3, f"{where}.payload_position")
        require_positive(per_joint(self.link_mass_scale, n, f"{where}.link_mass_scale"),
                         f"{where}.link_mass_scale")

    def validate(self, where: str = "plant") -> None:
        """Validates this config alone (see ``common.validation``)."""
        check_fields(self, where)
        check_tree(self, robot_spec(self.robot, where).num_joints, where)


@dataclass
class PlantHandles:
    """What :func:`add_robot_plant` adds to the builder.

    - ``applied_torque_input``: the external generalized torque applied to the
      robot besides contact (an external-torque source, or zeros) [N·m, n].
      It must be connected by the caller.
    - ``tau_ext_output``: the ground-truth external generalized force on the
      robot, the plant's generalized contact forces plus the applied torque
      [N·m, n].
    """

    plant: MultibodyPlant
    scene_graph: SceneGraph
    model_instance: ModelInstanceIndex
    spec: RobotSpec
    applied_torque_input: InputPort
    tau_ext_output: OutputPort
    # The obstacle's collision geometry, None without an obstacle.
    obstacle_geometry: GeometryId | None = None


def _load_robot(plant: MultibodyPlant, config: PlantConfig,
                where: str = "plant") -> ModelInstanceIndex:
    spec = robot_spec(config.robot, where)
    instance = add_robot_model(plant, spec, config.link_mass_scale, where)
    if config.payload_mass > 0:
        end_body = plant.GetBodyByName(spec.end_body, instance)
        radius = 0.02
        payload = plant.AddRigidBody(
            "payload",
            instance,
            SpatialInertia(
                config.payload_mass, np.zeros(3), UnitInertia.SolidSphere(radius)
            ),
        )
        plant.WeldFrames(
            end_body.body_frame(),
            payload.body_frame(),
            RigidTransform(np.asarray(config.payload_position, dtype=float)),
        )
    return instance


def _remove_effort_limits(plant: MultibodyPlant, instance: ModelInstanceIndex) -> None:
    for index in plant.GetJointActuatorIndices(instance):
        plant.get_mutable_joint_actuator(index).set_effort_limit(np.inf)


def _contact_properties(contact: ContactConfig) -> ProximityProperties:
    props = ProximityProperties()
    _set_contact_properties(props, contact)
    return props


def _set_contact_properties(props: ProximityProperties, contact: ContactConfig) -> None:
    values = {
        "point_contact_stiffness": 2.0 * contact.point_stiffness,
        "hunt_crossley_dissipation": contact.hunt_crossley_dissipation,
        "coulomb_friction": CoulombFriction(contact.static_friction, contact.dynamic_friction),
        # Drake sums the pair's relaxation times: half each gives the config's.
        "relaxation_time": 0.5 * contact.relaxation_time,
    }
    for name, value in values.items():
        if props.HasProperty("material", name):
            props.UpdateProperty("material", name, value)
        else:
            props.AddProperty("material", name, value)


def add_obstacle(plant, config: PlantConfig, name: str = "obstacle"):
    """The obstacle box welded to the world (its collision geometry's id,
    geometry ``name``, the visual one ``{name}_visual``), or None."""
    if config.obstacle is None:
        return None
    o = config.obstacle
    X_WO = RigidTransform(
        RollPitchYaw(np.radians(np.asarray(o.rpy_deg, dtype=float))),
        np.asarray(o.position, dtype=float),
    )
    box = Box(*o.size)
    geometry = plant.RegisterCollisionGeometry(
        plant.world_body(), X_WO, box, name, _contact_properties(config.contact)
    )
    plant.RegisterVisualGeometry(
        plant.world_body(), X_WO, box, f"{name}_visual", np.array([0.6, 0.4, 0.3, 0.6])
    )
    return geometry


def assign_contact_roles(plant, scene_graph, instance, config: PlantConfig) -> None:
    """Contact parameters of the robot's own collision geometries. Without an
    obstacle there is nothing for them to touch (the model has no
    self-collision candidate pairs), so they lose their proximity role: the
    contact query then has no geometry to update at every derivative
    evaluation."""
    inspector = scene_graph.model_inspector()
    source_id = plant.get_source_id()
    for body_index in plant.GetBodyIndices(instance):
        body = plant.get_body(body_index)
        for geometry_id in plant.GetCollisionGeometriesForBody(body):
            if config.obstacle is None:
                scene_graph.RemoveRole(source_id, geometry_id, Role.kProximity)
                continue
            props = ProximityProperties(inspector.GetProximityProperties(geometry_id))
            _set_contact_properties(props, config.contact)
            scene_graph.AssignRole(source_id, geometry_id, props, RoleAssign.kReplace)


def add_robot_plant(builder: DiagramBuilder, config: PlantConfig) -> PlantHandles:
    """Adds the simulated robot, its SceneGraph and the ground-truth external
    force to ``builder``.

    The plant is continuous (``config.time_step = 0``, the default) with
    compliant point contact: Hunt–Crossley normal force and Stribeck friction
    at ``contact.stiction_tolerance``. With ``config.time_step`` > 0 it is a
    discrete MultibodyPlant under the SAP solver instead: the same point
    stiffness and friction coefficients, the normal force's dissipation the
    linear Kelvin–Voigt model of ``contact.relaxation_time`` (SAP ignores
    the Hunt–Crossley dissipation and the stiction tolerance; its friction
    is regularized by the time step), and joint damping treated implicitly.
    Its output ports are live (computed from its state when evaluated), so
    its step at t_k is a discrete update that reads its inputs, as every
    sampled system does, before the events at t_k.
    Drake clamps actuation at each actuator's effort limit in every mode; this
    builder removes those limits (sets them to +∞) once the model is loaded,
    so that the project's own saturation block is the only saturation in the
    loop. The model file's limits stay recorded in :class:`RobotSpec`.

    The obstacle, if any, is a box welded to the world. The contact parameters
    of the config replace those of every robot collision geometry.
    """
    spec = robot_spec(config.robot)
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=config.time_step)
    plant.set_name("plant")
    if config.time_step > 0:
        plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
        # Live output ports: the plant's step is then a discrete update,
        # simultaneous with the sampled controller's and observer's at t_k
        # (all read the state before the events), where sampled ports would
        # make it an unrestricted update that runs before them.
        plant.SetUseSampledOutputPorts(False)
    instance = _load_robot(plant, config)
    obstacle_geometry = add_obstacle(plant, config)
    plant.set_contact_model(ContactModel.kPoint)
    plant.set_stiction_tolerance(config.contact.stiction_tolerance)
    plant.Finalize()
    _remove_effort_limits(plant, instance)
    assign_contact_roles(plant, scene_graph, instance, config)

    n = spec.num_joints
    applied = builder.AddNamedSystem("tau_ext_applied", PassThrough(n))
    builder.Connect(applied.get_output_port(), plant.get_applied_generalized_force_input_port())
    total = builder.AddNamedSystem("tau_ext_true", Adder(2, n))
    builder.Connect(
        plant.get_generalized_contact_forces_output_port(instance), total.get_input_port(0)
    )
    builder.Connect(applied.get_output_port(), total.get_input_port(1))
    return PlantHandles(
        plant=plant,
        scene_graph=scene_graph,
        model_instance=instance,
        spec=spec,
        applied_torque_input=applied.get_input_port(),
        tau_ext_output=total.get_output_port(),
        obstacle_geometry=obstacle_geometry,
    )


def check_obstacle_clearance(handles: PlantHandles, root_context, where: str = "plant") -> None:
    """Raises ValueError naming ``{where}.obstacle`` if the obstacle penetrates
    a robot collision geometry at the plant positions in ``root_context``
    (a context of the diagram holding the plant). Touching is allowed."""
    if handles.obstacle_geometry is None:
        return
    plant = handles.plant
    context = plant.GetMyContextFromRoot(root_context)
    query = plant.get_geometry_query_input_port().Eval(context)
    inspector = query.inspector()
    obstacle = handles.obstacle_geometry
    worst = None
    for pair in query.ComputePointPairPenetration():
        if obstacle not in (pair.id_A, pair.id_B):
            continue
        if worst is None or pair.depth > worst.depth:
            worst = pair
    if worst is not None and worst.depth > 0:
        other = worst.id_B if worst.id_A == obstacle else worst.id_A
        body = plant.GetBodyFromFrameId(inspector.GetFrameId(other))
        name = body.name() if body is not None else inspector.GetName(other)
        raise ValueError(
            f"{where}.obstacle: overlaps the robot at the initial configuration "
            f"(body {name}, penetration {worst.depth:.4g} m); move the obstacle or q0"
        )


def make_nominal_plant(config: PlantConfig) -> MultibodyPlant:
    """Builds the finalized nominal model the controller and the observer use.

    It is a separate MultibodyPlant (no SceneGraph) of the same robot, never
    with the obstacle; its payload and any other difference come from
    ``config``, so it can differ from the simulated plant.
    """
    nominal = dataclasses.replace(config, obstacle=None)
    plant = MultibodyPlant(time_step=0.0)
    instance = _load_robot(plant, nominal, where="nominal_plant")
    plant.Finalize()
    _remove_effort_limits(plant, instance)
    return plant


def joint_damping(plant: MultibodyPlant, spec: RobotSpec) -> np.ndarray:
    """Returns the viscous damping of each of the robot's joints [N·m·s/rad]."""
    return np.array(
        [plant.GetJointByName(name).default_damping() for name in spec.joint_names]
    )


def joint_position_limits(plant: MultibodyPlant, spec: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    """Returns the lower and upper position limits of the robot's joints [rad]."""
    lower = np.array([plant.GetJointByName(j).position_lower_limits()[0] for j in spec.joint_names])
    upper = np.array([plant.GetJointByName(j).position_upper_limits()[0] for j in spec.joint_names])
    return lower, upper
