"""K robots as K model instances of one MultibodyPlant: the simulated
ensemble plant and the nominal model of all members.

Member k is its own model instance (``member{k}::…``), loaded from the
same model file as a single run's robot with that member's own
``PlantConfig`` (payload, ``link_mass_scale``), and welded at the same
root pose. In free space the robots' collision geometries lose their
proximity role, as a single run's do. With obstacles, member k's box sits
at member k's own pose (``member{k}::obstacle``, welded to the world) and
its robot's geometries carry member k's contact parameters; SceneGraph's
collision filter excludes every pair of geometries of two different
members (robot and obstacle of member k are one group), so a robot touches
its own obstacle only, and the members never touch each other. The
plant's positions, velocities and actuators are then member-major:
q = [q_0, …, q_{K−1}], the state [q, v], and entry k n + i of every
K·n-wide port is joint i of member k. Their dynamics are independent, so
the mass matrix is block-diagonal and one call gives every member's
terms.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration, GeometryId, GeometrySet, SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph,
    ContactModel,
    DiscreteContactApproximation,
    MultibodyPlant,
)
from pydrake.multibody.tree import ModelInstanceIndex, SpatialInertia, UnitInertia
from pydrake.systems.framework import DiagramBuilder, InputPort, OutputPort
from pydrake.systems.primitives import Adder, Multiplexer, PassThrough

from drake_admittance.common.resources import model_path
from drake_admittance.plant.model_assembly import link_scale_factors
from drake_admittance.plant.model_text import model_text
from drake_admittance.plant.robot_plant import (
    PlantConfig,
    RobotSpec,
    add_obstacle,
    assign_contact_roles,
    robot_spec,
)


@dataclass
class EnsemblePlant:
    """The simulated plant of K members, its model instances and the ports
    a single run's ``PlantHandles`` has: the applied external torque's
    input and the true external torque (contact + applied) [K n]."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    instances: list[ModelInstanceIndex]
    spec: RobotSpec
    applied_torque_input: InputPort | None = None
    tau_ext_output: OutputPort | None = None
    # Member k's obstacle collision geometry (none without obstacles).
    obstacle_geometries: list[GeometryId] = field(default_factory=list)

    @property
    def num_members(self) -> int:
        return len(self.instances)

    @property
    def model_instance(self) -> ModelInstanceIndex:
        """The one member's model instance (as PlantHandles'); K = 1 only."""
        if self.num_members != 1:
            raise ValueError("ensemble plant: model_instance is that of a single member")
        return self.instances[0]

    @property
    def obstacle_geometry(self) -> GeometryId | None:
        """Member 0's obstacle, None in free space (as PlantHandles')."""
        return self.obstacle_geometries[0] if self.obstacle_geometries else None


def check_member_plants(configs: list[PlantConfig]) -> RobotSpec:
    """The members' common robot; ValueError naming the field if they
    differ in structure (robot, time step, obstacle or none, the plant-wide
    stiction tolerance, joint friction)."""
    first = configs[0]
    for k, c in enumerate(configs):
        for name in ("robot", "time_step"):
            if getattr(c, name) != getattr(first, name):
                raise ValueError(f"members[{k}].plant.{name}: must be the same for every "
                                 "member of an ensemble")
        if (c.obstacle is None) != (first.obstacle is None):
            raise ValueError(f"members[{k}].plant.obstacle: every member has one, or none")
        if c.contact.stiction_tolerance != first.contact.stiction_tolerance:
            raise ValueError(f"members[{k}].plant.contact.stiction_tolerance: must be the "
                             "same for every member (one plant-wide value)")
    return robot_spec(first.robot)


def load_member(plant: MultibodyPlant, config: PlantConfig, k: int) -> ModelInstanceIndex:
    """Adds member k's robot (its payload and link mass scale) to ``plant``
    as model instance ``member{k}::…``, welded to the world as a single
    run's robot is (``robot_plant``), its effort limits to be removed after
    Finalize by :func:`remove_effort_limits`."""
    spec = robot_spec(config.robot)
    path = model_path(spec.model_file)
    parser = Parser(plant, model_name_prefix=f"member{k}")
    text = model_text(path, spec.file_format,
                      scale_of=link_scale_factors(spec, config.link_mass_scale))
    if text is None:
        (instance,) = parser.AddModels(str(path))
    else:
        (instance,) = parser.AddModelsFromString(text, spec.file_format)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(spec.root_link, instance))
    if config.payload_mass > 0:
        end_body = plant.GetBodyByName(spec.end_body, instance)
        payload = plant.AddRigidBody(
            "payload", instance,
            SpatialInertia(config.payload_mass, np.zeros(3), UnitInertia.SolidSphere(0.02)))
        plant.WeldFrames(end_body.body_frame(), payload.body_frame(),
                         RigidTransform(np.asarray(config.payload_position, dtype=float)))
    return instance


def remove_effort_limits(plant: MultibodyPlant) -> None:
    """Effort limits to +∞ on every actuator: the ensemble's saturation
    block is the only saturation in the loop, as in a single run."""
    for index in plant.GetJointActuatorIndices():
        plant.get_mutable_joint_actuator(index).set_effort_limit(np.inf)


