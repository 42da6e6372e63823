"""Adding a robot model to a MultibodyPlant as its :class:`RobotSpec`
says: the file parsed (through ``model_text`` when it is edited), the base
welded, the joints not selected locked, the actuators rebuilt when needed
and the declared contact spheres registered."""

from pathlib import Path

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.geometry import Mesh, ProximityProperties, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

from drake_admittance.plant.model_text import model_text
from drake_admittance.plant.robot_description import CONTACT_MESH_FORMATS, RobotSpec


def first_line(error: Exception) -> str:
    text = str(error).strip()
    return text.splitlines()[0] if text else type(error).__name__


def parse_model(plant: MultibodyPlant, spec_path: Path, packages, fmt: str, text: str | None,
           file_field: str) -> ModelInstanceIndex:
    parser = Parser(plant)
    package_map = parser.package_map()
    for name, folder in packages:
        if package_map.Contains(name):
            package_map.Remove(name)
        package_map.Add(name, folder)
    try:
        if text is None:
            instances = parser.AddModels(str(spec_path))
        else:
            instances = parser.AddModelsFromString(text, fmt)
    except (RuntimeError, ValueError) as e:
        message = first_line(e)
        if "MakeConvexHull" in message or "unsupported extension" in message:
            message += (f" (collision meshes must be {', '.join(CONTACT_MESH_FORMATS)}; or set "
                        "model_collision: false and declare contact_spheres)")
        raise ValueError(f"{file_field}: cannot load model file {spec_path}: {message}") from None
    if len(instances) != 1:
        raise ValueError(
            f"{file_field}: {spec_path} holds {len(instances)} models; it must hold one arm")
    return instances[0]


def model_actuators(plant: MultibodyPlant, instance) -> list:
    """The model instance's actuators in index order (also before Finalize,
    when GetJointActuatorIndices(instance) lists none)."""
    return [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()
            if plant.get_joint_actuator(i).model_instance() == instance]


def joints_by_child(plant: MultibodyPlant, instance) -> dict:
    out = {}
    for index in plant.GetJointIndices(instance):
        joint = plant.get_joint(index)
        out[joint.child_body().index()] = joint
    return out


def path_to_base(plant, body, base, by_child) -> list:
    """The joints from ``base`` to ``body`` (base first); None if ``body``
    is not below ``base``."""
    joints = []
    current = body
    while current.index() != base.index():
        joint = by_child.get(current.index())
        if joint is None:
            return None
        joints.append(joint)
        current = joint.parent_body()
    return joints[::-1]


def lock_position(joint) -> float:
    lower = joint.position_lower_limits()
    upper = joint.position_upper_limits()
    if joint.num_positions() != 1:
        return 0.0
    return float(np.clip(0.0, lower[0], upper[0]))


def assemble(plant: MultibodyPlant, instance, spec: RobotSpec, proximity) -> None:
    """Welds the base (unless the file does), locks the joints not
    selected, rebuilds the actuators if the spec says so and adds the
    declared contact spheres (``proximity``: their ProximityProperties;
    None: Drake's defaults)."""
    if not spec.base_welded_in_file:
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(spec.root_link, instance))
    for name, position in spec.locked_joints:
        joint = plant.GetJointByName(name, instance)
        for actuator in model_actuators(plant, instance):
            if actuator.joint().index() == joint.index():
                plant.RemoveJointActuator(actuator)
        parent, child = joint.frame_on_parent(), joint.frame_on_child()
        if joint.type_name() == "revolute":
            X_FM = RigidTransform(AngleAxis(position, np.asarray(joint.revolute_axis())),
                                  np.zeros(3))
        else:
            X_FM = RigidTransform(np.asarray(joint.translation_axis()) * position)
        plant.RemoveJoint(joint)
        plant.WeldFrames(parent, child, X_FM)
    if spec.rebuild_actuators:
        for actuator in model_actuators(plant, instance):
            plant.RemoveJointActuator(actuator)
        for name, (effort, gear, rotor) in zip(spec.joint_names, spec.actuator_plan,
                                              strict=True):
            actuator = plant.AddJointActuator(f"{name}_actuator",
                                              plant.GetJointByName(name, instance), effort)
            actuator.set_default_gear_ratio(gear)
            actuator.set_default_rotor_inertia(rotor)
    description = spec.description
    if description is not None and description.contact_spheres \
            and plant.geometry_source_is_registered():
        for k, sphere in enumerate(description.contact_spheres):
            body = plant.GetBodyByName(sphere.body, instance)
            props = ProximityProperties(proximity) if proximity is not None \
                else ProximityProperties()
            plant.RegisterCollisionGeometry(
                body, RigidTransform(np.asarray(sphere.position, dtype=float)),
                Sphere(sphere.radius), f"contact_sphere_{k}", props)


