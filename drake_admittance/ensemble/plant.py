"""K robots as K model instances of one MultibodyPlant: the simulated
ensemble plant and the nominal model of all members.

Member k is its own model instance (``member{k}::…``), loaded from the
same model file as a single run's robot with that member's own
``PlantConfig`` (payload, ``link_mass_scale``), and welded at the same
root pose: in free space the robots' collision geometries lose their
proximity role, as a single run's do, so the members never touch. The
plant's positions, velocities and actuators are then member-major:
q = [q_0, …, q_{K−1}], the state [q, v], and entry k n + i of every
K·n-wide port is joint i of member k. Their dynamics are independent, so
the mass matrix is block-diagonal and one call gives every member's
terms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Role, SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph,
    ContactModel,
    DiscreteContactApproximation,
    MultibodyPlant,
)
from pydrake.multibody.tree import ModelInstanceIndex, SpatialInertia, UnitInertia
from pydrake.systems.framework import DiagramBuilder

from drake_admittance.common.resources import model_path
from drake_admittance.plant.model_assembly import link_scale_factors
from drake_admittance.plant.model_text import model_text
from drake_admittance.plant.robot_plant import PlantConfig, RobotSpec, robot_spec


@dataclass
class EnsemblePlant:
    """The simulated plant of K members and its model instances."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    instances: list[ModelInstanceIndex]
    spec: RobotSpec

    @property
    def num_members(self) -> int:
        return len(self.instances)


def check_member_plants(configs: list[PlantConfig]) -> RobotSpec:
    """The members' common robot; ValueError if they differ in structure
    (robot, time step, contact model) or have an obstacle."""
    first = configs[0]
    for k, c in enumerate(configs):
        if c.robot != first.robot or c.time_step != first.time_step:
            raise ValueError(f"members[{k}].plant: robot and time_step must be the same "
                             "for every member of an ensemble")
        if c.obstacle is not None:
            raise ValueError(f"members[{k}].plant.obstacle: the ensemble prototype is "
                             "free space only")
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
    set up as :func:`robot_plant.add_robot_plant` sets up a free-space
    robot: continuous or discrete (SAP, live output ports) by the common
    ``time_step``, point contact, and no proximity role on the robots'
    geometries."""
    spec = check_member_plants(configs)
    first = configs[0]
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=first.time_step)
    plant.set_name("plant")
    if first.time_step > 0:
        plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
        plant.SetUseSampledOutputPorts(False)
    instances = [load_member(plant, c, k) for k, c in enumerate(configs)]
    plant.set_contact_model(ContactModel.kPoint)
    plant.set_stiction_tolerance(first.contact.stiction_tolerance)
    plant.Finalize()
    remove_effort_limits(plant)
    source_id = plant.get_source_id()
    for instance in instances:
        for body_index in plant.GetBodyIndices(instance):
            for geometry_id in plant.GetCollisionGeometriesForBody(plant.get_body(body_index)):
                scene_graph.RemoveRole(source_id, geometry_id, Role.kProximity)
    _check_member_major(plant, instances, spec.num_joints)
    return EnsemblePlant(plant, scene_graph, instances, spec)


def make_ensemble_nominal_plant(configs: list[PlantConfig]) -> MultibodyPlant:
    """The members' nominal models (``configs[k]``, as
    :func:`robot_plant.make_nominal_plant` builds a single run's) as the
    model instances of one finalized continuous plant without SceneGraph."""
    spec = check_member_plants([c for c in configs])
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
