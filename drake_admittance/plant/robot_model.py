"""Any fixed-base arm from a URDF or SDF file: the robot description of a
scenario (``plant.robot``) and the facts the package reads from its model.

``plant.robot`` is a shipped name (:data:`SHIPPED`: ``baxter``, ``planar``,
``iiwa14``, ``panda``) or a :class:`RobotDescription` mapping::

    plant:
      robot:
        file: path/to/arm.urdf        # or .sdf; relative to the scenario file
        packages: {my_arm: path/to/my_arm_description}   # package:// roots
        base_link: base               # welded to the world (default: the root body)
        joints: [j1, j2, j3]          # default: the revolute joints base -> end_frame
        end_frame: tool0              # the hand frame (default: the chain's last body)
        q0: [0.0, 0.5, -0.5]          # default: zeros, clipped into the limits

A shipped name is nothing but a shipped description (a file in ``models/``),
read by the same code as a user's file: :func:`robot_spec` parses the model
once (the result is cached per file version and description) and returns a
:class:`RobotSpec` with every fact the package uses (joint names and order,
position, velocity and effort limits, damping, the end frame's body), and
:func:`add_robot_model` adds the model to a MultibodyPlant the way the spec
says (base welded, unselected joints locked, one actuator per joint).

Rules, each checked with an error naming the field:

- ``file``: a ``.urdf`` or ``.sdf`` file holding one model; Drake's parse
  errors are reported with their first line. ``package://NAME/...`` URLs
  need ``packages: {NAME: dir}`` (Drake's own remote packages are not
  used: a cluster worker may have no network).
- ``base_link``: a body of the model that is its root (no joint to a parent
  in the model); a joint to the world in the file must be a weld (a
  floating or movable base is refused). Without a weld in the file the base
  is welded to the world at the origin.
- ``joints``: revolute joints on the path from the base to the end frame's
  body, in that (tree) order. Other movable joints of the model (a gripper's
  fingers, a joint left out) are locked: replaced by a weld at their zero
  position (clipped into their limits).
- Actuators: a model whose actuators (URDF transmissions, SDF joints with an
  effort limit) are exactly one per selected joint in joint order keeps
  them (gear ratio and rotor inertia, hence reflected inertia, included).
  Otherwise the actuators are rebuilt, one per selected joint in order,
  keeping any actuator's effort limit, gear ratio and rotor inertia; a joint
  without one gets an actuator at the effort limit of the file's joint
  (URDF ``<limit effort>``, SDF ``<axis><limit><effort>``), or none
  (infinite) when the file gives no limit; see :func:`check_effort_limits`.
- Collision geometry comes from the model: primitives, or meshes in a
  format Drake uses for contact (.obj, .vtk, .gltf); any other mesh format
  is an error naming the file. ``model_collision: false`` drops the
  model's collision geometry, and ``contact_spheres`` declares spheres on
  named bodies instead (or in addition).
"""


import dataclasses
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.geometry import Mesh, ProximityProperties, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import DiagramBuilder

from drake_admittance.common.resources import model_path
from drake_admittance.common.validation import require_count, require_positive

# Model formats and Drake's parser names for them.
FORMATS = {".urdf": "urdf", ".sdf": "sdf"}
# Mesh formats Drake uses for contact (their convex hull in point contact).
CONTACT_MESH_FORMATS = (".obj", ".vtk", ".gltf")
_PACKAGE_URL = re.compile(r"package://([^/\s\"'<>]+)/")


@dataclass
class ContactSphere:
    """A contact sphere declared on a body of the model."""

    # The body (link) it is fixed to.
    body: str = ""
    # Its centre in the body frame [m].
    position: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    # Its radius [m].
    radius: float = 0.05

    def check(self, n: int, where: str) -> None:
        require_count(self.position, 3, f"{where}.position")
        require_positive(self.radius, f"{where}.radius")


