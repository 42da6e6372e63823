"""The task-space admittance — wrench estimate, Cartesian model,
differential-IK mapping, and the wall scenario."""


import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_admittance.common.validation import validate_config
from drake_admittance.config.scenario_file import (
    apply_override,
    load_scenario,
    resolve_scenario_path,
)
from drake_admittance.diagram.build import build_diagram
from drake_admittance.diagram.simulate import simulate
from drake_admittance.plant.robot_plant import BAXTER, PlantConfig, make_nominal_plant
from drake_admittance.runs.derived import postprocess
from drake_admittance.systems.trajectory import SinusoidTerm, SinusoidTrajectory, TrajectoryConfig
from drake_admittance.task_space.admittance import (
    DesiredPose,
    TaskSpaceAdmittance,
    TaskSpaceAdmittanceConfig,
    rotation_vector,
)
from drake_admittance.task_space.chain import make_task_space_admittance
from drake_admittance.task_space.differential_ik import DifferentialIKReference
from drake_admittance.task_space.wrench_estimate import WrenchEstimator, damping_schedule

from cli_helpers import run_main

FRAME = BAXTER.end_frame
Q0 = np.array(BAXTER.q0)
SCENARIO_FILE = "baxter_wall_contact"
TASK_SPACE = "baxter_task_space_admittance"


@pytest.fixture(scope="module")
def plant():
    return make_nominal_plant(PlantConfig())


def fk(plant, q):
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    X = plant.GetFrameByName(FRAME).CalcPoseInWorld(context)
    return X.translation(), X.rotation().matrix()


# ------------------------------------------------------------ admittance model


def test_constant_force_settles_at_k_inverse_f_on_that_axis_only():
    M, C, K = [2.0, 1.0, 3.0], [25.0, 10.0, 30.0], [75.0, 50.0, 100.0]
    system = TaskSpaceAdmittance(M, C, K)
    context = system.CreateDefaultContext()
    x_d = np.array([0.1, 0.7, 0.2])
    system.GetInputPort("x_d").FixValue(context, x_d)
    system.GetInputPort("xdot_d").FixValue(context, np.zeros(3))
    system.GetInputPort("xddot_d").FixValue(context, np.zeros(3))
    f = np.array([0.0, 4.0, 0.0])
    system.GetInputPort("f_hat").FixValue(context, f)
    simulator = Simulator(system, context)
    simulator.AdvanceTo(10.0)
    e = system.GetOutputPort("x_r").Eval(context) - x_d
    assert e[1] == pytest.approx(4.0 / 50.0, abs=1e-6)
    assert np.all(np.abs(e[[0, 2]]) < 1e-12)
    assert np.all(np.abs(system.GetOutputPort("xdot_r").Eval(context)) < 1e-6)
    assert np.all(np.abs(system.GetOutputPort("xddot_r").Eval(context)) < 1e-6)


def test_derivatives_match_the_closed_form_at_a_fixed_state():
    M, C, K = np.array([2.0, 1.0, 3.0]), np.array([25.0, 10.0, 30.0]), np.array([75, 50, 100.0])
    system = TaskSpaceAdmittance(M, C, K)
    context = system.CreateDefaultContext()
    e, e_dot = np.array([0.01, -0.02, 0.03]), np.array([0.1, 0.2, -0.3])
    context.SetContinuousState(np.concatenate([e, e_dot]))
    f = np.array([1.0, -2.0, 3.0])
    a_d = np.array([0.5, 0.0, -0.5])
    system.GetInputPort("x_d").FixValue(context, np.zeros(3))
    system.GetInputPort("xdot_d").FixValue(context, np.ones(3))
    system.GetInputPort("xddot_d").FixValue(context, a_d)
    system.GetInputPort("f_hat").FixValue(context, f)
    e_ddot = (f - C * e_dot - K * e) / M
    derivatives = system.EvalTimeDerivatives(context).CopyToVector()
    np.testing.assert_allclose(derivatives, np.concatenate([e_dot, e_ddot]), rtol=1e-14)
    np.testing.assert_allclose(system.GetOutputPort("xddot_r").Eval(context), a_d + e_ddot)
    np.testing.assert_allclose(system.GetOutputPort("xdot_r").Eval(context), 1.0 + e_dot)


