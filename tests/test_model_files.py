"""Checks of the robot model files in models/ (Drake loading and physics).

Every expected number is typed in here (from the Rethink Robotics
baxter_description URDF, or from closed-form formulas); nothing is read from
outside the repository.
"""

import math
import pathlib

import numpy as np
import pytest
from pydrake.geometry import Box, Capsule, Cylinder, Sphere
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import DiagramBuilder

MODELS = pathlib.Path(__file__).parents[1] / "models"
BAXTER = MODELS / "baxter_left_arm.urdf"
PLANAR = MODELS / "planar_two_link.urdf"

BAXTER_JOINTS = ["left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2"]
BAXTER_BODIES = [
    "left_upper_shoulder",
    "left_lower_shoulder",
    "left_upper_elbow",
    "left_lower_elbow",
    "left_upper_forearm",
    "left_lower_forearm",
    "left_wrist",
]
Q0 = np.array([0.06, -1.0, 1.19, 1.94, -0.67, 1.03, -0.5])


def _load(path, root):
    """Plant (continuous time) with the model's root welded to the world."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    Parser(plant).AddModels(str(path))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(root))
    plant.Finalize()
    diagram = builder.Build()
    return plant, scene_graph, diagram


@pytest.fixture(scope="module")
def baxter():
    plant, scene_graph, diagram = _load(BAXTER, "torso")
    return plant, scene_graph, diagram, diagram.CreateDefaultContext()


@pytest.fixture(scope="module")
def planar():
    plant, scene_graph, diagram = _load(PLANAR, "base")
    return plant, scene_graph, diagram, diagram.CreateDefaultContext()


def _com_inertia(body):
    """(mass, p_BoBcm_B, I_BBcm_B as 3x3) of a body's default spatial inertia."""
    M = body.default_spatial_inertia()
    com = M.get_com()
    return M.get_mass(), com, M.Shift(com).CalcRotationalInertia().CopyToFullMatrix3()


def _signed_distances(plant, scene_graph, diagram, context, q, max_distance=1.0):
    """Closest-point signed distances of all collision pairs Drake does not filter."""
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(plant_context, q)
    query = scene_graph.get_query_output_port().Eval(
        scene_graph.GetMyContextFromRoot(context))
    inspector = query.inspector()
    return [
        (r.distance, inspector.GetName(r.id_A), inspector.GetName(r.id_B))
        for r in query.ComputeSignedDistancePairwiseClosestPoints(max_distance)
    ]


def _collision_shapes_by_body(plant, scene_graph):
    inspector = scene_graph.model_inspector()
    out = {}
    for gid in inspector.GetAllGeometryIds():
        if inspector.GetProximityProperties(gid) is None:
            continue
        body = plant.GetBodyFromFrameId(inspector.GetFrameId(gid)).name()
        out.setdefault(body, []).append(type(inspector.GetShape(gid)))
    return out


# --------------------------------------------------------------------------
# Both files
# --------------------------------------------------------------------------

@pytest.mark.parametrize("path", [BAXTER, PLANAR])
def test_model_file_is_self_contained(path):
    text = path.read_text()
    # No meshes or other external files, and nothing from outside the repo.
    for forbidden in ("/work/shared", "package://", "<mesh", "filename="):
        assert forbidden not in text, forbidden


def test_baxter_license_ships_with_the_model():
    license_text = (MODELS / "LICENSE.baxter_description").read_text()
    assert "Copyright (c) 2013-2015, Rethink Robotics" in license_text


# --------------------------------------------------------------------------
# Baxter left arm
# --------------------------------------------------------------------------

def test_baxter_structure(baxter):
    plant = baxter[0]
    assert plant.num_positions() == 7
    assert plant.num_velocities() == 7
    assert plant.num_actuators() == 7
    moving = [plant.get_joint(i) for i in plant.GetJointIndices()
              if plant.get_joint(i).num_velocities() > 0]
    assert [j.name() for j in moving] == BAXTER_JOINTS
    assert [j.velocity_start() for j in moving] == list(range(7))
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()]
    assert [a.joint().name() for a in actuators] == BAXTER_JOINTS
    assert [a.name() for a in actuators] == [n + "_motor" for n in BAXTER_JOINTS]
    # Actuation input index k drives velocity k.
    B = plant.MakeActuationMatrix()
    np.testing.assert_array_equal(B, np.eye(7))