@dataclass
class RobotDescription:
    """A fixed-base arm from a model file (see the module docstring)."""

    # The model file, URDF (.urdf) or SDF (.sdf). A relative path is relative
    # to the scenario file that names it (to the current directory for
    # --scenario-text and scripts).
    file: str = ""
    # package_map entries for package:// URLs: package name -> its folder
    # (relative like file).
    packages: dict[str, str] = field(default_factory=dict)
    # The body welded to the world; empty: the model's root body.
    base_link: str = ""
    # The controlled revolute joints, from the base outwards; empty: every
    # revolute joint on the path from base_link to end_frame's body, in tree
    # order. Other movable joints are locked at zero.
    joints: list[str] = field(default_factory=list)
    # The hand frame (a body or a frame of the model) for the end-effector
    # signals, the payload and task-space admittance; empty: the chain's
    # last body (the model must then have one).
    end_frame: str = ""
    # Initial configuration [rad], one per joint; empty: zeros clipped into
    # the joint limits. A scenario's own q0 overrides it.
    q0: list[float] = field(default_factory=list)
    # A short name for metrics and figures; empty: the model's name in the file.
    name: str = ""
    # false: drop the model's own collision geometry (e.g. meshes in a
    # format Drake cannot use for contact); the contact_spheres remain.
    model_collision: bool = True
    # Contact spheres added to the model's collision geometry.
    contact_spheres: list[ContactSphere] = field(default_factory=list)

    def check(self, n: int, where: str) -> None:
        # Everything that needs the model is checked by robot_spec.
        robot_spec(self, where.rsplit(".", 1)[0] if where.endswith(".robot") else where)


@dataclass(frozen=True)
class RobotSpec:
    """The facts of one robot, read from its model by :func:`robot_spec`."""

    name: str
    # The resolved model file (absolute path) and its package_map entries.
    model_file: str
    packages: tuple[tuple[str, str], ...]
    # The welded base body, and whether the file welds it to the world itself.
    root_link: str
    joint_names: tuple[str, ...]
    end_body: str
    end_frame: str
    q0: tuple[float, ...]
    position_lower: tuple[float, ...] = ()
    position_upper: tuple[float, ...] = ()
    velocity_limits: tuple[float, ...] = ()
    # The actuators' effort limits as the model gives them [N·m]; inf: none.
    effort_limits: tuple[float, ...] = ()
    damping: tuple[float, ...] = ()
    # The description the spec was read from (resolved paths).
    description: RobotDescription | None = field(default=None, compare=False, hash=False)
    # How add_robot_model assembles the model (see the module docstring).
    base_welded_in_file: bool = False
    locked_joints: tuple[tuple[str, float], ...] = ()
    rebuild_actuators: bool = False
    # Per selected joint: (effort limit, gear ratio, rotor inertia) of the
    # rebuilt actuator.
    actuator_plan: tuple[tuple[float, float, float], ...] = ()

    @property
    def num_joints(self) -> int:
        return len(self.joint_names)

    @property
    def file_format(self) -> str:
        return FORMATS[Path(self.model_file).suffix.lower()]


# ---------------------------------------------------------------- shipped arms

BAXTER_Q0 = [0.06, -1.0, 1.19, 1.94, -0.67, 1.03, -0.5]
SHIPPED: dict[str, RobotDescription] = {
    # Baxter's left arm, torso welded, hand and gripper lumped into one body
    # (models/baxter_left_arm.urdf); q0: the paper's (section IV-A).
    "baxter": RobotDescription(
        file="baxter_left_arm.urdf", base_link="torso",
        joints=[f"left_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")],
        end_frame="left_gripper", q0=BAXTER_Q0, name="baxter"),
    # A two-link revolute arm in a horizontal plane (section IV-D).
    "planar": RobotDescription(
        file="planar_two_link.urdf", base_link="base", joints=["joint1", "joint2"],
        end_frame="tip", q0=[0.0, 0.0], name="planar"),
    # KUKA LBR iiwa 14 (models/iiwa14.urdf, from Drake's models repository);
    # q0: elbow and wrist bent, the hand 0.6 m in front of the base.
    "iiwa14": RobotDescription(
        file="iiwa14.urdf", base_link="base", joints=[f"iiwa_joint_{i}" for i in range(1, 8)],
        end_frame="iiwa_link_ee", q0=[0.0, 0.6, 0.0, -1.2, 0.0, 1.0, 0.0], name="iiwa14"),
    # Franka Panda arm without gripper (models/panda_arm.urdf); q0: Franka's
    # "ready" pose.
    "panda": RobotDescription(
        file="panda_arm.urdf", base_link="panda_link0",
        joints=[f"panda_joint{i}" for i in range(1, 8)], end_frame="panda_link8",
        q0=[0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785], name="panda"),
}