def test_rotational_outputs_match_the_closed_form_at_a_fixed_state():
    M, C, K = np.array([2.0, 1.0, 3.0]), np.array([25.0, 10.0, 30.0]), np.array([75, 50, 100.0])
    M_rot, C_rot, K_rot = np.array([0.1, 0.2, 0.3]), np.array([1.0, 2.0, 3.0]), np.array([5, 6, 7.])
    system = TaskSpaceAdmittance(M, C, K, f_size=6, rotational=True, M_d_rot=M_rot,
                                 C_d_rot=C_rot, K_d_rot=K_rot)
    context = system.CreateDefaultContext()
    rng = np.random.default_rng(5)
    e, e_dot = rng.normal(size=6), rng.normal(size=6)  # [position, θ] and their rates
    context.SetContinuousState(np.concatenate([e, e_dot]))
    f = rng.normal(size=6)
    x_d, xdot_d, xddot_d = rng.normal(size=(3, 3))
    for name, value in (("x_d", x_d), ("xdot_d", xdot_d), ("xddot_d", xddot_d), ("f_hat", f)):
        system.GetInputPort(name).FixValue(context, value)
    all_M, all_C, all_K = (np.concatenate(g) for g in ((M, M_rot), (C, C_rot), (K, K_rot)))
    e_ddot = (f - all_C * e_dot - all_K * e) / all_M
    np.testing.assert_allclose(system.EvalTimeDerivatives(context).CopyToVector(),
                               np.concatenate([e_dot, e_ddot]), rtol=1e-14, atol=1e-14)
    expected = {"x_r": x_d + e[:3], "xdot_r": xdot_d + e_dot[:3],
                "xddot_r": xddot_d + e_ddot[:3], "theta": e[3:], "theta_dot": e_dot[3:],
                "theta_ddot": e_ddot[3:]}
    for name, value in expected.items():
        np.testing.assert_allclose(system.GetOutputPort(name).Eval(context), value,
                                   rtol=1e-14, atol=1e-14, err_msg=name)
    np.testing.assert_array_equal(system.GetOutputPort("reference").Eval(context), np.concatenate(
        [system.GetOutputPort(name).Eval(context) for name in expected]))
    deviation = system.deviation(context)
    for got, want in zip(deviation, (e, e_dot, e_ddot), strict=True):
        np.testing.assert_allclose(got, want, rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize("rotational", [False, True])
def test_discrete_time_model_equals_the_continuous_one_at_every_sample(rotational):
    # Eq. (8) as Drake's discrete LinearSystem (for a discrete plant) and as
    # the continuous LinearSystem integrated tightly, both fed one f̂ held
    # over each period: equal at the sample times, where the IK reads them.
    from pydrake.systems.primitives import ConstantVectorSource, LinearSystem, Sine, ZeroOrderHold

    h = 1e-3
    gains = dict(M_d=[2.0, 1.0, 3.0], C_d=[25.0, 10.0, 30.0], K_d=[75.0, 50.0, 100.0])
    if rotational:
        gains.update(f_size=6, rotational=True, M_d_rot=[0.1, 0.2, 0.3],
                     C_d_rot=[1.0, 2.0, 3.0], K_d_rot=[5.0, 6.0, 7.0])
    size = 6 if rotational else 3
    builder = DiagramBuilder()
    sine = builder.AddSystem(Sine(np.linspace(1.0, 6.0, size), np.linspace(3.0, 11.0, size),
                                  np.zeros(size), size))
    hold = builder.AddSystem(ZeroOrderHold(h, size))
    builder.Connect(sine.get_output_port(0), hold.get_input_port())
    desired = builder.AddSystem(ConstantVectorSource(np.zeros(3)))
    pair = []
    for period in (h, 0.0):
        system = builder.AddSystem(TaskSpaceAdmittance(sample_period=period, **gains))
        assert system.sample_period == period
        for name in ("x_d", "xdot_d", "xddot_d"):
            builder.Connect(desired.get_output_port(), system.GetInputPort(name))
        builder.Connect(hold.get_output_port(), system.GetInputPort("f_hat"))
        pair.append(system)
    model = pair[0].GetSubsystemByName("model")
    assert isinstance(model, LinearSystem) and model.time_period() == h
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_target_accuracy(1e-12)
    context = simulator.get_mutable_context()
    simulator.Initialize()
    for k in (1, 2, 3, 50, 777):
        simulator.AdvanceTo(k * h)  # before the events at t_k
        got, want = (s.GetOutputPort("reference").Eval(s.GetMyContextFromRoot(context))
                     for s in pair)  # x_d ≡ 0: the deviations [e, ė, ë (, θ, θ̇, θ̈)]
        if k == 777:
            assert np.abs(want).max() > 1e-2
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-10 * np.abs(want).max(),
                                   err_msg=f"k = {k}")


