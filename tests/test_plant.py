"""The simulated plant: dynamics, energy, contact and the ground-truth port."""

import numpy as np
import pytest
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_admittance.common.resources import model_path
from drake_admittance.plant.contact_force import RobotContactForce
from drake_admittance.plant.robot_plant import (
    BAXTER,
    ContactConfig,
    ObstacleConfig,
    PlantConfig,
    add_robot_plant,
    make_nominal_plant,
)

RNG = np.random.default_rng(7)


def build(config: PlantConfig, actuation=None):
    builder = DiagramBuilder()
    handles = add_robot_plant(builder, config)
    n = handles.spec.num_joints
    torque = builder.AddSystem(ConstantVectorSource(np.zeros(n) if actuation is None
                                                    else np.asarray(actuation)))
    builder.Connect(torque.get_output_port(),
                    handles.plant.get_actuation_input_port(handles.model_instance))
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(n)))
    builder.Connect(zero.get_output_port(), handles.applied_torque_input)
    builder.ExportOutput(handles.tau_ext_output, "tau_ext")
    return builder.Build(), handles


def test_model_files_are_package_data():
    assert model_path("baxter_left_arm.urdf").is_file()
    assert model_path("planar_two_link.urdf").is_file()
    with pytest.raises(FileNotFoundError, match="no_such.urdf"):
        model_path("no_such.urdf")


@pytest.mark.parametrize("robot", ["baxter", "planar"])
def test_mass_matrix_symmetric_positive_definite(robot):
    plant = make_nominal_plant(PlantConfig(robot=robot))
    context = plant.CreateDefaultContext()
    for _ in range(20):
        plant.SetPositions(context, RNG.uniform(-2, 2, plant.num_positions()))
        M = plant.CalcMassMatrix(context)
        np.testing.assert_allclose(M, M.T, atol=1e-12)
        assert np.linalg.eigvalsh(M).min() > 0


def test_effort_limits_removed_and_joint_order():
    diagram, handles = build(PlantConfig())
    plant = handles.plant
    for index in plant.GetJointActuatorIndices(handles.model_instance):
        assert plant.get_joint_actuator(index).effort_limit() == np.inf
    names = [plant.get_joint(plant.get_joint_actuator(i).joint().index()).name()
             for i in plant.GetJointActuatorIndices(handles.model_instance)]
    assert tuple(names) == BAXTER.joint_names
    # A torque far beyond the file's 15 N·m wrist limit reaches the joint.
    big = np.zeros(7)
    big[6] = 100.0
    diagram, handles = build(PlantConfig(), actuation=big)
    context = diagram.CreateDefaultContext()
    plant_context = handles.plant.GetMyMutableContextFromRoot(context)
    applied = handles.plant.get_net_actuation_output_port().Eval(plant_context)
    assert applied[6] == pytest.approx(100.0)


def test_gravity_torque_on_s1_at_paper_q0():
    """Holding torque G = −τ_g on s1 at q0, against the statics of the
    links' centres of mass: G_s1 = −a · Σ (p_Ci − p_J) × m_i g."""
    plant = make_nominal_plant(PlantConfig())
    context = plant.CreateDefaultContext()
    q0 = np.array(BAXTER.q0)
    plant.SetPositions(context, q0)
    G = -plant.CalcGravityGeneralizedForces(context)
    joint = plant.GetJointByName("left_s1")
    X_WJ = joint.frame_on_child().CalcPoseInWorld(context)
    axis_W = X_WJ.rotation() @ joint.revolute_axis()
    g_W = np.array([0.0, 0.0, -9.81])
    moment = np.zeros(3)
    distal = plant.GetBodiesKinematicallyAffectedBy([joint.index()])
    for body_index in distal:
        body = plant.get_body(body_index)
        m = body.get_mass(context)
        p_WC = body.EvalPoseInWorld(context).multiply(
            body.CalcCenterOfMassInBodyFrame(context))
        moment += np.cross(p_WC - X_WJ.translation(), m * g_W)
    expected = -axis_W @ moment
    assert G[1] == pytest.approx(expected, rel=1e-9)
    # The arm reaches forward: gravity pulls it down (toward positive s1), so
    # the holding torque is negative, of the order of 20 kg · 9.81 · 0.12 m.
    assert G[1] < 0
    assert 15.0 < abs(G[1]) < 35.0


def simulator_at_q0(config: PlantConfig, accuracy: float):
    """A Simulator of the unactuated plant started at the paper's q0."""
    diagram, handles = build(config)
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_target_accuracy(accuracy)
    context = simulator.get_mutable_context()
    plant_context = handles.plant.GetMyMutableContextFromRoot(context)
    handles.plant.SetPositions(plant_context, np.array(BAXTER.q0))
    return diagram, handles, simulator, context, plant_context


def energy(plant, plant_context):
    return plant.CalcKineticEnergy(plant_context) + plant.CalcPotentialEnergy(plant_context)