def shipped_names() -> tuple[str, ...]:
    return tuple(sorted(SHIPPED))


# ---------------------------------------------------------------- resolution

def resolve_description(robot: str | RobotDescription, base_dir: str | Path | None = None
                        ) -> str | RobotDescription:
    """``robot`` with its relative ``file`` and ``packages`` folders made
    absolute against ``base_dir`` (default: the current directory). A
    shipped name is returned as it is. Not in place."""
    if isinstance(robot, str):
        return robot
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    out = dataclasses.replace(robot, packages=dict(robot.packages),
                              joints=list(robot.joints), q0=list(robot.q0),
                              contact_spheres=[dataclasses.replace(s, position=list(s.position))
                                               for s in robot.contact_spheres])
    if out.file and not Path(out.file).is_absolute():
        out.file = str((base / out.file).resolve())
    out.packages = {k: (v if Path(v).is_absolute() else str((base / v).resolve()))
                    for k, v in out.packages.items()}
    return out


def _shipped_description(name: str, where: str) -> RobotDescription:
    try:
        description = SHIPPED[name]
    except KeyError:
        raise ValueError(
            f"{where}.robot: unknown robot '{name}'; valid: {', '.join(shipped_names())}, "
            "or a mapping {file: ...}") from None
    try:
        path = model_path(description.file)
    except FileNotFoundError as e:
        raise ValueError(f"{where}.robot: {e} (robot '{name}')") from None
    return dataclasses.replace(description, file=str(path))


_CACHE: dict[tuple, RobotSpec] = {}


def _cache_key(robot, path: Path) -> tuple:
    try:
        stat = path.stat()
        version = (stat.st_mtime_ns, stat.st_size)
    except OSError:
        version = None
    return (repr(robot), str(path), version)


def robot_spec(robot: str | RobotDescription, where: str = "plant") -> RobotSpec:
    """The :class:`RobotSpec` of a shipped name or a description (see the
    module docstring); ValueError naming ``{where}.robot...`` on bad input."""
    if isinstance(robot, str):
        description = _shipped_description(robot, where)
        field_prefix = f"{where}.robot"
        fields = {k: field_prefix for k in ("file", "packages", "base_link", "joints",
                                            "end_frame", "q0", "contact_spheres")}
    else:
        description = resolve_description(robot)
        fields = {k: f"{where}.robot.{k}" for k in ("file", "packages", "base_link", "joints",
                                                     "end_frame", "q0", "contact_spheres")}
        if not description.file:
            raise ValueError(f"{where}.robot.file: must name a URDF or SDF model file")
    path = Path(description.file)
    key = _cache_key(robot, path)
    if key in _CACHE:
        return _CACHE[key]
    spec = _inspect(description, fields)
    _CACHE[key] = spec
    return spec


# ---------------------------------------------------------------- model text

