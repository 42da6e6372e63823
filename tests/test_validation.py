"""The one validation path: the finiteness walk over every config, the
registry of string choices, shared defaults, the scenario loader's guards
against hostile files, and a property test of overrides through the
loader and the build the CLI uses."""

import contextlib
import dataclasses
import io
import math
import os
import subprocess
import sys

import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from drake_admittance import cli
from drake_admittance.common.validation import CHOICES, INF_ALLOWED, check_fields, config_fields
from drake_admittance.config.scenario import MAX_FILE_BYTES, Comparison, Scenario, ScenarioError
from drake_admittance.config.scenario_file import read_scenario_file
from drake_admittance.controllers.adaptive_impedance import AdaptiveImpedanceConfig
from drake_admittance.controllers.adaptive_nn import AdaptiveNNConfig, NetworkGains
from drake_admittance.controllers.computed_torque import ComputedTorqueConfig
from drake_admittance.controllers.pd_gravity import PdGravityConfig
from drake_admittance.controllers.rbf import RbfConfig
from drake_admittance.diagram.build import DiagramConfig, GroundTruthObserver, ZeroObserver
from drake_admittance.plant.robot_plant import ContactConfig, ObstacleConfig, PlantConfig
from drake_admittance.systems.admittance import AdmittanceConfig
from drake_admittance.systems.external_torque import (
    ConstantTorque,
    LinearStateTorque,
    SinusoidalTorque,
)
from drake_admittance.systems.momentum_observer import MomentumObserverConfig
from drake_admittance.systems.saturation import SaturationConfig
from drake_admittance.systems.saturation_compensator import SaturationCompensatorConfig
from drake_admittance.systems.trajectory import SinusoidTerm, TrajectoryConfig
from drake_admittance.task_space.admittance import TaskSpaceAdmittanceConfig

PLANAR = "planar_saturation_comparison"

# ------------------------------------------------------------ finiteness walk


def full_scenarios() -> list[Scenario]:
    """Scenarios that between them hold every config class and variant."""
    trajectory = TrajectoryConfig(offset=[0.1], terms=[SinusoidTerm(amplitude=[0.2])])
    common = dict(
        plant=PlantConfig(obstacle=ObstacleConfig(position=[2.0, 0.0, 0.0])),
        nominal_plant=PlantConfig(payload_mass=0.5),
        trajectory=trajectory,
        compensator=SaturationCompensatorConfig(),
        final_time=1.0,
    )
    return [
        Scenario(**common, controller=AdaptiveNNConfig(), observer=MomentumObserverConfig(),
                 admittance=AdmittanceConfig(), external_torque=LinearStateTorque()),
        Scenario(**common, controller=AdaptiveImpedanceConfig(), observer=GroundTruthObserver(),
                 admittance=TaskSpaceAdmittanceConfig(position_trajectory=TrajectoryConfig(
                     terms=[SinusoidTerm()])),
                 external_torque=ConstantTorque()),
        Scenario(**common, controller=PdGravityConfig(), observer=ZeroObserver(),
                 external_torque=SinusoidalTorque()),
        Scenario(**common, controller=ComputedTorqueConfig()),
    ]


NUMERIC = (int, float, list[int], list[float], int | None, float | None)


def numeric_leaves(config, path=""):
    """(path, owner, field name, value, is integral) of every numeric field
    (a number or a list of numbers) in a config tree."""
    for name, annotation in config_fields(config):
        value = getattr(config, name)
        sub = f"{path}.{name}" if path else name
        if config_fields(value) is not None:
            yield from numeric_leaves(value, sub)
        elif isinstance(value, list) and value and config_fields(value[0]) is not None:
            for i, item in enumerate(value):
                yield from numeric_leaves(item, f"{sub}[{i}]")
        elif annotation in NUMERIC:
            yield sub, config, name, value, annotation in (int, list[int])


def visited_classes(config, seen=None) -> set:
    seen = set() if seen is None else seen
    seen.add(type(config))
    for name, _ in config_fields(config):
        value = getattr(config, name)
        items = value if isinstance(value, list) else [value]
        for item in items:
            if config_fields(item) is not None:
                visited_classes(item, seen)
    return seen


