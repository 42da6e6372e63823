"""The ensemble diagram from a single run's wiring steps: one member equals
``build_diagram``'s run bit for bit; members at a wall (one obstacle each,
SAP solving every member's contact in one problem) equal their runs alone
to the contact solver's tolerance and never touch each other's walls; the
continuous plant under the error-controlled integrator; the structure an
ensemble refuses."""

import copy
import math

import numpy as np
import pytest
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_admittance.config.scenario_file import load_scenario, shipped_scenario_file
from drake_admittance.controllers.pd_gravity import PdGravityConfig
from drake_admittance.diagram.assembly import GroundTruthObserver
from drake_admittance.diagram.simulate import collect_logs
from drake_admittance.ensemble.diagram import build_ensemble, check_members
from drake_admittance.friction.joint_friction import JointFrictionConfig
from drake_admittance.runs.run import build
from drake_admittance.sensors.config import SensorsConfig
from drake_admittance.task_space.admittance import TaskSpaceAdmittanceConfig

WALL = "baxter_wall_admittance"
# Members at the wall against their runs alone, relative to each signal's
# scale (its largest magnitude). SAP solves all members' contacts as one
# problem to its tolerance, so a member's numbers are not its run's to
# rounding: measured over 1 s of study mode, at most 4e-6 (tau_ext; the
# contact force 3e-6, x 9e-7).
WALL_RTOL = 1e-5
# Two members on the continuous plant share the error-controlled
# integrator's steps (accuracy 1e-4 over the whole state): measured at most
# 3e-4 with per-period weights and 4e-4 with continuous ones (the contact
# force; x 4e-5).
CONTINUOUS_RTOL = 1e-3


def _scenario(name: str, override: str = ""):
    _, scenario = load_scenario(shipped_scenario_file(name), name, override)
    return scenario


def _wall(override: str = "{preset: study}"):
    """The wall scenario with its sinusoid started the other way, so the
    hand meets the box after about 0.6 s instead of 3.7 s."""
    scenario = _scenario(WALL, override)
    scenario.trajectory.terms[0].phase = [math.pi]
    return scenario


def _run(handles, final_time: float, simulator_config):
    simulator = Simulator(handles.diagram)
    ApplySimulatorConfig(simulator_config, simulator)
    handles.initialize(simulator.get_mutable_context())
    simulator.Initialize()
    simulator.AdvanceTo(final_time)
    return simulator.get_context()


def _alone(member, final_time: float) -> dict[str, np.ndarray]:
    handles = build(copy.deepcopy(member))
    context = _run(handles, final_time, member.simulator)
    logs = {name: logger.FindLog(context).data().T for name, logger in handles.loggers.items()}
    logs["t"] = handles.loggers["x"].FindLog(context).sample_times()
    return logs


def _ensemble(members, final_time: float):
    ensemble = build_ensemble(members)
    context = _run(ensemble, final_time, members[0].simulator)
    return [ensemble.member_logs(context, k) for k in range(len(members))]


def _close(got: dict, expected: dict, rtol: float) -> None:
    assert set(got) == set(expected)
    for name, value in expected.items():
        assert got[name].shape == value.shape, name
        error = np.abs(got[name] - value).max()
        assert error <= rtol * max(np.abs(value).max(), 1e-300), (name, error)


@pytest.mark.parametrize("name, override, final_time", [
    (WALL, "", 1.0),  # the default continuous mode, at the wall
    ("baxter_admittance", "{preset: study}", 0.3),
    # One member has what an ensemble of more refuses: sensors, the
    # actuation delay, joint friction.
    ("baxter_admittance", "{preset: study, sensors: {position_noise_std: [1.0e-4], "
     "torque_noise_std: [0.1], delay_periods: 2, encoder_ticks_per_revolution: [40000], "
     "velocity: {source: finite_difference, cutoff_hz: 50.0}, seed: 3}, plant: "
     "{joint_friction: {coulomb: [0.3], viscous: [0.1], regularization_velocity: 1.0}}}",
     0.3),
])
def test_one_member_ensemble_equals_build_diagram_bit_for_bit(name, override, final_time):
    scenario = _wall(override) if name == WALL else _scenario(name, override)
    ensemble = build_ensemble([scenario])
    context = _run(ensemble, final_time, scenario.simulator)
    logs = ensemble.member_logs(context, 0)
    alone = build(copy.deepcopy(scenario))
    alone_context = _run(alone, final_time, scenario.simulator)
    expected = {name: logger.FindLog(alone_context).data().T
                for name, logger in alone.loggers.items()}
    expected["t"] = alone.loggers["x"].FindLog(alone_context).sample_times()
    assert set(logs) == set(expected)
    for wire, value in expected.items():
        np.testing.assert_array_equal(logs[wire], value, err_msg=wire)
    signals = ensemble.member_signals(context, 0)
    expected_signals = collect_logs(alone, alone_context)
    assert set(signals) == set(expected_signals)
    for signal, value in expected_signals.items():
        np.testing.assert_array_equal(signals[signal], value, err_msg=signal)
    if name == WALL:
        assert np.abs(expected["contact_force"]).max() > 5.0  # the hand met the box


