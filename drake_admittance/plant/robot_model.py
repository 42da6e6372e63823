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
from pathlib import Path

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from drake_admittance.common.resources import model_path
from drake_admittance.plant.model_assembly import (  # noqa: F401 (re-exported)
    add_robot_model,
    assemble,
    check_effort_limits,
    joints_by_child,
    lock_position,
    model_actuators,
    parse_model,
    path_to_base,
)
from drake_admittance.plant.model_text import (
    check_model_file,
    file_effort_limits,
    model_text,
)
from drake_admittance.plant.robot_description import (  # noqa: F401 (re-exported)
    FORMATS,
    SHIPPED,
    ContactSphere,
    RobotDescription,
    RobotSpec,
    resolve_description,
    shipped_names,
)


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


class _Model:
    """A parsed model (in a scratch plant with a SceneGraph) and the field
    names its errors are reported under."""

    def __init__(self, description: RobotDescription, fields: dict):
        self.fields = fields
        self.path = check_model_file(description, fields)
        self.fmt = FORMATS[self.path.suffix.lower()]
        self.packages = tuple(sorted(description.packages.items()))
        builder = DiagramBuilder()
        self.plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
        text = model_text(self.path, self.fmt, drop_collision=not description.model_collision)
        self.instance = parse_model(self.plant, self.path, self.packages, self.fmt, text,
                                    fields["file"])
        self.by_child = joints_by_child(self.plant, self.instance)
        self.bodies = [self.plant.get_body(i) for i in self.plant.GetBodyIndices(self.instance)]

    def error(self, key: str, what: str) -> ValueError:
        return ValueError(f"{self.fields[key]}: {what}")

    def base(self, name: str):
        """(the base body, whether the file welds it to the world)."""
        plant, world = self.plant, self.plant.world_body()
        if name:
            if not plant.HasBodyNamed(name, self.instance):
                raise self.error("base_link", f"no body '{name}' in the model; bodies: "
                                 f"{', '.join(b.name() for b in self.bodies)}")
            base = plant.GetBodyByName(name, self.instance)
        else:
            roots = [b for b in self.bodies if b.index() not in self.by_child
                     or self.by_child[b.index()].parent_body().index() == world.index()]
            if len(roots) != 1:
                raise self.error("base_link", f"the model has {len(roots)} root bodies "
                                 f"({', '.join(b.name() for b in roots)}); name the base")
            base = roots[0]
        welded = False
        parent_joint = self.by_child.get(base.index())
        if parent_joint is not None:
            if parent_joint.parent_body().index() != world.index():
                raise self.error(
                    "base_link", f"'{base.name()}' is not the model's root: joint "
                    f"'{parent_joint.name()}' connects it to "
                    f"'{parent_joint.parent_body().name()}'")
            if parent_joint.type_name() != "weld":
                raise self.error(
                    "base_link", f"the model's joint '{parent_joint.name()}' to the world is "
                    f"{parent_joint.type_name()}; the base must be fixed (a floating or "
                    "movable base is not supported)")
            welded = True
        for body in self.bodies:
            if path_to_base(plant, body, base, self.by_child) is None:
                raise self.error(
                    "base_link", f"body '{body.name()}' is not connected to the base "
                    f"'{base.name()}' (a second root, or a floating body); the model must be "
                    "one tree")
        return base, welded

    def end(self, name: str, base):
        """(the end frame, its body, the joints from the base to it)."""
        plant = self.plant
        if name:
            if not plant.HasFrameNamed(name, self.instance):
                raise self.error("end_frame", f"no frame or body '{name}' in the model")
            frame = plant.GetFrameByName(name, self.instance)
            body = frame.body()
        else:
            parents = {j.parent_body().index() for j in self.by_child.values()}
            leaves = [b for b in self.bodies if b.index() not in parents]
            if len(leaves) != 1:
                raise self.error("end_frame", f"the model has {len(leaves)} end bodies "
                                 f"({', '.join(b.name() for b in leaves)}); name the hand "
                                 "frame")
            body = leaves[0]
            frame = body.body_frame()
        chain = path_to_base(plant, body, base, self.by_child)
        if chain is None:
            raise self.error("end_frame",
                             f"'{frame.name()}' is not below the base '{base.name()}'")
        return frame, body, chain

    def joints(self, names: list[str], chain, base, frame) -> list:
        """The selected joints (``names``, or the revolute joints of the chain)."""
        on_path = [j for j in chain if j.num_velocities() > 0]
        path_names = [j.name() for j in on_path]
        between = f"between the base '{base.name()}' and the end frame '{frame.name()}'"
        if not names:
            others = [j for j in on_path if j.type_name() != "revolute"]
            if others:
                raise self.error("joints", f"joint '{others[0].name()}' {between} is "
                                 f"{others[0].type_name()}; list the revolute joints to control")
            if not on_path:
                raise self.error("joints", f"no revolute joint {between}")
            return on_path
        if len(set(names)) != len(names):
            raise self.error("joints", f"lists a joint twice: {list(names)}")
        for i, name in enumerate(names):
            key = self.fields["joints"]
            where = f"{key}[{i}]" if key.endswith(".joints") else key
            if not self.plant.HasJointNamed(name, self.instance):
                raise ValueError(f"{where}: no joint '{name}' in the model")
            joint = self.plant.GetJointByName(name, self.instance)
            if joint.type_name() != "revolute":
                raise ValueError(f"{where}: joint '{name}' is {joint.type_name()}; only "
                                 "revolute joints are supported")
            if name not in path_names:
                raise ValueError(f"{where}: joint '{name}' is not {between} (that path: "
                                 f"{', '.join(path_names)})")
        ordered = [n for n in path_names if n in names]
        if ordered != list(names):
            raise self.error("joints", f"must be in tree order from the base: {ordered}")
        return [self.plant.GetJointByName(n, self.instance) for n in names]

    def locked(self, selected_names: list[str]) -> tuple[tuple[str, float], ...]:
        """The movable joints not selected, with the position they are locked at."""
        joints = [self.plant.get_joint(i) for i in self.plant.GetJointIndices(self.instance)]
        out = []
        for joint in joints:
            if joint.num_velocities() == 0 or joint.name() in selected_names:
                continue
            if joint.num_positions() > 1 or joint.type_name() not in ("revolute", "prismatic"):
                raise self.error(
                    "joints", f"joint '{joint.name()}' ({joint.type_name()}) is not selected "
                    "and cannot be locked; only revolute and prismatic joints can")
            out.append((joint.name(), lock_position(joint)))
        return tuple(out)

    def actuators(self, selected_names: list[str]):
        """(whether the model's actuators are rebuilt, the rebuilt ones' plan)."""
        actuators = model_actuators(self.plant, self.instance)
        if [a.joint().name() for a in actuators] == selected_names:
            return False, ()
        limits = file_effort_limits(self.path, self.fmt)
        by_joint = {a.joint().name(): a for a in actuators}
        plan = []
        for name in selected_names:
            actuator = by_joint.get(name)
            if actuator is not None:
                plan.append((actuator.effort_limit(), actuator.default_gear_ratio(),
                             actuator.default_rotor_inertia()))
            else:
                plan.append((limits.get(name, np.inf), 1.0, 0.0))
        return True, tuple(plan)

    def payload_body(self, end_body, last_joint):
        """The end frame's body, or, if that is a massless marker, the
        nearest body with mass above it, at most up to the body the last
        joint moves (the payload's body)."""
        body = end_body
        while body.default_mass() == 0 and body.index() != last_joint.child_body().index():
            body = self.by_child[body.index()].parent_body()
        return body