def test_baxter_effort_limits(baxter):
    plant = baxter[0]
    # Project values (the reference URDF has 50 for left_s1; see the model file).
    expected = [50.0, 100.0, 50.0, 50.0, 15.0, 15.0, 15.0]
    got = [plant.GetJointActuatorByName(n + "_motor").effort_limit() for n in BAXTER_JOINTS]
    assert got == expected


def test_baxter_joint_limits_and_damping(baxter):
    plant = baxter[0]
    # From the reference URDF <limit lower upper velocity>.
    lower = [-1.70167993878, -2.147, -3.05417993878, -0.05, -3.059, -1.57079632679, -3.059]
    upper = [1.70167993878, 1.047, 3.05417993878, 2.618, 3.059, 2.094, 3.059]
    velocity = [1.5, 1.5, 1.5, 1.5, 4.0, 4.0, 4.0]
    for k, name in enumerate(BAXTER_JOINTS):
        joint = plant.GetJointByName(name)
        assert joint.default_damping() == pytest.approx(0.7)
        assert joint.position_lower_limits()[0] == pytest.approx(lower[k])
        assert joint.position_upper_limits()[0] == pytest.approx(upper[k])
        assert joint.velocity_upper_limits()[0] == pytest.approx(velocity[k])
        assert joint.velocity_lower_limits()[0] == pytest.approx(-velocity[k])


# Reference <inertial> of the seven arm links:
# name: (mass, com xyz, (ixx, iyy, izz, ixy, ixz, iyz)), all in the link frame.
REFERENCE_LINKS = {
    "left_upper_shoulder": (5.70044, (0.01783, 0.00086, 0.19127),
        (0.04709102262, 0.03766976455, 0.03595988478, 0.00012787556, 0.00614870039, 0.00078086899)),
    "left_lower_shoulder": (3.22698, (0.06845, 0.00269, -0.00529),
        (0.01175209419, 0.0278859752, 0.02078749298,
         -0.00030096398, 0.00207675762, -0.00018821993)),
    "left_upper_elbow": (4.31272, (-0.00276, 0.00132, 0.18086),
        (0.02661733557, 0.02844355207, 0.01248008322, 0.00029270634, 0.00392189887, 0.0010838933)),
    "left_lower_elbow": (2.07206, (0.02611, 0.00159, -0.01117),
        (0.00711582686, 0.01318227876, 0.00926852064, 0.00036036173, 0.0007459496, -0.00019663418)),
    "left_upper_forearm": (2.24665, (-0.00168, 0.0046, 0.13952),
        (0.01667742825, 0.01675457264, 0.0037463115, 0.00018403705, 0.00018657629, -0.00064732352)),
    "left_lower_forearm": (1.60979, (0.06041, 0.00697, 0.006),
        (0.00387607152, 0.00700537914, 0.0055275524,
         -0.00044384784, -0.00021115038, 0.00015348067)),
    "left_wrist": (0.35093, (0.00198, 0.00125, 0.01855),
        (0.00025289155, 0.0002688601, 0.0003074118, 0.00000575311, -0.00000159345, -0.00000519818)),
}


def _tensor(ixx, iyy, izz, ixy, ixz, iyz):
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


@pytest.mark.parametrize("name", BAXTER_BODIES)
def test_baxter_link_inertials_match_reference(baxter, name):
    plant = baxter[0]
    mass, com, inertia = _com_inertia(plant.GetBodyByName(name))
    ref_mass, ref_com, ref_inertia = REFERENCE_LINKS[name]
    assert mass == pytest.approx(ref_mass, abs=1e-12)
    np.testing.assert_allclose(com, ref_com, atol=1e-12)
    np.testing.assert_allclose(inertia, _tensor(*ref_inertia), atol=1e-12)