def test_rotational_part_uses_the_moment():
    system = TaskSpaceAdmittance([1.0], [10.0], [100.0], f_size=6, rotational=True,
                                 M_d_rot=[0.1], C_d_rot=[1.0], K_d_rot=[5.0])
    context = system.CreateDefaultContext()
    for name in ("x_d", "xdot_d", "xddot_d"):
        system.GetInputPort(name).FixValue(context, np.zeros(3))
    system.GetInputPort("f_hat").FixValue(context, [0, 0, 0, 0, 0, 0.5])
    Simulator(system, context).AdvanceTo(10.0)
    np.testing.assert_allclose(system.GetOutputPort("theta").Eval(context), [0, 0, 0.1],
                               atol=1e-6)
    np.testing.assert_allclose(system.GetOutputPort("x_r").Eval(context), 0, atol=1e-12)


# ------------------------------------------------------------ wrench estimate


@pytest.mark.parametrize("wrench,f", [
    ("translational", np.array([1.0, -2.0, 3.0])),
    ("full", np.array([1.0, -2.0, 3.0, 0.1, 0.2, -0.3])),
])
def test_wrench_estimate_recovers_a_known_wrench(plant, wrench, f):
    estimator = WrenchEstimator(plant, FRAME, wrench)
    J = estimator.jacobian(Q0)
    assert J.shape == (len(f), 7)
    context = estimator.CreateDefaultContext()
    estimator.GetInputPort("x").FixValue(context, np.concatenate([Q0, np.zeros(7)]))
    estimator.GetInputPort("tau_ext_hat").FixValue(context, J.T @ f)
    np.testing.assert_allclose(estimator.GetOutputPort("f_hat").Eval(context), f, atol=1e-10)
    sigma = estimator.GetOutputPort("sigma_min").Eval(context)[0]
    assert sigma == pytest.approx(np.linalg.svd(J, compute_uv=False)[-1])
    assert sigma > 0.05  # q0 is far from singular: no damping


@pytest.mark.parametrize("wrench", ["translational", "full"])
def test_sampled_wrench_estimate_holds_the_inverse_of_its_sample(plant, wrench):
    sampled = WrenchEstimator(plant, FRAME, wrench, sample_period=0.001)
    continuous = WrenchEstimator(plant, FRAME, wrench)
    rng = np.random.default_rng(3)
    q_k = Q0 + rng.normal(scale=0.05, size=7)
    context, reference = sampled.CreateDefaultContext(), continuous.CreateDefaultContext()
    for system, c in ((sampled, context), (continuous, reference)):
        system.GetInputPort("x").FixValue(c, np.concatenate([q_k, np.zeros(7)]))
    context.SetDiscreteState(sampled.EvalUniquePeriodicDiscreteUpdate(context))
    # Between samples: q moves, τ̂ changes; f̂ = W(q_k) τ̂ with τ̂ read now.
    sampled.GetInputPort("x").FixValue(context, np.concatenate([q_k + 0.1, np.zeros(7)]))
    for _ in range(2):
        tau = rng.normal(size=7)
        sampled.GetInputPort("tau_ext_hat").FixValue(context, tau)
        continuous.GetInputPort("tau_ext_hat").FixValue(reference, tau)
        np.testing.assert_allclose(sampled.GetOutputPort("f_hat").Eval(context),
                                   continuous.GetOutputPort("f_hat").Eval(reference), atol=1e-10)
    np.testing.assert_allclose(sampled.GetOutputPort("sigma_min").Eval(context),
                               continuous.GetOutputPort("sigma_min").Eval(reference), rtol=1e-12)


def test_wrench_full_separates_a_moment_from_the_force(plant):
    # A pure moment at the hand: the 6-D estimate sees it as a moment; the
    # 3-D one can only explain it (in the least-squares sense) as a force.
    f = np.array([0, 0, 0, 0.0, 0.0, 0.5])
    full = WrenchEstimator(plant, FRAME, "full")
    f6, _, _ = full.estimate(Q0, full.jacobian(Q0).T @ f)
    np.testing.assert_allclose(f6, f, atol=1e-10)


def test_damping_grows_near_a_singular_configuration(plant):
    estimator = WrenchEstimator(plant, FRAME, "translational", damping_threshold=0.05,
                                max_damping=0.05)
    assert damping_schedule(0.2, 0.05, 0.05) == 0.0
    assert damping_schedule(0.0, 0.05, 0.05) == pytest.approx(0.05**2)
    assert damping_schedule(0.01, 0.05, 0.05) > damping_schedule(0.03, 0.05, 0.05) > 0
    # Arm stretched out (elbow and wrist straight): the hand cannot move along
    # the arm, σ_min → 0.
    q = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    J = estimator.jacobian(q)
    f, sigma, lam2 = estimator.estimate(q, J.T @ np.array([1.0, 1.0, 1.0]))
    assert sigma < 0.05 and lam2 > 0
    _, sigma0, lam0 = estimator.estimate(Q0, np.zeros(7))
    assert sigma0 > 0.05 and lam0 == 0.0
    # The damped inverse stays bounded: ‖f̂‖ ≤ ‖τ‖ / (2λ) per direction.
    tau = np.ones(7)
    f, _, lam2 = estimator.estimate(q, tau)
    assert np.linalg.norm(f) <= np.linalg.norm(tau) / (2 * np.sqrt(lam2)) + 1e-9