def _wall_members(override: str = "{preset: study}", K: int = 3):
    members = []
    for k in range(K):
        m = _wall(override)
        m.plant.obstacle.position = [0.248, 0.738, 0.22 + 0.03 * k]
        m.plant.obstacle.rpy_deg = [0.0, 0.0, 159.0 - 4.0 * k]
        m.admittance.K_d = [20.0 + 10.0 * k]
        m.plant.contact.point_stiffness = 1.0e4 * (1.0 + 0.5 * k)
        members.append(m)
    return members


def test_members_at_their_own_walls_equal_their_runs_alone():
    members = _wall_members()
    logs = _ensemble(members, 1.0)
    peaks = []
    for k, member in enumerate(members):
        _close(logs[k], _alone(member, 1.0), WALL_RTOL)
        peaks.append(np.abs(logs[k]["contact_force"]).max())
    assert min(peaks) > 5.0 and len(set(peaks)) == 3  # each met its own box


def test_members_never_touch_each_others_walls():
    """Member 0's wall in the hand's path, member 1's far away: member 1
    (the same robot at the same place) feels no contact at all; moving
    member 0's wall out of reach changes member 1 only within the solver's
    tolerance."""
    members = _wall_members(K=2)
    members[1].plant.obstacle.position = [2.0, 2.0, 2.0]
    logs = _ensemble(members, 1.0)
    assert np.abs(logs[0]["contact_force"]).max() > 5.0
    assert not np.any(logs[1]["contact_force"]) and not np.any(logs[1]["tau_ext"])
    members[0].plant.obstacle.position = [2.0, -2.0, 2.0]
    moved = _ensemble(members, 1.0)
    assert not np.any(moved[0]["contact_force"])
    _close(moved[1], logs[1], WALL_RTOL)


def test_continuous_plant_ensemble_of_two_equals_the_runs_alone():
    """The continuous plant under the scenario's error-controlled
    integrator, the sampled observer and controller (per-period weights,
    which the ensemble's controller has), at the wall."""
    members = _wall_members("{controller: {weight_update: per_period}}", K=2)
    assert members[0].plant.time_step == 0.0
    logs = _ensemble(members, 1.0)
    for k, member in enumerate(members):
        _close(logs[k], _alone(member, 1.0), CONTINUOUS_RTOL)
        assert np.abs(logs[k]["contact_force"]).max() > 5.0


@pytest.mark.parametrize("override", ["", "{control_period: 0.0}"])
def test_default_continuous_mode_ensemble_equals_the_runs_alone(override):
    """The default mode: continuous plant and continuous weights (with the
    sampled loop, or all in continuous time)."""
    members = _wall_members(override, K=2)
    logs = _ensemble(members, 1.0)
    for k, member in enumerate(members):
        _close(logs[k], _alone(member, 1.0), CONTINUOUS_RTOL)


def _refused(change, match: str) -> None:
    members = _wall_members(K=2)
    change(members[1])
    if match.startswith("members[1]"):
        with pytest.raises(ValueError, match=match.replace("[", r"\[").replace("]", r"\]")):
            build_ensemble(members)
        return
    change(members[0])
    with pytest.raises(ValueError, match=match):
        build_ensemble(members)


@pytest.mark.parametrize("change, match", [
    (lambda m: setattr(m, "sensors", SensorsConfig()), "sensors"),
    (lambda m: setattr(m.plant, "joint_friction", JointFrictionConfig()),
     "plant.joint_friction"),
    (lambda m: setattr(m, "admittance", TaskSpaceAdmittanceConfig()), "admittance"),
    (lambda m: setattr(m, "controller", PdGravityConfig()), "controller"),
    (lambda m: setattr(m, "observer", GroundTruthObserver()), "observer"),
    (lambda m: setattr(m, "observer_torque", "commanded"), "observer_torque"),
    (lambda m: setattr(m.plant, "obstacle", None), "members[1].plant.obstacle"),
    (lambda m: setattr(m.plant.contact, "stiction_tolerance", 1e-4),
     "members[1].plant.contact.stiction_tolerance"),
    (lambda m: setattr(m, "log_period", 0.01), "members[1].log_period"),
    (lambda m: setattr(m.admittance, "form", "CK"), "members[1].admittance.form"),
])
def test_structure_an_ensemble_does_not_have_is_refused(change, match):
    _refused(change, match)