def _check_file(description: RobotDescription, fields: dict) -> Path:
    path = Path(description.file)
    if path.suffix.lower() not in FORMATS:
        raise ValueError(
            f"{fields['file']}: '{path.name}' is not a model file Drake reads here; "
            f"use {' or '.join(FORMATS)}")
    if not path.is_file():
        raise ValueError(f"{fields['file']}: no such file: {path}")
    for name, folder in description.packages.items():
        if not Path(folder).is_dir():
            raise ValueError(f"{fields['packages']}.{name}: no such folder: {folder}")
    text = re.sub(r"<!--.*?-->", "", path.read_text(encoding="utf-8", errors="replace"),
                  flags=re.S)
    for package in sorted(set(_PACKAGE_URL.findall(text))):
        if package not in description.packages:
            raise ValueError(
                f"{fields['packages']}: the model refers to package://{package}/ but "
                f"packages has no entry '{package}' (give packages: {{{package}: <folder>}})")
    return path


def _xml_root(text: str) -> ET.Element:
    ET.register_namespace("drake", "http://drake.mit.edu")
    return ET.fromstring(text)


def _absolute_uris(root: ET.Element, folder: Path) -> None:
    """Relative mesh paths of a model parsed from a string (which has no
    folder) made absolute against the model file's ``folder``."""
    for element in root.iter():
        if element.tag == "mesh" and element.get("filename"):
            value = element.get("filename")
            if "://" not in value and not Path(value).is_absolute():
                element.set("filename", str(folder / value))
        if element.tag == "uri" and element.text:
            value = element.text.strip()
            if "://" not in value and not Path(value).is_absolute():
                element.text = str(folder / value)


def _scale_inertials(root: ET.Element, fmt: str, factor_of: dict[str, float]) -> None:
    """Multiplies each link's mass and rotational inertia (about its centre
    of mass, as both formats write it) by its factor; the centres of mass
    stay. URDF: ``<inertial><mass value>`` and ``<inertia ixx= ...>``; SDF:
    ``<inertial><mass>`` and ``<inertia><ixx>...``."""
    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    links = root.iter("link")
    for link in links:
        s = factor_of.get(link.get("name"))
        inertial = link.find("inertial")
        if s is None or inertial is None:
            continue
        mass = inertial.find("mass")
        inertia = inertial.find("inertia")
        if fmt == "urdf":
            if mass is not None:
                mass.set("value", repr(float(mass.get("value")) * s))
            if inertia is not None:
                for key in keys:
                    if inertia.get(key) is not None:
                        inertia.set(key, repr(float(inertia.get(key)) * s))
        else:
            if mass is not None and mass.text is not None:
                mass.text = repr(float(mass.text) * s)
            if inertia is not None:
                for key in keys:
                    element = inertia.find(key)
                    if element is not None and element.text is not None:
                        element.text = repr(float(element.text) * s)


def _drop_collisions(root: ET.Element) -> None:
    for link in root.iter("link"):
        for collision in link.findall("collision"):
            link.remove(collision)


def model_text(spec_or_path, fmt: str, *, scale_of: dict[str, float] | None = None,
               drop_collision: bool = False) -> str | None:
    """The model file's text with the link inertias scaled (``scale_of``:
    link name -> factor) and/or its collision geometry dropped, relative
    mesh paths made absolute; None when nothing changes (load the file)."""
    if not scale_of and not drop_collision:
        return None
    path = Path(spec_or_path)
    root = _xml_root(path.read_text(encoding="utf-8"))
    if scale_of:
        _scale_inertials(root, fmt, scale_of)
    if drop_collision:
        _drop_collisions(root)
    _absolute_uris(root, path.parent)
    return ET.tostring(root, encoding="unicode")


def file_effort_limits(path: Path, fmt: str) -> dict[str, float]:
    """Joint name -> the effort limit written in the file (inf: none)."""
    root = _xml_root(path.read_text(encoding="utf-8"))
    out = {}
    for joint in root.iter("joint"):
        name = joint.get("name")
        value = None
        if fmt == "urdf":
            limit = joint.find("limit")
            value = limit.get("effort") if limit is not None else None
        else:
            effort = joint.find("axis/limit/effort")
            value = effort.text if effort is not None else None
        try:
            limit_value = float(value) if value is not None else np.inf
        except ValueError:
            limit_value = np.inf
        out[name] = limit_value if limit_value > 0 else np.inf
    return out