def test_bad_wrench_options_name_the_field():
    def check(**kwargs):
        validate_config(TaskSpaceAdmittanceConfig(**kwargs), 7, "admittance")

    with pytest.raises(ValueError, match=r"^admittance\.wrench: must be one of"):
        check(wrench="torque")
    with pytest.raises(ValueError, match=r"^admittance\.damping_threshold: must be > 0"):
        check(damping_threshold=0.0)
    with pytest.raises(ValueError, match=r"^admittance\.orientation: 'compliant' needs"):
        check(orientation="compliant")
    # The position trajectory is per world axis (3), whatever the joint count.
    with pytest.raises(ValueError, match=r"^admittance\.position_trajectory\.offset: needs "
                       r"1 or 3 entries"):
        check(position_trajectory=TrajectoryConfig(offset=[0.0] * 7))


# ------------------------------------------------------------ differential IK


def _ik_alone(plant, config, q_d, x_r):
    """The IK system with fixed inputs: q_d held, x_r given, orientation of φ(q_d)."""
    ik = DifferentialIKReference(plant, FRAME, config)
    context = ik.CreateDefaultContext()
    _, R_d = fk(plant, q_d)
    values = {"reference": np.concatenate([x_r, np.zeros(6)]),
              "orientation": np.concatenate([R_d.reshape(-1), np.zeros(6)]),
              "desired": np.concatenate([q_d, np.zeros(14)])}
    for name, value in values.items():
        ik.GetInputPort(name).FixValue(context, value)
    simulator = Simulator(ik, context)
    simulator.Initialize()
    return ik, simulator, context


@pytest.mark.parametrize("orientation", ["held", "free"])
def test_ik_reproduces_a_small_cartesian_displacement(plant, orientation):
    config = TaskSpaceAdmittanceConfig(orientation=orientation)
    p0, R0 = fk(plant, Q0)
    delta = np.array([0.0, 0.004, -0.003])
    ik, simulator, context = _ik_alone(plant, config, Q0, p0 + delta)
    simulator.AdvanceTo(1.5)  # the null-space posture settles with 1/K = 0.1 s
    q_r = ik.GetOutputPort("q_r").Eval(context)
    dq = q_r - Q0
    p, R = fk(plant, q_r)
    np.testing.assert_allclose(p - p0, delta, atol=1e-7)  # feedback: exact at rest
    estimator = WrenchEstimator(plant, FRAME)
    J = estimator.jacobian(Q0)
    # First order: Δx ≈ J Δq, error O(‖Δq‖²).
    assert np.linalg.norm(J @ dq - delta) < 0.02 * np.linalg.norm(delta)
    assert ik.num_failures(context) == 0
    if orientation == "held":
        assert np.linalg.norm(rotation_vector(R @ R0.T)) < 1e-6
    # At rest, v_r = 0 and a_r = 0.
    assert np.max(np.abs(ik.GetOutputPort("v_r").Eval(context))) < 1e-6


def test_ik_counts_the_updates_whose_qp_fails_in_its_state(plant):
    """Joint limits that exclude q_0 by more than a period's velocity limit
    leave the QP no solution: every update holds v_k = 0 and is counted."""
    lower, upper = np.full(7, -10.0), np.full(7, 10.0)
    lower[0], upper[0] = Q0[0] + 1.0, Q0[0] + 2.0
    config = TaskSpaceAdmittanceConfig()
    ik = DifferentialIKReference(plant, FRAME, config, (lower, upper))
    context = ik.CreateDefaultContext()
    p0, R0 = fk(plant, Q0)
    ik.GetInputPort("reference").FixValue(context, np.concatenate([p0, np.zeros(6)]))
    ik.GetInputPort("orientation").FixValue(context, np.concatenate([R0.reshape(-1),
                                                                     np.zeros(6)]))
    ik.GetInputPort("desired").FixValue(context, np.concatenate([Q0, np.zeros(14)]))
    simulator = Simulator(ik, context)
    simulator.Initialize()
    assert ik.num_failures(context) == 0
    updates = 10
    simulator.AdvanceTo((updates + 0.5) * config.ik_period)
    # The periodic updates at t = 0, h, …, 10 h.
    assert ik.num_failures(context) == updates + 1
    np.testing.assert_array_equal(ik.GetOutputPort("v_r").Eval(context), 0.0)
    # A fresh context starts from zero.
    assert ik.num_failures(ik.CreateDefaultContext()) == 0