def test_the_scenarios_cover_every_config_class():
    seen = set()
    for scenario in full_scenarios():
        scenario.validate()  # and are valid as they stand
        visited_classes(scenario, seen)
    expected = {
        Scenario, PlantConfig, ObstacleConfig, ContactConfig, TrajectoryConfig, SinusoidTerm,
        AdaptiveNNConfig, NetworkGains, RbfConfig, AdaptiveImpedanceConfig, PdGravityConfig,
        ComputedTorqueConfig, MomentumObserverConfig, GroundTruthObserver, ZeroObserver,
        AdmittanceConfig, TaskSpaceAdmittanceConfig, SaturationConfig,
        SaturationCompensatorConfig, LinearStateTorque, ConstantTorque, SinusoidalTorque,
    }
    assert expected <= seen, expected - seen


def test_config_annotations_are_real_types():
    """What Drake's yaml_load_typed and the walk read (no postponed
    annotations in the config modules)."""
    seen = set()
    for scenario in full_scenarios():
        visited_classes(scenario, seen)
    for cls in filter(dataclasses.is_dataclass, seen):
        for f in dataclasses.fields(cls):
            assert not isinstance(f.type, str), (cls.__name__, f.name, f.type)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_every_numeric_field_must_be_finite(bad):
    checked = 0
    for scenario in full_scenarios():
        for path, owner, name, value, integral in numeric_leaves(scenario):
            broken = [bad] if isinstance(value, list) else bad
            setattr(owner, name, broken)
            inf_ok = not math.isnan(bad) and any(
                (cls, name) in INF_ALLOWED for cls in type(owner).__mro__)
            if inf_ok:
                check_fields(scenario)  # the walk lets it through
            else:
                with pytest.raises(ValueError) as info:
                    scenario.validate()
                expected = f"{path}[0]" if isinstance(value, list) else path
                # Reported as non-finite by the walk, before any range check.
                assert str(info.value).startswith(f"{expected}: "), (path, info.value)
                if integral:
                    assert "expected an integer" in str(info.value)
                else:
                    assert "must be finite" in str(info.value) or "must be a number" in str(
                        info.value), info.value
            setattr(owner, name, value)
            checked += 1
    assert checked > 150  # every numeric leaf of the four scenarios


def test_infinity_is_allowed_only_where_it_means_something():
    names = {(cls.__name__, name) for cls, name in INF_ALLOWED}
    assert names == {
        ("SaturationConfig", "tau_min"), ("SaturationConfig", "tau_max"),
        ("LinearStateTorque", "t_off"), ("ConstantTorque", "t_off"),
        ("SinusoidalTorque", "t_off"),
    }
    # An unbounded side of the saturation passes every check.
    DiagramConfig(saturation=SaturationConfig(tau_max=[math.inf])).validate()


def test_nan_is_reported_as_nan_not_as_a_failed_range_check():
    config = DiagramConfig(plant=PlantConfig(payload_mass=math.nan))
    with pytest.raises(ValueError, match=r"^plant\.payload_mass: must be a number, got nan$"):
        config.validate()
    config = DiagramConfig(plant=PlantConfig(payload_mass=math.inf))
    with pytest.raises(ValueError, match=r"^plant\.payload_mass: must be finite, got inf$"):
        config.validate()


def test_wrong_kinds_from_a_script_name_the_field():
    with pytest.raises(ValueError, match=r"^log_period: expected a number, got str"):
        DiagramConfig(log_period="fast").validate()
    with pytest.raises(ValueError, match=r"^controller\.K_v\[1\]: expected a number"):
        DiagramConfig(controller=AdaptiveNNConfig(K_v=[1.0, "2"])).validate()
    with pytest.raises(ValueError, match=r"^controller: expected AdaptiveNNConfig or"):
        DiagramConfig(controller=AdmittanceConfig()).validate()
    with pytest.raises(ValueError, match=r"^controller\.rbf\.num_nodes: expected an integer"):
        DiagramConfig(controller=AdaptiveNNConfig(rbf=RbfConfig(num_nodes=7.5))).validate()


# ------------------------------------------------------------ string choices


def choice_fields(config, path=""):
    for name, _ in config_fields(config):
        value = getattr(config, name)
        sub = f"{path}.{name}" if path else name
        if any((cls, name) in CHOICES for cls in type(config).__mro__):
            yield sub, config, name, value
        if config_fields(value) is not None:
            yield from choice_fields(value, sub)


