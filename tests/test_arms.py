"""Any arm from a URDF or SDF file (plant.robot): the shipped arms through
the generic path, a user's 3-joint arm written here, the iiwa 14 and Panda
closed loops, link_mass_scale on an SDF, and every bad description."""

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import SpatialInertia

from drake_admittance.common.resources import model_path
from drake_admittance.config.scenario_file import dump_scenario, load_scenario, read_scenario_file
from drake_admittance.plant.nominal_model import NominalModel
from drake_admittance.plant.robot_model import RobotDescription, robot_spec
from drake_admittance.plant.robot_plant import PlantConfig, make_nominal_plant

from cli_helpers import one_line, run_main

RNG = np.random.default_rng(27)
SCENARIOS = Path(__file__).parents[1] / "scenarios"

# name -> (file, base, joints, effort limits, lower and upper position limits
# of joints 1 and 4, damping), typed in from the model files.
SHIPPED = {
    "baxter": ("baxter_left_arm.urdf", "torso", 7, [50, 100, 50, 50, 15, 15, 15],
               (-1.70167993878, 1.70167993878, -0.05, 2.618), 0.7),
    "planar": ("planar_two_link.urdf", "base", 2, [100, 100], None, 0.0),
    "iiwa14": ("iiwa14.urdf", "base", 7, [320, 320, 176, 176, 110, 40, 40],
               (-2.96705972839, 2.96705972839, -2.09439510239, 2.09439510239), 0.5),
    "panda": ("panda_arm.urdf", "panda_link0", 7, [87, 87, 87, 87, 12, 12, 12],
              (-2.8973, 2.8973, -3.0718, -0.0698), 0.0),
}


def _direct_plant(path, base) -> MultibodyPlant:
    plant = MultibodyPlant(0.0)
    Parser(plant).AddModels(str(path))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(base))
    plant.Finalize()
    return plant


@pytest.mark.parametrize("name", list(SHIPPED))
def test_shipped_arm_loads_through_the_generic_path(name):
    file, base, n, effort, limits, damping = SHIPPED[name]
    spec = robot_spec(name)
    assert spec.num_joints == n and spec.root_link == base
    assert Path(spec.model_file) == model_path(file)
    model = NominalModel(make_nominal_plant(PlantConfig(robot=name)), spec)
    direct = _direct_plant(model_path(file), base)
    context = direct.CreateDefaultContext()
    for _ in range(5):
        q = RNG.uniform(-1.5, 1.5, n)
        direct.SetPositions(context, q)
        M = direct.CalcMassMatrix(context)
        np.testing.assert_allclose(model.mass_matrix(q), M, rtol=0, atol=1e-12)
        np.testing.assert_allclose(model.gravity(q), -direct.CalcGravityGeneralizedForces(context),
                                   rtol=0, atol=1e-12)
    # One actuator per joint, in joint order, at the file's effort limits.
    assert model.plant.num_actuators() == n
    assert list(spec.effort_limits) == effort
    assert np.all(model.damping == damping) and np.all(np.array(spec.damping) == damping)
    if limits is not None:
        assert (spec.position_lower[0], spec.position_upper[0],
                spec.position_lower[3], spec.position_upper[3]) == limits
    lower, upper = np.array(spec.position_lower), np.array(spec.position_upper)
    assert np.all(lower <= spec.q0) and np.all(np.array(spec.q0) <= upper)


# ---------------------------------------------------------------- a user's arm

ARM_URDF = """<?xml version="1.0"?>
<robot name="arm3">
  <link name="base">
    <inertial><mass value="2.0"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><cylinder radius="0.06" length="0.1"/></geometry></visual>
  </link>
  <link name="link1">
    <inertial><origin xyz="0 0 0.1"/><mass value="1.5"/>
      <inertia ixx="0.006" iyy="0.006" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.04" length="0.2"/></geometry>
    </visual>
  </link>
  <link name="link2">
    <inertial><origin xyz="0.15 0 0"/><mass value="1.2"/>
      <inertia ixx="0.001" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.15 0 0"/><geometry><box size="0.3 0.05 0.05"/></geometry>
    </collision>
  </link>
  <link name="link3">
    <inertial><origin xyz="0.125 0 0"/><mass value="0.8"/>
      <inertia ixx="0.0005" iyy="0.005" izz="0.005" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.25 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="40" velocity="2"/><dynamics damping="0.2"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="40" velocity="2"/><dynamics damping="0.2"/></joint>
  <joint name="j3" type="revolute"><parent link="link2"/><child link="link3"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="20" velocity="2"/><dynamics damping="0.1"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="link3"/><child link="tool"/>
    <origin xyz="0.25 0 0"/></joint>
</robot>
"""