def test_baxter_total_moving_mass(baxter):
    plant = baxter[0]
    total = sum(plant.GetBodyByName(n).default_mass() for n in BAXTER_BODIES + ["left_hand"])
    # Reference masses: seven arm links 5.70044 + 3.22698 + 4.31272 + 2.07206
    # + 2.24665 + 1.60979 + 0.35093 = 19.51957 kg; end body = left_hand_link
    # 0.19125 + left_gripper_base_link 0.3 + 2 fingers 0.02 + 2 finger tips 0.01
    # = 0.55125 kg. (The 1e-4 kg dummy frame links of the reference are dropped.)
    assert total == pytest.approx(20.07082, abs=1e-9)
    assert plant.GetBodyByName("left_gripper").default_mass() == 0.0


# Parts lumped into left_hand, from the reference (positions of each part's
# COM in the left_hand_link frame with the prismatic finger joints at 0):
HAND_PARTS = {
    "left_hand_link": (0.19125, (0.01093, 0.00042, -0.01532)),
    "left_gripper_base_link": (0.3, (0.0, 0.0, 0.025)),      # joint z 0.025
    "l_gripper_l_finger": (0.02, (0.0, -0.0015, 0.045)),     # + (0, -0.0015, 0.02)
    "l_gripper_r_finger": (0.02, (0.0, 0.0015, 0.045)),      # + (0, 0.0015, 0.02)
    "l_gripper_l_finger_tip": (0.01, (0.0, 0.01575, 0.1577)),   # + (0, 0.01725, 0.1127)
    "l_gripper_r_finger_tip": (0.01, (0.0, -0.01575, 0.1577)),  # + (0, -0.01725, 0.1127)
}


def test_baxter_end_body_mass_and_com(baxter):
    plant = baxter[0]
    mass, com, _ = _com_inertia(plant.GetBodyByName("left_hand"))
    masses = np.array([m for m, _ in HAND_PARTS.values()])
    positions = np.array([p for _, p in HAND_PARTS.values()])
    assert mass == pytest.approx(0.55125, abs=1e-12)
    assert mass == pytest.approx(masses.sum(), abs=1e-12)
    np.testing.assert_allclose(com, masses @ positions / masses.sum(), atol=1e-10)
    np.testing.assert_allclose(com, [0.003792040816, 0.0001457142857, 0.01727718821], atol=1e-10)


def test_baxter_end_body_inertia(baxter):
    """Inertia of left_hand about its COM, in the left_hand frame.

    left_hand_link keeps its reference inertia; the gripper parts' placeholder
    inertias (0.01 kg*m^2 per finger part, 2e-8 for the base) are replaced by
    uniform solids of their reference collision primitives (see the comment in
    the model file). Recomputed here from those primitives.
    """
    plant = baxter[0]
    mass, com, inertia = _com_inertia(plant.GetBodyByName("left_hand"))

    def box(m, a, b, c):
        return m / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])

    r, h = 0.029, 0.1  # gripper base cylinder, axis along the hand y axis
    i_perp = 0.3 * (3 * r * r + h * h) / 12
    base = np.diag([i_perp, 0.3 * r * r / 2, i_perp])
    own = {
        "left_hand_link": _tensor(0.00017588, 0.00021166377, 0.00023745397,
                                  0.00000147073, 0.0000243633, 0.00000172689),
        "left_gripper_base_link": base,
        "l_gripper_l_finger": box(0.02, 0.01, 0.0135, 0.1127),
        "l_gripper_r_finger": box(0.02, 0.01, 0.0135, 0.1127),
        "l_gripper_l_finger_tip": box(0.01, 0.042, 0.0065, 0.037),
        "l_gripper_r_finger_tip": box(0.01, 0.042, 0.0065, 0.037),
    }
    expected = np.zeros((3, 3))
    for name, (m, p) in HAND_PARTS.items():
        d = np.asarray(p) - com
        expected += own[name] + m * (d @ d * np.eye(3) - np.outer(d, d))
    np.testing.assert_allclose(inertia, expected, atol=1e-12)
    np.testing.assert_allclose(
        inertia,
        _tensor(0.001185549328, 0.001046851155, 0.0005744744242,
                8.973734286e-07, 9.250323984e-05, 4.345259143e-06),
        atol=1e-12)