def test_every_registered_choice_is_checked():
    found = set()
    for scenario in full_scenarios():
        for path, owner, name, value in choice_fields(scenario):
            found.add(path)
            setattr(owner, name, ["nope"] if isinstance(value, list) else "nope")
            with pytest.raises(ValueError) as info:
                scenario.validate()
            expected = f"{path}[0]" if isinstance(value, list) else path
            assert str(info.value).startswith(f"{expected}: must be one of "), info.value
            setattr(owner, name, value)
    assert {"form", "law", "robust_term", "wrench", "orientation", "observer_torque",
            "robot", "integration_scheme", "figures"} <= {p.split(".")[-1] for p in found}


def test_comparison_figures_are_a_registered_choice():
    with pytest.raises(ValueError, match=r"^c\.figures\[1\]: must be one of"):
        check_fields(Comparison(scenarios=["a"], figures=["observer", "nope"]), "c")


# ------------------------------------------------------------ shared defaults


def test_diagram_config_and_scenario_share_their_defaults():
    assert Scenario().diagram_config() == DiagramConfig()
    for f in dataclasses.fields(DiagramConfig):
        assert f in dataclasses.fields(Scenario)


# ------------------------------------------------------------ loader guards

ALIAS_BOMB = "\n".join([
    "_template:",
    '  a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]',
    *[f"  {x}: &{x} [{', '.join([f'*{p}'] * 9)}]"
      for p, x in zip("abcdefgh", "bcdefghi", strict=True)],
    "s:",
    "  description: *i",
    "",
])


# One case of each kind runs the CLI in a subprocess; the others call its
# main() in this process (the same code, faster).
IN_SUBPROCESS = {"file:alias_bomb", "file:not_utf8", "file:duplicate_key", "text:integer_key",
                 "text:not_utf8", "text:build_time", "text:final_time_huge",
                 "text:log_period_inf"}


def run_cli(tmp_path, monkeypatch, case, *args, text=None):
    """``drake-admittance run ARGS [--scenario-text TEXT]`` in ``tmp_path``;
    returns (exit code, stderr)."""
    argv = ["run", *args, "--out", "out", "--no-figures"]
    if text is not None:
        argv += ["--scenario-text", os.fsdecode(text)]  # as argv decodes it
    if case in IN_SUBPROCESS:
        proc = subprocess.run(
            [sys.executable, "-m", "drake_admittance.cli",
             *(os.fsencode(a) for a in argv)],
            capture_output=True, cwd=tmp_path, timeout=120)
        return proc.returncode, proc.stderr.decode("utf-8", "replace")
    monkeypatch.chdir(tmp_path)
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = cli.main(argv)
    return code, err.getvalue()


def assert_bad_input(tmp_path, code, err, expected):
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("drake-admittance: error: "), err
    assert "Traceback" not in err
    assert expected in lines[0], lines[0]
    assert list(tmp_path.iterdir()) in ([], [tmp_path / "s.yaml"])  # nothing written


FILE_CASES = {
    "too_large": (b"s:\n  description: '" + b"x" * MAX_FILE_BYTES + b"'\n",
                  f"s.yaml: is larger than {MAX_FILE_BYTES} bytes"),
    "alias_bomb": (ALIAS_BOMB.encode(), "s.yaml: _template."),
    "not_utf8": (b"s:\n  description: caf\xe9\n", "s.yaml: is not UTF-8 text (byte 0xe9"),
    "binary": (b"s:\n  description: a\x00b\n", "s.yaml: is not a text file"),
    "duplicate_key": (b"s:\n  final_time: 1.0\n  plant: {robot: planar}\n  final_time: 2.0\n",
                      "s.yaml: s.final_time: duplicate key 'final_time' (line 2, column 3 "
                      "and line 4, column 3)"),
    "integer_key": (b"s:\n  final_time: 1.0\n1:\n  final_time: 2.0\n",
                    "s.yaml: key '1' (line 3, column 1) is an integer"),
    "null_key": (b"s:\n  final_time: 1.0\n  ~: 2.0\n", "s.yaml: s: key '~' (line 3, column 3) "
                 "is null"),
}


@pytest.mark.parametrize("case", sorted(FILE_CASES))
def test_hostile_scenario_files_are_bad_input(tmp_path, monkeypatch, case):
    data, expected = FILE_CASES[case]
    (tmp_path / "s.yaml").write_bytes(data)
    code, err = run_cli(tmp_path, monkeypatch, f"file:{case}", "s.yaml")
    assert_bad_input(tmp_path, code, err, expected)
    if case == "alias_bomb":
        assert "expands to more than" in err