@pytest.mark.parametrize("orientation", ["held", "free"])
def test_interior_closed_form_is_the_qp_optimum_inside_the_limits(plant, orientation):
    """At random interior states the closed form equals the v_k of Drake's
    QP to rounding (OSQP polishes its solution: 1e-15 relative here), and
    the whole step (v_k, a_k) follows it; where the closed form would leave
    a velocity limit, the step solves the QP and returns its v_k exactly."""
    rng = np.random.default_rng(11)
    steps = {}
    for solver in ("qp", "interior_closed_form"):
        steps[solver] = DifferentialIKReference(
            plant, FRAME, TaskSpaceAdmittanceConfig(orientation=orientation, ik_solver=solver))
    closed, qp = steps["interior_closed_form"], steps["qp"]
    n = 7
    for _ in range(5):
        q = Q0 + rng.uniform(-0.2, 0.2, n)
        p, R = fk(plant, q)
        reference = np.concatenate([p + rng.uniform(-2e-3, 2e-3, 3),
                                    rng.uniform(-0.1, 0.1, 3), rng.uniform(-1, 1, 3)])
        orientation_in = np.concatenate([R.reshape(-1), rng.uniform(-0.1, 0.1, 6)])
        desired = np.concatenate([q + rng.uniform(-0.05, 0.05, n),
                                  rng.uniform(-0.2, 0.2, n), rng.uniform(-1, 1, n)])
        args = (q, np.zeros(n), reference, orientation_in, desired)
        v, a, solved, by_qp = closed.step(*args)
        v_qp, a_qp, solved_qp, by_qp_qp = qp.step(*args)
        assert solved and solved_qp and not by_qp and by_qp_qp
        assert np.abs(v).max() > 1e-2
        np.testing.assert_allclose(v, v_qp, rtol=0, atol=1e-12 * np.abs(v).max())
        np.testing.assert_allclose(a, a_qp, rtol=1e-9, atol=1e-9)
    # A reference far enough to ask s0 for more than its velocity limit.
    p0, R0 = fk(plant, Q0)
    args = (Q0, np.zeros(n), np.concatenate([p0, [5.0, 0.0, 0.0], np.zeros(3)]),
            np.concatenate([R0.reshape(-1), np.zeros(6)]), np.concatenate([Q0, np.zeros(14)]))
    v, _, solved, by_qp = closed.step(*args)
    v_qp, _, _, _ = qp.step(*args)
    assert solved and by_qp
    np.testing.assert_array_equal(v, v_qp)
    assert v[0] == pytest.approx(plant.GetVelocityLowerLimits()[0], rel=1e-4)  # it binds


def test_interior_velocity_is_drakes_qp_optimum_for_a_given_jacobian(plant):
    """interior_velocity for a random full-rank J, with J⁺ given (the SVD
    inverse of the step) and without (J Jᵀ solved): both equal
    DoDifferentialInverseKinematics with the IK's own parameters."""
    from pydrake.multibody.inverse_kinematics import DoDifferentialInverseKinematics

    ik = DifferentialIKReference(plant, FRAME, TaskSpaceAdmittanceConfig(
        ik_solver="interior_closed_form"))
    rng = np.random.default_rng(3)
    J, V = rng.normal(size=(6, 7)), rng.normal(scale=0.1, size=6)
    q, nominal = Q0, Q0 + rng.normal(scale=0.01, size=7)
    ik._params.set_nominal_joint_position(nominal)
    expected = DoDifferentialInverseKinematics(q, np.zeros(7), V, J, ik._params).joint_velocities
    for J_pinv in (np.linalg.pinv(J), None):
        v = ik.interior_velocity(q, V, J, nominal, J_pinv)
        np.testing.assert_allclose(v, expected.reshape(-1), rtol=0, atol=1e-12)
    assert ik.interior_velocity(q, 100 * V, J, nominal) is None  # past a velocity limit


def test_ik_counts_the_updates_that_solved_the_qp(plant):
    """qp: every update; interior_closed_form at rest inside the limits: none."""
    p0, _ = fk(plant, Q0)
    for solver, expected in (("qp", 11), ("interior_closed_form", 0)):
        config = TaskSpaceAdmittanceConfig(ik_solver=solver)
        ik, simulator, context = _ik_alone(plant, config, Q0, p0)
        simulator.AdvanceTo(10.5 * config.ik_period)
        assert ik.num_qp_solves(context) == expected, solver
        assert ik.num_failures(context) == 0