def test_baxter_frames(baxter):
    plant, _, diagram, context = baxter
    plant_context = plant.GetMyMutableContextFromRoot(context)
    X_HG = plant.GetFrameByName("left_gripper").CalcPose(
        plant_context, plant.GetFrameByName("left_hand"))
    np.testing.assert_allclose(X_HG.translation(), [0, 0, 0.1577], atol=1e-12)
    X_WH = plant.GetFrameByName("left_hand").CalcPose(
        plant_context, plant.GetFrameByName("left_wrist"))
    np.testing.assert_allclose(X_WH.translation(), [0, 0, 0.11355], atol=1e-12)
    # Gripper endpoint in the torso frame, from the reference URDF's kinematic
    # chain (torso -> ... -> left_gripper) evaluated at q = 0 and q = Q0.
    torso = plant.GetFrameByName("torso")
    for q, p_expected in ((np.zeros(7), [0.9089723296, 1.1039755779, 0.320976]),
                          (Q0, [-0.0013796665, 0.7761221208, 0.1137002706])):
        plant.SetPositions(plant_context, q)
        p = plant.GetFrameByName("left_gripper").CalcPose(plant_context, torso).translation()
        np.testing.assert_allclose(p, p_expected, atol=1e-9)


def test_baxter_mass_matrix_spd(baxter):
    plant, _, diagram, context = baxter
    plant_context = plant.GetMyMutableContextFromRoot(context)
    rng = np.random.default_rng(0)
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    for q in [np.zeros(7), Q0] + [lower + (upper - lower) * rng.random(7) for _ in range(5)]:
        plant.SetPositions(plant_context, q)
        M = plant.CalcMassMatrix(plant_context)
        np.testing.assert_allclose(M, M.T, atol=1e-14)
        assert np.linalg.eigvalsh(M).min() > 1e-4


def test_baxter_collision_geometry(baxter):
    plant, scene_graph, _, _ = baxter
    shapes = _collision_shapes_by_body(plant, scene_graph)
    assert set(shapes) == {"left_upper_forearm", "left_lower_forearm", "left_wrist", "left_hand"}
    allowed = (Box, Capsule, Cylinder, Sphere)
    assert all(issubclass(s, allowed) for v in shapes.values() for s in v)


@pytest.mark.parametrize("q", [np.zeros(7), Q0], ids=["q_zero", "q0"])
def test_baxter_no_self_collision(baxter, q):
    distances = _signed_distances(*baxter, q)
    # The three unfiltered pairs of bodies are upper_forearm-wrist,
    # upper_forearm-hand and lower_forearm-hand (7 geometry pairs).
    assert len(distances) == 7
    assert min(d for d, _, _ in distances) > 0.03, sorted(distances)


# --------------------------------------------------------------------------
# Planar two-link arm (parameters are an assumption; see the model file)
# --------------------------------------------------------------------------

M1, M2, L1, L2 = 2.00, 0.85, 0.35, 0.31
LC1, LC2 = L1 / 2, L2 / 2
I1, I2 = M1 * L1**2 / 12, M2 * L2**2 / 12  # izz about the COM (uniform slender links)


def test_planar_structure(planar):
    plant = planar[0]
    assert plant.num_positions() == 2
    assert plant.num_velocities() == 2
    assert plant.num_actuators() == 2
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()]
    assert [a.joint().name() for a in actuators] == ["joint1", "joint2"]
    assert [a.effort_limit() for a in actuators] == [100.0, 100.0]
    np.testing.assert_array_equal(plant.MakeActuationMatrix(), np.eye(2))
    for k, name in enumerate(["joint1", "joint2"]):
        joint = plant.GetJointByName(name)
        assert joint.velocity_start() == k
        assert joint.default_damping() == 0.0
        np.testing.assert_array_equal(joint.revolute_axis(), [0, 0, 1])
        assert np.isinf(joint.position_lower_limits()[0]) and joint.position_lower_limits()[0] < 0
        assert np.isinf(joint.position_upper_limits()[0]) and joint.position_upper_limits()[0] > 0


def test_planar_inertials(planar):
    plant = planar[0]
    for name, m, l, izz in (("link1", M1, L1, I1), ("link2", M2, L2, I2)):
        mass, com, inertia = _com_inertia(plant.GetBodyByName(name))
        assert mass == pytest.approx(m, abs=1e-12)
        np.testing.assert_allclose(com, [l / 2, 0, 0], atol=1e-12)
        assert inertia[2, 2] == pytest.approx(izz, rel=1e-12)
    assert plant.GetBodyByName("tip").default_mass() == 0.0