TEXT_CASES = {
    "not_utf8": (b"{description: caf\xe9}", "--scenario-text: is not valid UTF-8 text"),
    "duplicate_key": (b"{final_time: 0.1, final_time: 0.2}",
                      "--scenario-text: final_time: duplicate key 'final_time'"),
    "integer_key": (b"{1: 0.1}", "--scenario-text: key '1' (line 1, column 2) is an integer"),
    "alias_bomb": (b"{_a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1], "
                   + b", ".join(b"_%d: &%c [%s]" % (i, ord("b") + i, b", ".join(
                       [b"*%c" % (ord("a") + i)] * 10)) for i in range(6))
                   + b", description: *g}",
                   "expands to more than"),
    # Found when the diagram is built (joint limits), blamed on the option.
    "build_time": (b"{final_time: 0.1, transient: 0, q0: [0.06, 3.0, 1.19, 1.94, -0.67, 1.03, "
                   b"-0.5]}",
                   "--scenario-text: q0: joint left_s1 (q0[1]) = 3 rad is outside its limits"),
    "final_time_huge": (b"{final_time: 1e308}", "--scenario-text: final_time: must be > "
                        "simulator.start_time (0.0) and at most 1e+06 s"),
    "log_period_inf": (b"{log_period: .inf}", "--scenario-text: log_period: must be finite"),
    "log_period_long": (b"{final_time: 0.1, transient: 0, log_period: 0.5}",
                        "--scenario-text: log_period: must be > 0 and at most half"),
    "control_period_inf": (b"{control_period: .inf}",
                           "--scenario-text: control_period: must be finite"),
    "control_period_long": (b"{final_time: 0.1, transient: 0, control_period: 0.5}",
                            "--scenario-text: control_period: must be at most half"),
    "realtime_nan": (b"{simulator: {target_realtime_rate: .nan}}",
                     "--scenario-text: simulator.target_realtime_rate: must be a number"),
    "payload_nan": (b"{plant: {payload_mass: .nan}}",
                    "--scenario-text: plant.payload_mass: must be a number, got nan"),
}


@pytest.mark.parametrize("case", sorted(TEXT_CASES))
def test_hostile_scenario_text_is_bad_input(tmp_path, monkeypatch, case):
    text, expected = TEXT_CASES[case]
    code, err = run_cli(tmp_path, monkeypatch, f"text:{case}",
                        "baxter_admittance" if case == "build_time" else PLANAR, text=text)
    assert_bad_input(tmp_path, code, err, expected)


# ------------------------------------------------------------ property test

FIELDS = [
    "final_time", "transient", "log_period", "control_period", "q0", "v0",
    "simulator.accuracy", "simulator.max_step_size", "simulator.target_realtime_rate",
    "simulator.start_time", "plant.payload_mass", "plant.payload_position",
    "plant.contact.point_stiffness", "plant.contact.static_friction",
    "plant.contact.dynamic_friction", "plant.contact.stiction_tolerance",
    "plant.obstacle.size", "plant.obstacle.position", "plant.obstacle.rpy_deg",
    "trajectory.offset", "controller.K", "controller.K_v", "controller.K_s",
    "controller.boundary_width", "controller.e_q_coupling", "controller.D.theta",
    "controller.G.delta", "controller.rbf.num_nodes", "controller.rbf.v_max",
    "controller.rbf.q_min", "controller.rbf.width_factor", "saturation.tau_min",
    "saturation.tau_max", "compensator.K_xi", "compensator.mu",
    "compensator.boundary_fraction", "compensator.return_rate", "observer.K_p",
    "observer.coulomb_velocity_scale", "external_torque.a", "external_torque.t_on",
    "external_torque.t_off", "plot_joints", "figures", "description",
    "robust", "controller.robust_term", "compensator.law",
]
numbers = st.one_of(
    st.floats(-1e3, 1e3), st.sampled_from([math.nan, math.inf, -math.inf, -1.0, 0.0, 1e308]),
    st.integers(-3, 3),
)
plausible = st.floats(1e-3, 0.04).map(lambda x: round(x, 3))
values = st.one_of(
    numbers,
    st.lists(numbers, min_size=0, max_size=4),  # wrong lengths among them
    st.sampled_from(["abc", "", None, True, {}, {"x": 1}, [[1.0]], ["observer"]]),
)