def test_unactuated_arm_falls_and_loses_energy():
    _, handles, simulator, _, plant_context = simulator_at_q0(PlantConfig(), 1e-7)
    plant = handles.plant
    q0 = np.array(BAXTER.q0)
    energies = [energy(plant, plant_context)]
    dissipated = 0.0
    t_prev = 0.0
    v_prev_sq = 0.0
    for t in np.linspace(0.01, 1.0, 100):
        simulator.AdvanceTo(t)
        v = plant.GetVelocities(plant_context)
        # Trapezoidal estimate of the damping work ∫ 0.7 |q̇|² dt.
        dissipated += 0.5 * 0.7 * (v_prev_sq + v @ v) * (t - t_prev)
        t_prev, v_prev_sq = t, v @ v
        energies.append(energy(plant, plant_context))
    energies = np.array(energies)
    q = plant.GetPositions(plant_context)
    assert q[1] - q0[1] > 0.1  # the shoulder drops
    assert np.all(np.diff(energies) <= 1e-6)
    loss = energies[0] - energies[-1]
    assert loss > 0.1
    assert loss == pytest.approx(dissipated, rel=0.02)


def hand_over_box_config():
    # At q0 the gripper tip is at about (0.0, 0.776, 0.114) in the world,
    # pointing down; the box top is 2.4 cm below it.
    return PlantConfig(
        obstacle=ObstacleConfig(size=[0.3, 0.3, 0.1], position=[0.0, 0.776, 0.04]),
        contact=ContactConfig(point_stiffness=2.0e4, hunt_crossley_dissipation=5.0),
    )


def test_contact_force_sign_body_and_generalized_force():
    diagram, handles, simulator, context, plant_context = simulator_at_q0(
        hand_over_box_config(), 1e-6)
    plant = handles.plant
    # The hand lands on the box after about 0.08 s and rests on it at 0.2 s.
    simulator.AdvanceTo(0.2)
    results = plant.get_contact_results_output_port().Eval(plant_context)
    assert results.num_point_pair_contacts() > 0
    hand = plant.GetBodyByName("left_hand").index()
    world = plant.world_body().index()
    tau_expected = np.zeros(7)
    f_expected = np.zeros(3)
    touched = set()
    for k in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(k)
        # contact_force() is the force on body B at the contact point.
        if info.bodyB_index() == world:
            body_index, f_W = info.bodyA_index(), -info.contact_force()
        else:
            assert info.bodyA_index() == world
            body_index, f_W = info.bodyB_index(), info.contact_force()
        touched.add(body_index)
        body = plant.get_body(body_index)
        p_BoC_B = body.EvalPoseInWorld(plant_context).inverse().multiply(info.contact_point())
        J = plant.CalcJacobianTranslationalVelocity(
            plant_context, JacobianWrtVariable.kV, body.body_frame(), p_BoC_B,
            plant.world_frame(), plant.world_frame())
        tau_expected += J.T @ f_W
        f_expected += f_W
        # The box top pushes the robot up.
        assert f_W[2] > 0
    assert touched == {hand}
    # RobotContactForce (the logged contact force) is the net force on the robot.
    summing = RobotContactForce(plant)
    summing_context = summing.CreateDefaultContext()
    summing.get_input_port().FixValue(summing_context, results)
    np.testing.assert_allclose(summing.get_output_port().Eval(summing_context), f_expected,
                               rtol=1e-12, atol=1e-12)
    tau_port = diagram.GetOutputPort("tau_ext").Eval(context)
    np.testing.assert_allclose(tau_port, tau_expected, rtol=1e-9, atol=1e-9)
    assert np.abs(tau_port).max() > 1.0


def test_rejects_bad_plant_config():
    with pytest.raises(ValueError, match="robot"):
        make_nominal_plant(PlantConfig(robot="ur5"))
    with pytest.raises(ValueError, match=r"^plant\.obstacle\.size: must be > 0"):
        PlantConfig(obstacle=ObstacleConfig(size=[0.1, -0.1, 0.1])).validate()
    with pytest.raises(ValueError, match=r"^plant\.contact\.point_stiffness: must be > 0"):
        PlantConfig(contact=ContactConfig(point_stiffness=0.0)).validate()
    with pytest.raises(ValueError,
                       match=r"^plant\.robot: must be one of baxter, iiwa14, panda, planar"):
        PlantConfig(robot="ur5").validate()


def test_payload_changes_simulated_but_not_nominal_model():
    heavy = make_nominal_plant(PlantConfig(payload_mass=1.0))
    light = make_nominal_plant(PlantConfig())
    c_h, c_l = heavy.CreateDefaultContext(), light.CreateDefaultContext()
    heavy.SetPositions(c_h, np.array(BAXTER.q0))
    light.SetPositions(c_l, np.array(BAXTER.q0))
    g_h = -heavy.CalcGravityGeneralizedForces(c_h)
    g_l = -light.CalcGravityGeneralizedForces(c_l)
    # One more kilogram at the hand adds its weight's moment about s1.
    assert abs(g_h[1]) > abs(g_l[1]) + 1.0


