"""The robot description of a scenario (``plant.robot``): a shipped name
or a :class:`RobotDescription` of any fixed-base arm in a URDF or SDF file,
and the :class:`RobotSpec` that ``robot_model.robot_spec`` reads from it.
See ``robot_model`` for the rules."""

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from drake_admittance.common.validation import require_count, require_positive

# Model formats and Drake's parser names for them.
FORMATS = {".urdf": "urdf", ".sdf": "sdf"}
# Mesh formats Drake uses for contact (their convex hull in point contact).
CONTACT_MESH_FORMATS = (".obj", ".vtk", ".gltf")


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
    """Any fixed-base arm from a URDF or SDF model file, written as a mapping
    at ``plant.robot`` instead of a shipped name (docs/robots.md)."""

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

    # Everything that needs the model is checked by robot_spec, which
    # PlantConfig.check calls.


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