PER_JOINT = {"q0", "v0", "trajectory.offset", "controller.K", "controller.K_v", "controller.K_s",
             "controller.boundary_width", "controller.D.theta", "controller.G.delta",
             "saturation.tau_min", "saturation.tau_max", "compensator.K_xi", "observer.K_p",
             "external_torque.a"}
PER_AXIS = {"plant.payload_position", "plant.obstacle.size", "plant.obstacle.position",
            "plant.obstacle.rpy_deg"}


@st.composite
def changes_of_one_field(draw):
    """A field and either a plausible value of its kind or any value."""
    path = draw(st.sampled_from(FIELDS))
    if not draw(st.booleans()):
        return path, draw(values)
    x = draw(plausible)
    return path, [x] if path in PER_JOINT else [x] * 3 if path in PER_AXIS else x


def override_text(override: dict, changes) -> str:
    """``override`` with each (dotted path, value) of ``changes`` set in it,
    as one line of flow-style YAML for --scenario-text."""
    for path, value in changes:
        node = override
        parts = path.split(".")
        for part in parts[:-1]:
            if not isinstance(node.get(part), dict):
                node[part] = {}
            node = node[part]
        node[parts[-1]] = value
    return yaml.safe_dump(override, default_flow_style=True, width=1 << 20).strip()


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(changes=st.lists(changes_of_one_field(), min_size=1, max_size=3))
def test_overrides_are_valid_or_one_input_error_naming_a_field(tmp_path, changes, monkeypatch):
    monkeypatch.chdir(tmp_path)
    text = override_text({"final_time": 0.1, "transient": 0.0}, changes)
    try:
        scenario_file, name, scenario = cli.load(PLANAR, None, text)
        handles = cli.build_loaded(scenario_file, name, scenario, text)
    except ScenarioError as e:
        event("input error")
        assert e.field, str(e)  # names a field
        assert "\n" not in str(e)
    else:
        event("valid, built")
        # Valid: every number the simulation reads is finite where it must be.
        assert math.isfinite(scenario.final_time) and scenario.log_period > 0
        assert handles.n == 2
    assert list(tmp_path.iterdir()) == []  # nothing written


@settings(max_examples=100, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(changes=st.lists(changes_of_one_field(), min_size=1, max_size=3))
def test_random_overrides_through_the_command_line_run_or_fail_cleanly(
        tmp_path_factory, capsys, changes):
    """``drake-admittance run`` with the override: exit 2 with one line
    naming a field, or a run (0 ok, 1 a simulation that did not finish) that
    wrote its results directory; never a traceback, never a stray temporary
    directory."""
    work = tmp_path_factory.mktemp("cli")
    text = override_text({"final_time": 0.05, "transient": 0.0}, changes)
    out = work / "out"
    code = cli.main(["run", PLANAR, "--scenario-text", text, "--out", str(out),
                     "--no-figures", "--wall-time-limit", "60"])
    err = [line for line in capsys.readouterr().err.splitlines()
           if not line.startswith("drake-admittance: warning: ")]
    assert code in (0, 1, 2), (code, err)
    assert not any("Traceback" in line for line in err), err
    if code == 2:
        event("input error")
        assert len(err) == 1 and err[0].startswith("drake-admittance: error: "), err
        assert ": " in err[0][len("drake-admittance: error: "):]
        assert not out.exists()
    else:
        event("ran" if code == 0 else "ran, did not finish")
        assert (out / "manifest.json").is_file() and (out / "metrics.json").is_file()
    assert [p.name for p in work.iterdir() if p.name != "out"] == []  # no temporaries


# ------------------------------------------------------------ blame


def test_an_error_is_blamed_on_whichever_input_sets_the_field(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("s:\n  plant: {robot: planar}\n  final_time: 1.0\n"
                    "  controller: !AdaptiveNNConfig {K_v: [0.0]}\n")
    scenario_file = read_scenario_file(path)
    with pytest.raises(ScenarioError) as info:
        scenario_file.load("s", "{final_time: 0.5}")
    assert (info.value.source, info.value.field) == (str(path), "s.controller.K_v")
    with pytest.raises(ScenarioError) as info:
        scenario_file.load("s", "{controller: {K_v: [-1.0]}}")
    assert (info.value.source, info.value.field) == ("--scenario-text", "controller.K_v")
    # The scenario is validated once, merged: an override may repair it.
    assert scenario_file.load("s", "{controller: {K_v: [2.0]}}").controller.K_v == [2.0]