def test_contact_parameters_reach_every_collision_geometry():
    contact = ContactConfig(point_stiffness=3.0e4, hunt_crossley_dissipation=2.0,
                            static_friction=0.7, dynamic_friction=0.4)
    builder = DiagramBuilder()
    handles = add_robot_plant(builder, PlantConfig(
        contact=contact, obstacle=ObstacleConfig(position=[1.0, 1.0, 1.0])))
    inspector = handles.scene_graph.model_inspector()
    plant = handles.plant
    bodies = [plant.get_body(i) for i in plant.GetBodyIndices(handles.model_instance)]
    geometries = [g for b in bodies for g in plant.GetCollisionGeometriesForBody(b)]
    geometries += plant.GetCollisionGeometriesForBody(plant.world_body())
    assert len(geometries) > 4
    for geometry in geometries:
        props = inspector.GetProximityProperties(geometry)
        friction = props.GetProperty("material", "coulomb_friction")
        assert friction.static_friction() == 0.7
        assert friction.dynamic_friction() == 0.4
        # Each geometry has twice the pair stiffness (series combination).
        assert props.GetProperty("material", "point_contact_stiffness") == 6.0e4
        assert props.GetProperty("material", "hunt_crossley_dissipation") == 2.0


def test_without_obstacle_no_geometry_enters_the_contact_query():
    from pydrake.geometry import Role

    for obstacle in (None, ObstacleConfig(position=[1.0, 1.0, 1.0])):
        builder = DiagramBuilder()
        handles = add_robot_plant(builder, PlantConfig(obstacle=obstacle))
        inspector = handles.scene_graph.model_inspector()
        proximity = inspector.GetAllGeometryIds(Role.kProximity)
        if obstacle is None:
            assert proximity == []
        else:
            assert len(proximity) > 4 and len(inspector.GetCollisionCandidates()) > 0


# ---------------------------------------------------------------- link_mass_scale


def _nominal_terms(robot: str, scale: list[float], q: np.ndarray):
    from drake_admittance.plant.nominal_model import NominalModel
    from drake_admittance.plant.robot_plant import robot_spec

    spec = robot_spec(robot)
    model = NominalModel(make_nominal_plant(PlantConfig(robot=robot, link_mass_scale=scale)),
                         spec)
    return model.mass_matrix(q), model.gravity(q)


@pytest.mark.parametrize("robot", ["planar", "baxter"])
def test_link_mass_scale_scalar_scales_mass_matrix_and_gravity(robot):
    n = 2 if robot == "planar" else 7
    q = RNG.uniform(-1.0, 1.0, n)
    M1, g1 = _nominal_terms(robot, [1.0], q)
    M, g = _nominal_terms(robot, [1.37], q)
    # Every link's spatial inertia scales by s, so M and g are s times theirs.
    np.testing.assert_allclose(M, 1.37 * M1, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(g, 1.37 * g1, rtol=1e-12, atol=1e-14)
    assert np.abs(M - M1).max() > 0.1 * np.abs(M1).max()


def test_link_mass_scale_per_joint_is_a_sum_of_link_contributions():
    # M(q) and g(q) are linear in the link inertias: with M_k the contribution
    # of the link joint k moves, M(s) = sum_k s_k M_k, and M_k = M(1 + e_k) - M(1).
    q = RNG.uniform(-1.0, 1.0, 7)
    s = np.array([0.8, 1.2, 0.9, 1.1, 1.05, 0.85, 1.15])
    M1, g1 = _nominal_terms("baxter", [1.0], q)
    M, g = _nominal_terms("baxter", list(s), q)
    M_sum, g_sum = np.zeros_like(M1), np.zeros_like(g1)
    for k in range(7):
        e = np.ones(7)
        e[k] = 2.0
        M_k, g_k = _nominal_terms("baxter", list(e), q)
        # The link joint k moves has a Jacobian with columns 0..k only.
        np.testing.assert_allclose((M_k - M1)[k + 1:, :], 0.0, atol=1e-12)
        M_sum += s[k] * (M_k - M1)
        g_sum += s[k] * (g_k - g1)
    np.testing.assert_allclose(M, M_sum, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(g, g_sum, rtol=1e-10, atol=1e-12)


def test_link_mass_scale_first_planar_link_closed_form():
    # Link 1 of the planar arm (m1 = 2 kg, centre of mass at 0.175 m, I_zz =
    # 0.0204167 kg*m^2 about it) only adds I_zz + m1 c1^2 to D_11.
    q = np.array([0.4, -0.7])
    M1, _ = _nominal_terms("planar", [1.0, 1.0], q)
    M, _ = _nominal_terms("planar", [1.5, 1.0], q)
    expected = np.zeros((2, 2))
    expected[0, 0] = 0.5 * (0.02041666666666667 + 2.0 * 0.175**2)
    np.testing.assert_allclose(M - M1, expected, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("scale, what", [([0.0], "> 0"), ([1.0, 1.0, 1.0], "1 or 2 entries")])
def test_link_mass_scale_rejects_bad_values(scale, what):
    with pytest.raises(ValueError, match=r"nominal_plant\.link_mass_scale"):
        PlantConfig(robot="planar", link_mass_scale=scale).validate("nominal_plant")