@pytest.mark.parametrize("q2", [0.0, 0.4, math.pi / 2, 2.0, math.pi, -1.3])
def test_planar_mass_matrix_closed_form(planar, q2):
    plant, _, diagram, context = planar
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(plant_context, [0.7, q2])
    M = plant.CalcMassMatrix(plant_context)
    c2 = math.cos(q2)
    m11 = I1 + I2 + M1 * LC1**2 + M2 * (L1**2 + LC2**2 + 2 * L1 * LC2 * c2)
    m12 = I2 + M2 * (LC2**2 + L1 * LC2 * c2)
    m22 = I2 + M2 * LC2**2
    np.testing.assert_allclose(M, [[m11, m12], [m12, m22]], atol=1e-12)
    assert np.linalg.eigvalsh(M).min() > 0


def test_planar_gravity_and_tip(planar):
    plant, _, diagram, context = planar
    plant_context = plant.GetMyMutableContextFromRoot(context)
    for q1, q2 in ((0.0, 0.0), (0.3, -1.1), (2.5, 2.0)):
        plant.SetPositions(plant_context, [q1, q2])
        np.testing.assert_allclose(plant.CalcGravityGeneralizedForces(plant_context), 0, atol=1e-12)
        p = plant.GetFrameByName("tip").CalcPoseInWorld(plant_context).translation()
        np.testing.assert_allclose(
            p, [L1 * math.cos(q1) + L2 * math.cos(q1 + q2),
                L1 * math.sin(q1) + L2 * math.sin(q1 + q2), 0.0], atol=1e-12)


def test_planar_collision_geometry(planar):
    plant, scene_graph, _, _ = planar
    shapes = _collision_shapes_by_body(plant, scene_graph)
    assert set(shapes) == {"link2"}
    assert sorted(s.__name__ for s in shapes["link2"]) == ["Capsule", "Sphere"]


# --------------------------------------------------------------------------
# KUKA LBR iiwa 14 and Franka Panda (from Drake's RobotLocomotion/models)
# --------------------------------------------------------------------------

IIWA = MODELS / "iiwa14.urdf"
PANDA = MODELS / "panda_arm.urdf"


@pytest.mark.parametrize("path, base, q, mass, tau_g", [
    # The reference numbers (pydrake 1.51.1, visuals and collisions
    # stripped): total mass and Drake's gravity generalized force tau_g.
    (IIWA, "base", 0.5, 30.61, [0.0, 29.2, 2.69, 0.42, -0.21, 0.40, 0.0]),
    (PANDA, "panda_link0", 0.0, 17.99, [0.0, 3.48, 0.0, 3.45, 0.0, -1.30, 0.0]),
])
def test_published_mass_and_gravity(path, base, q, mass, tau_g):
    plant, _, diagram = _load(path, base)
    context = plant.GetMyMutableContextFromRoot(diagram.CreateDefaultContext())
    plant.SetPositions(context, np.full(7, q))
    total = sum(plant.get_body(BodyIndex(i)).default_mass() for i in range(1, plant.num_bodies()))
    assert total == pytest.approx(mass, abs=1e-9)
    # To the reference's three significant digits.
    np.testing.assert_allclose(plant.CalcGravityGeneralizedForces(context), tau_g, rtol=1e-3,
                               atol=0.006)
    assert plant.num_actuators() == 7


@pytest.mark.parametrize("path, licence, words", [
    (IIWA, "LICENSE.iiwa_description", "Robert Krug & Todor Stoyanov"),
    (PANDA, "LICENSE.franka_description", "Apache License"),
])
def test_new_arm_files_are_self_contained_and_licensed(path, licence, words):
    text = path.read_text()
    body = text[text.index("<robot"):]
    for forbidden in ("package://", "<mesh", "filename="):
        assert forbidden not in body, forbidden
    assert "DEVIATION" in text and "RobotLocomotion/models" in text
    assert words in (MODELS / licence).read_text()