def test_custom_systems_and_unbatched_structure_run_with_one_member():
    members = _wall_members(K=2)
    with pytest.raises(ValueError, match="custom"):
        build_ensemble(members, custom={"controller": build(members[0]).systems["controller"]})
    one = _wall_members("", K=1)  # the default mode, continuous weights
    one[0].observer = GroundTruthObserver()
    check_members(one)
    assert "observer" not in build_ensemble(one).systems


def test_planar_arms_at_their_own_boxes_equal_their_runs_alone():
    """The planar collision study (Figs 16-19) in study mode, its sinusoid
    at 1 rad/s so the arm meets the box within the horizon; member k's box
    yawed by −5k deg. Measured: 3e-12 of each signal's scale."""
    members = []
    for k in range(3):
        _, m = load_scenario(shipped_scenario_file("planar_collision_admittance"),
                             "planar_collision_admittance",
                             "{control_period: 0.001, preset: study}")
        m.plant.obstacle.rpy_deg = [0.0, 0.0, 50.6 - 5.0 * k]
        m.trajectory.terms[0].frequency = [1.0]
        members.append(m)
    logs = _ensemble(members, 3.0)
    for k, member in enumerate(members):
        _close(logs[k], _alone(member, 3.0), WALL_RTOL)
        assert np.abs(logs[k]["contact_force"]).max() > 20.0


def test_an_obstacle_through_its_members_robot_at_q0_is_refused():
    members = _wall_members(K=3)
    build_ensemble(members)
    members[1].plant.obstacle.size = [3.0, 3.0, 3.0]
    members[1].plant.obstacle.position = [0.0, 0.0, 0.0]
    with pytest.raises(ValueError, match=r"members\[1\]\.plant\.obstacle: overlaps the robot"):
        build_ensemble(members)


def _system_names(diagram) -> list[str]:
    names = []
    for system in diagram.GetSystems():
        names.append(system.get_name())
        if hasattr(system, "GetSystems"):
            names += [f"{system.get_name()}/{s}" for s in _system_names(system)]
    return sorted(names)


@pytest.mark.parametrize("name", [
    "baxter_admittance", "baxter_wall_tracking", "baxter_task_space_admittance",
    "planar_collision_impedance", "planar_saturation_compensated", "panda_wall_admittance",
])
def test_one_member_ensemble_is_build_diagrams_diagram(name):
    """The same systems, names and ports (a shipped scenario of each
    structure: task space, adaptive impedance, compensator, wall)."""
    scenario = _scenario(name)
    ensemble, alone = build_ensemble([scenario]), build(copy.deepcopy(scenario))
    assert _system_names(ensemble.diagram) == _system_names(alone.diagram)
    assert {k: v.get_input_port().size() for k, v in ensemble.loggers.items()} == \
        {k: v.get_input_port().size() for k, v in alone.loggers.items()}


def test_members_with_the_compensator_equal_their_runs_alone():
    # IV-B's saturated s0 with the paper's compensator, study mode: each
    # member its own K_xi, mu and limit on s0. Free space, the discrete
    # plant: every member's numbers are its run's to rounding.
    members = []
    for k in range(3):
        m = _scenario("baxter_saturation_paper", "{preset: study}")
        m.compensator.K_xi = [25.0 - 5.0 * k] + [0.0] * 6
        m.compensator.mu = 1.0 + 0.5 * k
        m.saturation.tau_max = [2.2 + 0.3 * k] + list(m.saturation.tau_max[1:])
        m.saturation.tau_min = [-(2.2 + 0.3 * k)] + list(m.saturation.tau_min[1:])
        members.append(m)
    assert members[0].compensator is not None and members[0].saturation.enabled
    logs = _ensemble(members, 0.5)
    assert "xi" in logs[0] and np.abs(logs[0]["xi"]).max() > 0  # the compensator acts
    for member, got in zip(members, logs, strict=True):
        _close(got, _alone(member, 0.5), 1e-12)
    assert not np.array_equal(logs[0]["xi"], logs[1]["xi"])