def test_compliant_ik_tracks_the_deviated_orientation(plant):
    """With orientation "compliant" the IK's target is R_t = exp([θ]×) R_d,
    θ the last part of the ``reference`` input."""
    from drake_admittance.task_space.admittance import rotation_from_vector

    config = TaskSpaceAdmittanceConfig(orientation="compliant", wrench="full")
    p0, R0 = fk(plant, Q0)
    theta = np.array([0.01, -0.02, 0.015])
    ik = DifferentialIKReference(plant, FRAME, config)
    context = ik.CreateDefaultContext()
    ik.GetInputPort("reference").FixValue(
        context, np.concatenate([p0, np.zeros(6), theta, np.zeros(6)]))
    ik.GetInputPort("orientation").FixValue(context, np.concatenate([R0.reshape(-1),
                                                                     np.zeros(6)]))
    ik.GetInputPort("desired").FixValue(context, np.concatenate([Q0, np.zeros(14)]))
    simulator = Simulator(ik, context)
    simulator.Initialize()
    simulator.AdvanceTo(1.5)
    p, R = fk(plant, ik.GetOutputPort("q_r").Eval(context))
    np.testing.assert_allclose(p, p0, atol=1e-7)
    target = rotation_from_vector(theta) @ R0
    assert np.linalg.norm(rotation_vector(R @ target.T)) < 1e-6
    assert ik.num_failures(context) == 0


def test_compliant_chain_turns_the_reference_under_a_moment(plant):
    """The whole chain, orientation "compliant": a constant moment about z at
    the hand turns θ and with it the IK's reference, not its position."""
    config = TaskSpaceAdmittanceConfig(orientation="compliant", wrench="full")
    chain = make_task_space_admittance(plant, FRAME, config)
    context = chain.CreateDefaultContext()
    for name in ("v_d", "a_d"):
        chain.GetInputPort(name).FixValue(context, np.zeros(7))
    chain.GetInputPort("q_d").FixValue(context, Q0)
    chain.GetInputPort("x").FixValue(context, np.concatenate([Q0, np.zeros(7)]))
    J = WrenchEstimator(plant, FRAME, "full").jacobian(Q0)
    moment = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.05])
    chain.GetInputPort("tau_ext_hat").FixValue(context, J.T @ moment)
    simulator = Simulator(chain, context)
    simulator.Initialize()
    simulator.AdvanceTo(3.0)
    admittance = chain.GetSubsystemByName("task_admittance")
    theta = admittance.GetOutputPort("theta").Eval(chain.GetSubsystemContext(admittance, context))
    np.testing.assert_allclose(theta, moment[3:] / 5.0, atol=2e-4)  # K_d,rot = 5 N·m/rad
    p0, R0 = fk(plant, Q0)
    p, R = fk(plant, chain.GetOutputPort("q_r").Eval(context))
    np.testing.assert_allclose(chain.GetOutputPort("x_r").Eval(context), p0, atol=1e-9)
    np.testing.assert_allclose(p, p0, atol=1e-5)
    np.testing.assert_allclose(rotation_vector(R @ R0.T), theta, atol=1e-5)


def test_posture_does_not_drift_over_10s_of_zero_wrench(plant):
    """The whole chain with τ̂_ext = 0 and a moving q_d (the wall scenario's
    s0 sinusoid): x_r = φ(q_d), and the null space keeps q_r on q_d."""
    config = TaskSpaceAdmittanceConfig()
    builder = DiagramBuilder()
    trajectory = builder.AddSystem(SinusoidTrajectory(7, TrajectoryConfig(
        offset=list(Q0[:1] * 0) + list(Q0[1:]),
        terms=[SinusoidTerm(amplitude=[0.5, 0, 0, 0, 0, 0, 0], frequency=[1.0])])))
    chain = builder.AddSystem(make_task_space_admittance(plant, FRAME, config))
    for name in ("q_d", "v_d", "a_d"):
        builder.Connect(trajectory.GetOutputPort(name), chain.GetInputPort(name))
    builder.ExportInput(chain.GetInputPort("tau_ext_hat"), "tau")
    builder.ExportInput(chain.GetInputPort("x"), "x")
    for name in ("q_r", "v_r", "a_r", "x_r", "x_d"):
        builder.ExportOutput(chain.GetOutputPort(name), name)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    diagram.GetInputPort("tau").FixValue(context, np.zeros(7))
    diagram.GetInputPort("x").FixValue(context, np.concatenate([Q0, np.zeros(7)]))
    simulator = Simulator(diagram, context)
    simulator.Initialize()
    worst = {"q": 0.0, "v": 0.0}
    traj_context = trajectory.GetMyContextFromRoot(context)
    for t in np.arange(0.5, 10.01, 0.5):
        simulator.AdvanceTo(t)
        q_d = trajectory.GetOutputPort("q_d").Eval(traj_context)
        v_d = trajectory.GetOutputPort("v_d").Eval(traj_context)
        worst["q"] = max(worst["q"], np.max(np.abs(diagram.GetOutputPort("q_r").Eval(context)
                                                   - q_d)))
        worst["v"] = max(worst["v"], np.max(np.abs(diagram.GetOutputPort("v_r").Eval(context)
                                                   - v_d)))
        np.testing.assert_allclose(diagram.GetOutputPort("x_r").Eval(context),
                                   diagram.GetOutputPort("x_d").Eval(context), atol=1e-12)
    assert worst["q"] < 1e-3, worst
    assert worst["v"] < 1e-2, worst