# ---------------------------------------------------------------- parsing

def _first_line(error: Exception) -> str:
    text = str(error).strip()
    return text.splitlines()[0] if text else type(error).__name__


def _parse(plant: MultibodyPlant, spec_path: Path, packages, fmt: str, text: str | None,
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
        message = _first_line(e)
        if "MakeConvexHull" in message or "unsupported extension" in message:
            message += (f" (collision meshes must be {', '.join(CONTACT_MESH_FORMATS)}; or set "
                        "model_collision: false and declare contact_spheres)")
        raise ValueError(f"{file_field}: cannot load model file {spec_path}: {message}") from None
    if len(instances) != 1:
        raise ValueError(
            f"{file_field}: {spec_path} holds {len(instances)} models; it must hold one arm")
    return instances[0]


def _actuators(plant: MultibodyPlant, instance) -> list:
    """The model instance's actuators in index order (also before Finalize,
    when GetJointActuatorIndices(instance) lists none)."""
    return [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()
            if plant.get_joint_actuator(i).model_instance() == instance]


def _joints_by_child(plant: MultibodyPlant, instance) -> dict:
    out = {}
    for index in plant.GetJointIndices(instance):
        joint = plant.get_joint(index)
        out[joint.child_body().index()] = joint
    return out


def _path_to_base(plant, body, base, by_child) -> list:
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


def _lock_position(joint) -> float:
    lower = joint.position_lower_limits()
    upper = joint.position_upper_limits()
    if joint.num_positions() != 1:
        return 0.0
    return float(np.clip(0.0, lower[0], upper[0]))


def _inspect(description: RobotDescription, fields: dict) -> RobotSpec:
    path = _check_file(description, fields)
    fmt = FORMATS[path.suffix.lower()]
    packages = tuple(sorted(description.packages.items()))
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
    text = model_text(path, fmt, drop_collision=not description.model_collision)
    instance = _parse(plant, path, packages, fmt, text, fields["file"])
    model_name = plant.GetModelInstanceName(instance)
    by_child = _joints_by_child(plant, instance)
    world = plant.world_body()
    bodies = [plant.get_body(i) for i in plant.GetBodyIndices(instance)]

    # The base.
    base_welded_in_file = False
    if description.base_link:
        if not plant.HasBodyNamed(description.base_link, instance):
            raise ValueError(
                f"{fields['base_link']}: no body '{description.base_link}' in the model; "
                f"bodies: {', '.join(b.name() for b in bodies)}")
        base = plant.GetBodyByName(description.base_link, instance)
    else:
        roots = [b for b in bodies if b.index() not in by_child
                 or by_child[b.index()].parent_body().index() == world.index()]
        if len(roots) != 1:
            raise ValueError(
                f"{fields['base_link']}: the model has {len(roots)} root bodies "
                f"({', '.join(b.name() for b in roots)}); name the base")
        base = roots[0]
    parent_joint = by_child.get(base.index())
    if parent_joint is not None:
        if parent_joint.parent_body().index() != world.index():
            raise ValueError(
                f"{fields['base_link']}: '{base.name()}' is not the model's root: joint "
                f"'{parent_joint.name()}' connects it to '{parent_joint.parent_body().name()}'")
        if parent_joint.type_name() != "weld":
            raise ValueError(
                f"{fields['base_link']}: the model's joint '{parent_joint.name()}' to the world "
                f"is {parent_joint.type_name()}; the base must be fixed (a floating or movable "
                "base is not supported)")
        base_welded_in_file = True
    # Every body must hang below the base (one tree).
    for body in bodies:
        if _path_to_base(plant, body, base, by_child) is None:
            raise ValueError(
                f"{fields['base_link']}: body '{body.name()}' is not connected to the base "
                f"'{base.name()}' (a second root, or a floating body); the model must be one "
                "tree")

    # The end frame.
    if description.end_frame:
        if not plant.HasFrameNamed(description.end_frame, instance):
            raise ValueError(
                f"{fields['end_frame']}: no frame or body '{description.end_frame}' in the model")
        end_frame = plant.GetFrameByName(description.end_frame, instance)
        end_body = end_frame.body()
    else:
        parents = {j.parent_body().index() for j in by_child.values()}
        leaves = [b for b in bodies if b.index() not in parents]
        if len(leaves) != 1:
            raise ValueError(
                f"{fields['end_frame']}: the model has {len(leaves)} end bodies "
                f"({', '.join(b.name() for b in leaves)}); name the hand frame")
        end_body = leaves[0]
        end_frame = end_body.body_frame()
    chain = _path_to_base(plant, end_body, base, by_child)
    if chain is None:
        raise ValueError(
            f"{fields['end_frame']}: '{end_frame.name()}' is not below the base '{base.name()}'")

    # The joints.
    on_path = [j for j in chain if j.num_velocities() > 0]
    if description.joints:
        names = list(description.joints)
        if len(set(names)) != len(names):
            raise ValueError(f"{fields['joints']}: lists a joint twice: {names}")
        path_names = [j.name() for j in on_path]
        for i, name in enumerate(names):
            where = f"{fields['joints']}[{i}]" if fields["joints"].endswith(".joints") \
                else fields["joints"]
            if not plant.HasJointNamed(name, instance):
                raise ValueError(f"{where}: no joint '{name}' in the model")
            joint = plant.GetJointByName(name, instance)
            if joint.type_name() != "revolute":
                raise ValueError(
                    f"{where}: joint '{name}' is {joint.type_name()}; only revolute joints "
                    "are supported")
            if name not in path_names:
                raise ValueError(
                    f"{where}: joint '{name}' is not between the base '{base.name()}' and the "
                    f"end frame '{end_frame.name()}' (that path: {', '.join(path_names)})")
        ordered = [n for n in path_names if n in names]
        if ordered != names:
            raise ValueError(
                f"{fields['joints']}: must be in tree order from the base: {ordered}")
        selected = [plant.GetJointByName(n, instance) for n in names]
    else:
        selected = [j for j in on_path if j.type_name() == "revolute"]
        others = [j for j in on_path if j.type_name() != "revolute"]
        if others:
            raise ValueError(
                f"{fields['joints']}: joint '{others[0].name()}' between the base and the end "
                f"frame is {others[0].type_name()}; list the revolute joints to control")
        if not selected:
            raise ValueError(
                f"{fields['joints']}: no revolute joint between the base '{base.name()}' and "
                f"the end frame '{end_frame.name()}'")
    selected_names = [j.name() for j in selected]
    locked = tuple(
        (j.name(), _lock_position(j)) for j in (plant.get_joint(i)
                                                 for i in plant.GetJointIndices(instance))
        if j.num_velocities() > 0 and j.name() not in selected_names)
    for name, _ in locked:
        joint = plant.GetJointByName(name, instance)
        if joint.num_positions() > 1 or joint.type_name() not in ("revolute", "prismatic"):
            raise ValueError(
                f"{fields['joints']}: joint '{name}' ({joint.type_name()}) is not selected and "
                "cannot be locked; only revolute and prismatic joints can")

    # Actuators.
    actuators = _actuators(plant, instance)
    on_selected = [a for a in actuators if a.joint().name() in selected_names]
    keep = ([a.joint().name() for a in actuators] == selected_names)
    plan = ()
    if not keep:
        limits = file_effort_limits(path, fmt)
        by_joint = {a.joint().name(): a for a in on_selected}
        plan_list = []
        for name in selected_names:
            actuator = by_joint.get(name)
            if actuator is not None:
                plan_list.append((actuator.effort_limit(), actuator.default_gear_ratio(),
                                  actuator.default_rotor_inertia()))
            else:
                plan_list.append((limits.get(name, np.inf), 1.0, 0.0))
        plan = tuple(plan_list)

    # The end body (the payload's): the end frame's body, or, if that is a
    # massless marker, the nearest body with mass above it, at most up to
    # the body the last joint moves.
    payload_body = end_body
    while payload_body.default_mass() == 0 and \
            payload_body.index() != selected[-1].child_body().index():
        payload_body = by_child[payload_body.index()].parent_body()
    spec = RobotSpec(
        name=description.name or model_name, model_file=str(path), packages=packages,
        root_link=base.name(), joint_names=tuple(selected_names),
        end_body=payload_body.name(),
        end_frame=end_frame.name(), q0=(), description=description,
        base_welded_in_file=base_welded_in_file, locked_joints=locked,
        rebuild_actuators=not keep, actuator_plan=plan)
    for sphere_index, sphere in enumerate(description.contact_spheres):
        if not plant.HasBodyNamed(sphere.body, instance):
            raise ValueError(
                f"{fields['contact_spheres']}[{sphere_index}].body: no body '{sphere.body}' "
                "in the model")

    # Assemble as the simulation will, and read the facts.
    _assemble(plant, instance, spec, None)
    plant.Finalize()
    joints = [plant.GetJointByName(n, instance) for n in selected_names]
    for i, joint in enumerate(joints):
        if joint.velocity_start() != i or joint.position_start() != i:
            raise ValueError(
                f"{fields['joints']}: joint '{joint.name()}' is generalized coordinate "
                f"{joint.position_start()}, not {i}; the model's other joints must be locked")
    if plant.num_positions() != len(joints):
        raise ValueError(
            f"{fields['file']}: the assembled model has {plant.num_positions()} positions for "
            f"{len(joints)} joints (a floating body?)")
    lower = np.array([j.position_lower_limits()[0] for j in joints])
    upper = np.array([j.position_upper_limits()[0] for j in joints])
    velocity = np.array([j.velocity_upper_limits()[0] for j in joints])
    damping = np.array([j.default_damping() for j in joints])
    effort = np.array([plant.get_joint_actuator(i).effort_limit()
                       for i in plant.GetJointActuatorIndices(instance)])
    q0 = _initial_configuration(description.q0, lower, upper, selected_names, fields["q0"])
    return dataclasses.replace(
        spec, q0=_floats(q0), position_lower=_floats(lower), position_upper=_floats(upper),
        velocity_limits=_floats(velocity), effort_limits=_floats(effort),
        damping=_floats(damping))


def _floats(values) -> tuple[float, ...]:
    return tuple(float(x) for x in values)


def _initial_configuration(q0, lower, upper, names, field_name) -> np.ndarray:
    n = len(names)
    if not q0:
        return np.clip(np.zeros(n), lower, upper)
    if len(q0) != n:
        raise ValueError(f"{field_name}: needs {n} entries (one per joint), got {len(q0)}")
    q = np.asarray(q0, dtype=float)
    for i, name in enumerate(names):
        if not lower[i] <= q[i] <= upper[i]:
            raise ValueError(
                f"{field_name}: joint {name} (q0[{i}]) = {q[i]:g} rad is outside its limits "
                f"[{lower[i]:g}, {upper[i]:g}]")
    return q


def _assemble(plant: MultibodyPlant, instance, spec: RobotSpec, proximity) -> None:
    """Welds the base (unless the file does), locks the joints not
    selected, rebuilds the actuators if the spec says so and adds the
    declared contact spheres (``proximity``: their ProximityProperties;
    None: Drake's defaults)."""
    if not spec.base_welded_in_file:
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(spec.root_link, instance))
    for name, position in spec.locked_joints:
        joint = plant.GetJointByName(name, instance)
        for actuator in _actuators(plant, instance):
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
        for actuator in _actuators(plant, instance):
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
    by_child = _joints_by_child(plant, instance)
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
    instance = _parse(plant, Path(spec.model_file), spec.packages, spec.file_format, None,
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
    instance = _parse(plant, path, spec.packages, spec.file_format, text, f"{where}.robot")
    _assemble(plant, instance, spec, proximity)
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