def _inspect(description: RobotDescription, fields: dict) -> RobotSpec:
    model = _Model(description, fields)
    base, welded = model.base(description.base_link)
    frame, end_body, chain = model.end(description.end_frame, base)
    selected = model.joints(list(description.joints), chain, base, frame)
    names = [j.name() for j in selected]
    rebuild, plan = model.actuators(names)
    for k, sphere in enumerate(description.contact_spheres):
        if not model.plant.HasBodyNamed(sphere.body, model.instance):
            raise model.error("contact_spheres",
                              f"[{k}].body: no body '{sphere.body}' in the model")
    spec = RobotSpec(
        name=description.name or model.plant.GetModelInstanceName(model.instance),
        model_file=str(model.path), packages=model.packages, root_link=base.name(),
        joint_names=tuple(names),
        end_body=model.payload_body(end_body, selected[-1]).name(), end_frame=frame.name(),
        q0=(), description=description, base_welded_in_file=welded,
        locked_joints=model.locked(names), rebuild_actuators=rebuild, actuator_plan=plan)
    return _read_facts(model, spec, fields)


def _read_facts(model: _Model, spec: RobotSpec, fields: dict) -> RobotSpec:
    """``spec`` with the limits, damping and q0 of the model assembled as
    the simulation will assemble it."""
    plant, instance = model.plant, model.instance
    assemble(plant, instance, spec, None)
    plant.Finalize()
    joints = [plant.GetJointByName(n, instance) for n in spec.joint_names]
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
    effort = [plant.get_joint_actuator(i).effort_limit()
              for i in plant.GetJointActuatorIndices(instance)]
    q0 = _initial_configuration(spec.description.q0, lower, upper, spec.joint_names,
                                fields["q0"])
    return dataclasses.replace(
        spec, q0=_floats(q0), position_lower=_floats(lower), position_upper=_floats(upper),
        velocity_limits=_floats(j.velocity_upper_limits()[0] for j in joints),
        effort_limits=_floats(effort), damping=_floats(j.default_damping() for j in joints))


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