def test_desired_pose_derivatives_match_finite_differences(plant):
    pose = DesiredPose(plant, FRAME)
    v = np.array([0.3, -0.2, 0.1, 0.4, -0.3, 0.2, 0.5])
    a = np.array([0.1, 0.2, -0.1, 0.0, 0.3, -0.2, 0.1])
    h = 1e-5
    m0 = pose.motion(Q0, v, a)
    # q(t) = Q0 + v t + a t²/2: central differences of x_d and ẋ_d.
    plus = pose.motion(Q0 + v * h + 0.5 * a * h * h, v + a * h, a)
    minus = pose.motion(Q0 - v * h + 0.5 * a * h * h, v - a * h, a)
    np.testing.assert_allclose((plus["x_d"] - minus["x_d"]) / (2 * h), m0["xdot_d"], atol=1e-7)
    np.testing.assert_allclose((plus["xdot_d"] - minus["xdot_d"]) / (2 * h), m0["xddot_d"],
                               atol=1e-6)
    np.testing.assert_allclose((plus["w_d"] - minus["w_d"]) / (2 * h), m0["wdot_d"], atol=1e-6)


# ------------------------------------------------------------ config errors




@pytest.mark.parametrize("text,expected", [
    ("{admittance: !TaskSpaceAdmittanceConfig {K_d: [0.0]}}",
     "--scenario-text: admittance.K_d: must be > 0"),
    ("{admittance: !TaskSpaceAdmittanceConfig {M_d: [1.0, 2.0]}}",
     "--scenario-text: admittance.M_d: needs 1 or 3 entries"),
    ("{admittance: !TaskSpaceAdmittanceConfig {wrench: torque}}",
     "--scenario-text: admittance.wrench: must be one of translational, full"),
    ("{admittance: !TaskSpaceAdmittanceConfig {orientation: compliant}}",
     "--scenario-text: admittance.orientation: 'compliant' needs wrench: full"),
    ("{admittance: !TaskSpaceAdmittanceConfig {ik_period: 0.0}}",
     "--scenario-text: admittance.ik_period: must be > 0"),
    ("{admittance: !TaskSpaceAdmittanceConfig {ik_period: 0.02}}",
     "--scenario-text: admittance.ik_position_gain: k_p·ik_period must be < 1"),
    ("{admittance: !TaskSpaceAdmittanceConfig {joint_centering_gain: -1.0}}",
     "--scenario-text: admittance.joint_centering_gain: must be >= 0"),
    ("{admittance: !TaskSpaceAdmittanceConfig {K_dd: [1.0]}}",
     "--scenario-text: admittance.K_dd: unknown key"),
    ("{admittance: !TaskSpaceAdmittanceConfig {position_trajectory: {offset: [0.1, 0.2]}}}",
     "admittance.position_trajectory.offset: needs 1 or 3 entries"),
])
def test_bad_task_space_values_are_one_line_errors(tmp_path, text, expected):
    out = tmp_path / "out"
    code, err = run_main(["run", SCENARIO_FILE, "--scenario-name", TASK_SPACE, "--scenario-text",
                          "{final_time: 0.05, transient: 0, " + text[1:], "--out", out,
                          "--no-figures"])
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("drake-admittance: error: "), err
    assert expected in lines[0], lines[0]
    assert not out.exists()