def _rpy_xyz(element):
    origin = element.find("origin")
    if origin is None:
        return "0 0 0", "0 0 0"
    return origin.get("xyz", "0 0 0"), origin.get("rpy", "0 0 0")


def urdf_to_sdf(text: str) -> str:
    """A kinematically and inertially equal SDF of a URDF's links and
    joints (no geometry, no transmissions): each joint placed relative to
    its parent link, each child link at its joint's frame."""
    root = ET.fromstring(text)
    out = ['<?xml version="1.0"?>', '<sdf version="1.9">', f'<model name="{root.get("name")}">']
    parents = {}
    for joint in root.findall("joint"):
        parents[joint.find("child").get("link")] = joint.get("name")
    for link in root.findall("link"):
        name = link.get("name")
        pose = (f'<pose relative_to="{parents[name]}">0 0 0 0 0 0</pose>'
                if name in parents else "")
        inertial = link.find("inertial")
        # A link without <inertial> is massless in URDF, 1 kg in SDF.
        body = ("<inertial><mass>0</mass><inertia><ixx>0</ixx><iyy>0</iyy><izz>0</izz>"
                "</inertia></inertial>")
        if inertial is not None:
            xyz, rpy = _rpy_xyz(inertial)
            i = inertial.find("inertia")
            terms = "".join(f"<{k}>{i.get(k, '0')}</{k}>"
                            for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"))
            body = (f"<inertial><pose>{xyz} {rpy}</pose>"
                    f"<mass>{inertial.find('mass').get('value')}</mass>"
                    f"<inertia>{terms}</inertia></inertial>")
        out.append(f'<link name="{name}">{pose}{body}</link>')
    for joint in root.findall("joint"):
        xyz, rpy = _rpy_xyz(joint)
        parent, child = joint.find("parent").get("link"), joint.find("child").get("link")
        kind = joint.get("type")
        axis = ""
        if kind == "revolute":
            limit, dynamics = joint.find("limit"), joint.find("dynamics")
            damping = dynamics.get("damping", "0") if dynamics is not None else "0"
            axis = (f"<axis><xyz>{joint.find('axis').get('xyz')}</xyz><limit>"
                    f"<lower>{limit.get('lower')}</lower><upper>{limit.get('upper')}</upper>"
                    f"<effort>{limit.get('effort')}</effort>"
                    f"<velocity>{limit.get('velocity')}</velocity></limit>"
                    f"<dynamics><damping>{damping}</damping></dynamics></axis>")
        out.append(f'<joint name="{joint.get("name")}" type="{kind}">'
                   f'<pose relative_to="{parent}">{xyz} {rpy}</pose>'
                   f"<parent>{parent}</parent><child>{child}</child>{axis}</joint>")
    out += ["</model>", "</sdf>"]
    return "\n".join(out)


USER_SCENARIO = """\
arm:
  description: "a user's arm, generic gains (one entry per list: every joint)"
  trajectory:
    offset: [0.0]
    terms: [{amplitude: [0.3], frequency: [1.0], phase: [0.0]}]
  control_period: 0.001
  controller: !AdaptiveNNConfig
    K: [10.0]
    K_v: [2.0]
    K_s: [1.0]
    robust_term: boundary_layer
    boundary_width: [0.2]
    rbf: {num_nodes: 5}
  observer: !MomentumObserverConfig {K_p: [5.0]}
  saturation: {enabled: false, tau_min: [-40.0], tau_max: [40.0]}
  gravity_compensation: true
  external_torque: !ConstantTorque {value: [0.5], t_on: 1.0, t_off: 2.0}
  final_time: 3.0
  transient: 0.5
  figures: []
"""


@pytest.fixture(scope="module")
def user_arm(tmp_path_factory):
    d = tmp_path_factory.mktemp("arm")
    (d / "arm3.urdf").write_text(ARM_URDF)
    (d / "arm3.sdf").write_text(urdf_to_sdf(ARM_URDF))
    (d / "arm.yaml").write_text(USER_SCENARIO)
    return d


def _log(out):
    with np.load(out / "log.npz") as log:
        return {k: log[k] for k in log.files}


@pytest.mark.parametrize("file", ["arm3.urdf", "arm3.sdf"])
def test_user_arm_runs_tracks_and_the_observer_recovers_a_torque_pulse(user_arm, file):
    out = user_arm / f"out_{file}"
    code, err = run_main(["run", user_arm / "arm.yaml", "--scenario-text",
                          f"{{plant: {{robot: {{file: {user_arm / file}, end_frame: tool}}}}}}",
                          "--out", out, "--no-figures"])
    assert code == 0, err
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["joint_names"] == ["j1", "j2", "j3"] and metrics["robot"] == "arm3"
    # Tracking of the 0.3 sin t sinusoid on every joint after 0.5 s.
    assert max(metrics["tracking_error"]["rms"]) < 5e-3
    # The observer against the ideal first-order response to the 0.5 N·m
    # pulse (1 s to 2 s): tau_hat = 0.5 (1 - exp(-K_p (t - 1))), K_p = 5,
    # then its decay after 2 s; within 2 % of the pulse (the 1 kHz
    # observer's held terms and the model's own residual).
    log = _log(out)
    t, tau_hat = log["t"], log["tau_ext_hat"]
    ideal = np.where(t < 1.0, 0.0, 0.5 * (1.0 - np.exp(-5.0 * (t - 1.0))))
    after = t >= 2.0
    ideal[after] = 0.5 * (1.0 - math.exp(-5.0)) * np.exp(-5.0 * (t[after] - 2.0))
    error = np.abs(tau_hat - ideal[:, None]).max()
    assert error < 0.01, error
    # The spec read from the SDF and the URDF is the same arm.
    spec = robot_spec(RobotDescription(file=str(user_arm / file), end_frame="tool"))
    assert spec.effort_limits == (40.0, 40.0, 20.0) and spec.damping == (0.2, 0.2, 0.1)


def test_user_arm_defaults_base_joints_end_frame_and_q0(user_arm):
    spec = robot_spec(RobotDescription(file=str(user_arm / "arm3.urdf")))
    assert spec.root_link == "base" and spec.end_frame == "tool" and spec.end_body == "link3"
    assert spec.joint_names == ("j1", "j2", "j3") and spec.q0 == (0.0, 0.0, 0.0)
    # No transmissions: one actuator per joint, rebuilt at the <limit effort>.
    assert spec.rebuild_actuators and spec.effort_limits == (40.0, 40.0, 20.0)


def test_a_joint_left_out_is_locked(user_arm):
    spec = robot_spec(RobotDescription(file=str(user_arm / "arm3.urdf"), joints=["j1", "j2"]))
    assert spec.joint_names == ("j1", "j2") and spec.locked_joints == (("j3", 0.0),)
    plant = make_nominal_plant(PlantConfig(robot=spec.description))
    assert plant.num_positions() == 2 and plant.num_actuators() == 2


# ---------------------------------------------------------------- iiwa 14 and Panda

@pytest.mark.parametrize("arm", ["iiwa14", "panda"])
def test_nn_tracks_on_the_new_arms(arm, tmp_path):
    code, err = run_main(["run", arm, "--scenario-name", f"{arm}_nn_tracking", "--scenario-text",
                          "{final_time: 3.0}", "--out", tmp_path / "out", "--no-figures"])
    assert code == 0, err
    rms = json.loads((tmp_path / "out" / "metrics.json").read_text())["tracking_error"]["rms"]
    # Joint 1 tracks 0.5 sin t to a few mrad after the 1 s transient (Baxter:
    # 1.4 mrad); the held joints stay within 1 mrad.
    assert rms[0] < 5e-3 and max(rms[1:]) < 1e-3, rms


@pytest.mark.parametrize("arm", ["iiwa14", "panda"])
def test_wall_contact_force_is_lower_with_admittance(arm, tmp_path):
    peaks = {}
    for variant in ("admittance", "tracking"):
        out = tmp_path / variant
        code, err = run_main(["run", arm, "--scenario-name", f"{arm}_wall_{variant}",
                              "--scenario-text", "{final_time: 5.0}", "--out", out,
                              "--no-figures"])
        assert code == 0, err
        peaks[variant] = json.loads((out / "metrics.json").read_text())[
            "contact_force"]["peak_norm"]
    # The hand touches the box at 3.7 s; by 5 s the tracking variant presses
    # on it at several times the admittance variant's force.
    assert peaks["admittance"] > 1.0
    assert peaks["tracking"] > 2.0 * peaks["admittance"], peaks


def _rounded(x: float) -> float:
    return float(f"{x:.2g}")


@pytest.mark.parametrize("arm", ["iiwa14", "panda"])
def test_gains_follow_the_stated_rule(arm):
    """K_v_j = max(1, 5 rad/s x D_jj(q0)), to two digits (docs/robots.md)."""
    _, scenario = load_scenario(arm, f"{arm}_nn_tracking")
    model = NominalModel(make_nominal_plant(scenario.plant), robot_spec(arm))
    D = model.mass_matrix(np.array(robot_spec(arm).q0))
    assert scenario.controller.K_v == [max(1.0, _rounded(5.0 * d)) for d in np.diag(D)]
    assert list(scenario.q0[1:]) == list(robot_spec(arm).q0[1:])


def test_the_arms_comparison_members_equal_their_originals():
    arms = read_scenario_file(SCENARIOS / "arms_admittance.yaml")
    assert arms.comparisons["arms_admittance"].scenarios == [
        "arms_baxter_admittance", "arms_iiwa14_admittance", "arms_panda_admittance"]
    for member, (file, name) in {
            "arms_baxter_admittance": ("baxter_admittance", "baxter_admittance"),
            "arms_iiwa14_admittance": ("iiwa14", "iiwa14_admittance"),
            "arms_panda_admittance": ("panda", "panda_admittance")}.items():
        copy = arms.load(member)
        _, original = load_scenario(file, name)
        copy.description = original.description
        assert dump_scenario(copy, "x") == dump_scenario(original, "x"), member


# ---------------------------------------------------------------- link_mass_scale on an SDF

def test_link_mass_scale_on_the_iiwa_as_sdf(tmp_path):
    sdf = tmp_path / "iiwa14.sdf"
    sdf.write_text(urdf_to_sdf(model_path("iiwa14.urdf").read_text()))
    description = RobotDescription(file=str(sdf), base_link="base", end_frame="iiwa_link_7")
    spec = robot_spec(description)
    assert spec.num_joints == 7 and spec.effort_limits == (320, 320, 176, 176, 110, 40, 40)
    scale = [0.8, 1.2, 0.9, 1.1, 1.05, 0.85, 1.15]
    scaled = make_nominal_plant(PlantConfig(robot=description, link_mass_scale=scale))
    # Expected: the unscaled plant with each moving link's mass and its
    # rotational inertia about its centre of mass scaled (centre of mass kept),
    # set in the context. Links 1..7 are the children of joints 1..7.
    plain = make_nominal_plant(PlantConfig(robot=description))
    context = plain.CreateDefaultContext()
    for k in range(7):
        body = plain.GetBodyByName(f"iiwa_link_{k + 1}")
        M = body.default_spatial_inertia()
        body.SetSpatialInertiaInBodyFrame(context, SpatialInertia(
            scale[k] * M.get_mass(), M.get_com(), M.get_unit_inertia()))
    scaled_context = scaled.CreateDefaultContext()
    for _ in range(5):
        q = RNG.uniform(-1.5, 1.5, 7)
        plain.SetPositions(context, q)
        scaled.SetPositions(scaled_context, q)
        np.testing.assert_allclose(scaled.CalcMassMatrix(scaled_context),
                                   plain.CalcMassMatrix(context), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(scaled.CalcGravityGeneralizedForces(scaled_context),
                                   plain.CalcGravityGeneralizedForces(context),
                                   rtol=1e-12, atol=1e-12)


# ---------------------------------------------------------------- bad input

PRISMATIC_ARM = ARM_URDF.replace('<joint name="j3" type="revolute">',
                                 '<joint name="j3" type="prismatic">')
FLOATING_ARM = ARM_URDF.replace(
    '<link name="tool"/>', '<link name="tool"/><link name="world"/>'
    '<joint name="float" type="floating"><parent link="world"/><child link="base"/></joint>')
PACKAGE_ARM = ARM_URDF.replace(
    '<box size="0.3 0.05 0.05"/>', '<mesh filename="package://my_arm/meshes/link2.obj"/>')
NO_EFFORT_ARM = ARM_URDF.replace('effort="20" ', "")
STL_ARM = ARM_URDF.replace('<box size="0.3 0.05 0.05"/>', '<mesh filename="link2.stl"/>')


def _robot(**fields) -> str:
    return "{plant: {robot: " + yaml.safe_dump(fields, default_flow_style=True).strip() + "}}"


BAD = [
    ("missing", lambda d: _robot(file=str(d / "nope.urdf")), "plant.robot.file: no such file"),
    ("unparsable", lambda d: _robot(file=str(d / "broken.urdf")),
     "plant.robot.file: cannot load model file"),
    ("base", lambda d: _robot(file=str(d / "arm3.urdf"), base_link="torso"),
     "plant.robot.base_link: no body 'torso'"),
    ("end frame", lambda d: _robot(file=str(d / "arm3.urdf"), end_frame="gripper"),
     "plant.robot.end_frame: no frame or body 'gripper'"),
    ("unknown joint", lambda d: _robot(file=str(d / "arm3.urdf"), joints=["j1", "j9"]),
     "plant.robot.joints[1]: no joint 'j9'"),
    ("prismatic", lambda d: _robot(file=str(d / "prismatic.urdf"), joints=["j1", "j2", "j3"]),
     "plant.robot.joints[2]: joint 'j3' is prismatic"),
    ("off the path", lambda d: _robot(file=str(d / "arm3.urdf"), end_frame="link2",
                                      joints=["j1", "j2", "j3"]),
     "plant.robot.joints[2]: joint 'j3' is not between the base"),
    ("tree order", lambda d: _robot(file=str(d / "arm3.urdf"), joints=["j2", "j1"]),
     "plant.robot.joints: must be in tree order"),
    ("floating base", lambda d: _robot(file=str(d / "floating.urdf")),
     "plant.robot.base_link: the model's joint 'float' to the world is"),
    ("q0 length", lambda d: _robot(file=str(d / "arm3.urdf"), q0=[0.0, 0.0]),
     "plant.robot.q0: needs 3 entries"),
    ("q0 limits", lambda d: _robot(file=str(d / "arm3.urdf"), q0=[0.0, 0.0, 3.0]),
     "plant.robot.q0: joint j3 (q0[2]) = 3 rad is outside its limits"),
    ("package", lambda d: _robot(file=str(d / "package.urdf")),
     "plant.robot.packages: the model refers to package://my_arm/"),
    ("package folder", lambda d: _robot(file=str(d / "package.urdf"),
                                        packages={"my_arm": str(d / "nowhere")}),
     "plant.robot.packages.my_arm: no such folder"),
    ("mesh format", lambda d: _robot(file=str(d / "stl.urdf")),
     "plant.robot.file: cannot load model file"),
    ("no effort limit", lambda d: "{plant: {robot: {file: " + str(d / "no_effort.urdf")
     + "}}, saturation: {tau_min: [-.inf], tau_max: [.inf]}}",
     "plant.robot: joint 'j3' has no effort limit in the model file"),
    ("unknown key", lambda d: _robot(flie="arm3.urdf"), "plant.robot.flie: unknown key"),
    ("unknown name", lambda d: "{plant: {robot: ur5}}", "plant.robot: must be one of baxter"),
    ("link_mass_scale", lambda d: "{plant: {robot: {file: " + str(d / "arm3.urdf")
     + "}, link_mass_scale: [1.0, 1.0]}}", "plant.link_mass_scale: needs 1 or 3 entries"),
    ("per-joint list", lambda d: "{plant: {robot: {file: " + str(d / "arm3.urdf")
     + "}}, controller: {K_v: [1.0, 2.0]}}", "controller.K_v: needs 1 or 3 entries"),
]


@pytest.fixture(scope="module")
def bad_files(user_arm):
    (user_arm / "broken.urdf").write_text("<robot name='x'><link name='a'>")
    (user_arm / "prismatic.urdf").write_text(PRISMATIC_ARM)
    (user_arm / "floating.urdf").write_text(FLOATING_ARM)
    (user_arm / "package.urdf").write_text(PACKAGE_ARM)
    (user_arm / "stl.urdf").write_text(STL_ARM)
    (user_arm / "no_effort.urdf").write_text(NO_EFFORT_ARM)
    (user_arm / "link2.stl").write_text("solid x\nendsolid x\n")
    return user_arm


@pytest.mark.parametrize("case,text,expected", BAD, ids=[c[0] for c in BAD])
def test_bad_robot_input_is_one_line_naming_the_field(bad_files, case, text, expected):
    code, err = run_main(["run", bad_files / "arm.yaml", "--scenario-text", text(bad_files),
                          "--out", bad_files / "bad_out", "--no-figures"])
    assert code == 2, err
    line = one_line(err)
    assert f"--scenario-text: {expected}" in line, line
    if case == "mesh format":
        assert "link2.stl" in line and ".obj" in line


# ---------------------------------------------------------------- files that travel with a task

OBJ = ("mtllib link.mtl\nv 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\n"
       "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")


def test_robot_files_travel_and_materialize(tmp_path):
    from drake_admittance.plant.robot_files import (
        materialize_scenario_robots,
        robot_files,
        scenario_robot_files,
    )

    src = tmp_path / "driver"
    (src / "arm" / "meshes").mkdir(parents=True)
    (src / "pkg" / "meshes").mkdir(parents=True)
    for folder in (src / "arm" / "meshes", src / "pkg" / "meshes"):
        (folder / "link.obj").write_text(OBJ)
        (folder / "link.mtl").write_text("newmtl a\nKd 1 1 1\n")
    text = ARM_URDF.replace('<box size="0.3 0.05 0.05"/>', '<mesh filename="meshes/link.obj"/>')
    text = text.replace('<sphere radius="0.03"/>',
                        '<mesh filename="package://my_arm/meshes/link.obj"/>')
    (src / "arm" / "arm3.urdf").write_text(text)
    description = RobotDescription(file=str(src / "arm" / "arm3.urdf"),
                                   packages={"my_arm": str(src / "pkg")})
    files = robot_files(description)
    assert sorted(files) == ["model/arm3.urdf", "model/meshes/link.mtl", "model/meshes/link.obj",
                             "packages/my_arm/meshes/link.mtl", "packages/my_arm/meshes/link.obj"]
    assert robot_files("iiwa14") == {}
    _, scenario = load_scenario(SCENARIOS / "iiwa14.yaml", "iiwa14_nn_tracking")
    scenario.plant.robot = description
    files = scenario_robot_files(scenario)
    # The worker: another folder, the driver's gone.
    import shutil
    shutil.rmtree(src)
    materialize_scenario_robots(scenario, files, tmp_path / "worker")
    spec = robot_spec(scenario.plant.robot)
    assert spec.joint_names == ("j1", "j2", "j3")
    assert spec.model_file == str(tmp_path / "worker" / "model" / "arm3.urdf")
    make_nominal_plant(PlantConfig(robot=scenario.plant.robot))


def test_the_bring_your_own_arm_example_runs(tmp_path):
    """docs/robots.md's complete example, as written there (1 s)."""
    import re

    text = (Path(__file__).parents[1] / "docs" / "robots.md").read_text()
    (tmp_path / "arm3.urdf").write_text(re.search(r"```xml\n(.*?)```", text, re.S).group(1))
    (tmp_path / "arm3.yaml").write_text(
        re.search(r"```yaml\n(arm3_admittance:.*?)```", text, re.S).group(1))
    code, err = run_main(["run", tmp_path / "arm3.yaml", "--scenario-text",
                          "{final_time: 1.5, external_torque: !ConstantTorque {t_on: 0.5}}",
                          "--out", tmp_path / "out", "--no-figures"])
    assert code == 0 and "warning" not in err, err
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    # The 0.5 N·m push on joint 1 bends q_r by up to about 0.5 / K_d = 0.025 rad.
    assert 0.005 < metrics["desired_deviation"]["max_abs"][0] < 0.03