def moved_by(plant: MultibodyPlant, instance, spec: RobotSpec) -> dict[str, int]:
    """For each body of the model: the index in ``spec.joint_names`` of the
    nearest of those joints between the body and the base (the joint that
    moves it); bodies none moves are left out. From a parsed, not yet
    assembled plant."""
    by_child = joints_by_child(plant, instance)
    index = {name: i for i, name in enumerate(spec.joint_names)}
    out = {}
    for body_index in plant.GetBodyIndices(instance):
        body = plant.get_body(body_index)
        current = body
        while current.index() in by_child:
            joint = by_child[current.index()]
            if joint.name() in index:
                out[body.name()] = index[joint.name()]
                break
            current = joint.parent_body()
    return out


def link_scale_factors(spec: RobotSpec, scale) -> dict[str, float] | None:
    """Body name -> factor for ``link_mass_scale`` (one entry for every
    link, or one per joint: the link that joint moves and whatever is
    welded to it); None when every factor is 1."""
    factors = [float(s) for s in scale]
    if all(s == 1.0 for s in factors):
        return None
    plant = MultibodyPlant(0.0)
    instance = parse_model(plant, Path(spec.model_file), spec.packages, spec.file_format, None,
                      "robot.file")
    mapping = moved_by(plant, instance, spec)
    return {body: (factors[0] if len(factors) == 1 else factors[k])
            for body, k in mapping.items()}


def add_robot_model(plant: MultibodyPlant, spec: RobotSpec, link_mass_scale=(1.0,),
                    where: str = "plant", proximity=None) -> ModelInstanceIndex:
    """Adds the robot of ``spec`` to ``plant`` (not finalized): the model
    file (its link inertias scaled by ``link_mass_scale``, its collision
    geometry dropped if the description says so), the base welded, the
    unselected joints locked and the actuators as :func:`robot_spec` read
    them."""
    path = Path(spec.model_file)
    description = spec.description
    drop = description is not None and not description.model_collision
    text = model_text(path, spec.file_format, scale_of=link_scale_factors(spec, link_mass_scale),
                      drop_collision=drop)
    instance = parse_model(plant, path, spec.packages, spec.file_format, text, f"{where}.robot")
    assemble(plant, instance, spec, proximity)
    return instance


def check_effort_limits(spec: RobotSpec, tau_min, tau_max, where: str = "plant") -> None:
    """A joint with no effort limit in the model must have finite
    saturation limits: ValueError naming the joint otherwise."""
    for i, name in enumerate(spec.joint_names):
        if np.isinf(spec.effort_limits[i]) and not (
                np.isfinite(tau_min[i]) and np.isfinite(tau_max[i])):
            raise ValueError(
                f"{where}.robot: joint '{name}' has no effort limit in the model file and "
                f"saturation.tau_min/tau_max[{i}] are not finite; give the joint an effort "
                "limit (URDF <limit effort>, SDF <effort>) or finite saturation limits")


def contact_mesh_files(plant: MultibodyPlant, scene_graph, instance) -> list[str]:
    """The mesh files of the model's collision geometry (for reports)."""
    inspector = scene_graph.model_inspector()
    out = []
    for body_index in plant.GetBodyIndices(instance):
        for gid in plant.GetCollisionGeometriesForBody(plant.get_body(body_index)):
            shape = inspector.GetShape(gid)
            if isinstance(shape, Mesh):
                out.append(shape.filename())
    return out