def test_scenario_selects_the_task_space_form():
    _, scenario = load_scenario(resolve_scenario_path(SCENARIO_FILE), TASK_SPACE)
    assert isinstance(scenario.admittance, TaskSpaceAdmittanceConfig)
    handles = build_diagram(scenario.diagram_config())
    assert handles.systems["admittance"].HasOutputPort("f_hat")
    for name in ("f_hat", "x_r", "x_d", "sigma_min", "contact_force"):
        assert name in handles.loggers, name
    _, tracking = load_scenario(resolve_scenario_path(SCENARIO_FILE),
                                "baxter_wall_tracking")
    assert tracking.admittance is None
    # Untagged admittance mappings still mean the joint-space form.
    joint = apply_override(tracking, "{admittance: {K_d: [30.0]}}")
    assert type(joint.admittance).__name__ == "AdmittanceConfig"


# ------------------------------------------------------------ wall scenario


@pytest.fixture(scope="module")
def wall_runs():
    """Both variants to just past the first contact (3.7 s)."""
    runs = {}
    for name in ("baxter_task_space_admittance", "baxter_wall_tracking"):
        _, scenario = load_scenario(resolve_scenario_path(SCENARIO_FILE), name)
        scenario = apply_override(scenario, "{final_time: 5.0}")
        handles = build_diagram(scenario.diagram_config())
        log = simulate(handles, final_time=scenario.final_time,
                       simulator_config=scenario.simulator)
        runs[name] = postprocess(handles, log)
    return runs


def test_task_space_admittance_presses_less_than_tracking(wall_runs):
    peak = {name: np.max(np.linalg.norm(s["contact_force"], axis=1))
            for name, s in wall_runs.items()}
    assert peak["baxter_wall_tracking"] > 1.0, peak  # the wall is reached
    assert peak["baxter_task_space_admittance"] < peak["baxter_wall_tracking"], peak


def test_reference_yields_along_the_wall_normal(wall_runs):
    from drake_admittance.results.metrics import wall_frame

    s = wall_runs["baxter_task_space_admittance"]
    _, scenario = load_scenario(resolve_scenario_path(SCENARIO_FILE), TASK_SPACE)
    o = scenario.plant.obstacle
    n, t, _ = wall_frame(o.size, o.position, o.rpy_deg, s["p_ee"][0])
    d = s["x_r"] - s["x_d"]
    assert np.max(d @ n) > 0.005  # x_r moves back from the wall
    # Before the contact, x_r = x_d.
    before = s["t"] < 3.5
    assert np.max(np.abs(d[before])) < 1e-3


def test_cartesian_position_trajectory_is_tracked():
    """x_d from a Cartesian trajectory (a 5 cm circle in the y–z plane, 2 rad/s)
    instead of φ(q_d): with no wrench x_r = x_d, the IK's q_r reproduces it
    and the hand follows, while q_d (held) sets the posture and orientation."""
    from drake_admittance.runs.derived import end_effector_positions

    _, scenario = load_scenario(resolve_scenario_path(SCENARIO_FILE), TASK_SPACE)
    q0 = [0.0, -1.0, 1.19, 1.94, -0.67, 1.03, -0.5]
    base = apply_override(scenario, "{plant: {obstacle: null}, trajectory: {terms: []}, "
                                    f"q0: {q0}, observer: !ZeroObserver {{}}}}")
    p0 = end_effector_positions(build_diagram(base.diagram_config()), np.array([q0]))[0]
    center = [float(c) for c in p0 - np.array([0.0, 0.0, 0.05])]
    text = ("{final_time: 2.0, transient: 0.0, admittance: !TaskSpaceAdmittanceConfig "
            "{M_d: [2.0], C_d: [25.0], K_d: [75.0], position_trajectory: {offset: "
            f"{center}, terms: [{{amplitude: [0.0, 0.05, 0.05], "
            "frequency: [2.0], phase: [0.0, 0.0, 1.5707963267948966]}]}}}")
    s = apply_override(base, text)
    handles = build_diagram(s.diagram_config())
    log = simulate(handles, final_time=s.final_time, simulator_config=s.simulator).signals
    t = log["t"]
    expected = np.array(center) + np.column_stack([0 * t, 0.05 * np.sin(2 * t),
                                         0.05 * np.sin(2 * t + np.pi / 2)])
    np.testing.assert_allclose(log["x_d"], expected, atol=1e-12)
    np.testing.assert_allclose(log["x_r"], log["x_d"], atol=1e-12)
    late = t > 0.5
    reference_hand = end_effector_positions(handles, log["q_r"])
    hand = end_effector_positions(handles, log["q"])
    assert np.abs(reference_hand[late] - log["x_d"][late]).max() < 1e-4
    assert np.abs(hand[late] - log["x_d"][late]).max() < 5e-3
    # The posture does not drift along the circle: q_r stays near q_d.
    assert np.abs(log["q_r"] - log["q_d"]).max() < 0.3