def add_ensemble_plant(builder: DiagramBuilder, configs: list[PlantConfig]) -> EnsemblePlant:
    """The simulated plant of the members (``configs[k]`` is member k's),
    set up as :func:`robot_plant.add_robot_plant` sets up a single run's:
    continuous or discrete (SAP, live output ports) by the common
    ``time_step``, point contact, each member's obstacle and contact
    parameters, and the applied and true external torques [K n]."""
    spec = check_member_plants(configs)
    first = configs[0]
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=first.time_step)
    plant.set_name("plant")
    if first.time_step > 0:
        plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
        plant.SetUseSampledOutputPorts(False)
    instances = [load_member(plant, c, k) for k, c in enumerate(configs)]
    obstacles = [add_obstacle(plant, c, name=f"member{k}::obstacle")
                 for k, c in enumerate(configs)]
    plant.set_contact_model(ContactModel.kPoint)
    plant.set_stiction_tolerance(first.contact.stiction_tolerance)
    plant.Finalize()
    remove_effort_limits(plant)
    for instance, c in zip(instances, configs, strict=True):
        assign_contact_roles(plant, scene_graph, instance, c)
    if first.obstacle is not None:
        _separate_members(plant, scene_graph, instances, obstacles)
    _check_member_major(plant, instances, spec.num_joints)
    ensemble = EnsemblePlant(plant, scene_graph, instances, spec,
                             obstacle_geometries=[g for g in obstacles if g is not None])
    _add_external_torque_ports(builder, ensemble)
    return ensemble


def _separate_members(plant, scene_graph, instances, obstacles) -> None:
    """Excludes every pair of geometries of two different members from
    contact (member k's group: its robot's collision geometries and its
    obstacle)."""
    groups = []
    for instance, obstacle in zip(instances, obstacles, strict=True):
        ids = [g for body in plant.GetBodyIndices(instance)
               for g in plant.GetCollisionGeometriesForBody(plant.get_body(body))]
        groups.append(GeometrySet(ids + [obstacle]))
    declaration = CollisionFilterDeclaration()
    for i in range(len(groups)):
        for j in range(i + 1, len(groups)):
            declaration.ExcludeBetween(groups[i], groups[j])
    scene_graph.collision_filter_manager().Apply(declaration)


def _add_external_torque_ports(builder: DiagramBuilder, ensemble: EnsemblePlant) -> None:
    """As ``add_robot_plant``: a PassThrough into the applied-generalized-
    force input, and the true external torque, the members' generalized
    contact forces (gathered member-major) plus the applied torque."""
    plant, n, K = ensemble.plant, ensemble.spec.num_joints, ensemble.num_members
    applied = builder.AddNamedSystem("tau_ext_applied", PassThrough(K * n))
    builder.Connect(applied.get_output_port(), plant.get_applied_generalized_force_input_port())
    total = builder.AddNamedSystem("tau_ext_true", Adder(2, K * n))
    if K == 1:
        contact_port = plant.get_generalized_contact_forces_output_port(ensemble.instances[0])
    else:
        contact = builder.AddNamedSystem("contact_torques", Multiplexer([n] * K))
        for k, instance in enumerate(ensemble.instances):
            builder.Connect(plant.get_generalized_contact_forces_output_port(instance),
                            contact.get_input_port(k))
        contact_port = contact.get_output_port()
    builder.Connect(contact_port, total.get_input_port(0))
    builder.Connect(applied.get_output_port(), total.get_input_port(1))
    ensemble.applied_torque_input = applied.get_input_port()
    ensemble.tau_ext_output = total.get_output_port()


def make_ensemble_nominal_plant(configs: list[PlantConfig]) -> MultibodyPlant:
    """The members' nominal models (``configs[k]``, as
    :func:`robot_plant.make_nominal_plant` builds a single run's) as the
    model instances of one finalized continuous plant without SceneGraph."""
    for k, c in enumerate(configs):
        if c.robot != configs[0].robot:
            raise ValueError(f"members[{k}].nominal_plant.robot: must be the same for every "
                             "member of an ensemble")
    spec = robot_spec(configs[0].robot)
    plant = MultibodyPlant(time_step=0.0)
    instances = [load_member(plant, c, k) for k, c in enumerate(configs)]
    plant.Finalize()
    remove_effort_limits(plant)
    _check_member_major(plant, instances, spec.num_joints)
    return plant


def _check_member_major(plant: MultibodyPlant, instances, n: int) -> None:
    """The layout every batched system assumes: member k's positions,
    velocities and actuators are entries k n … k n + n − 1."""
    for k, instance in enumerate(instances):
        expected = np.arange(k * n, (k + 1) * n)
        selector = np.zeros(plant.num_positions())
        plant.SetPositionsInArray(instance, np.arange(1.0, n + 1.0), selector)
        if not np.array_equal(np.flatnonzero(selector), expected):
            raise RuntimeError("ensemble plant: positions are not member-major")
        actuated = [int(plant.get_joint_actuator(i).input_start())
                    for i in plant.GetJointActuatorIndices(instance)]
        if actuated != list(expected):
            raise RuntimeError("ensemble plant: actuators are not member-major")
