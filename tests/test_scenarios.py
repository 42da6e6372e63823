"""Scenario files: loading, errors naming the field, overrides, round trips."""

import dataclasses
import typing

import pytest

from drake_admittance.config.scenario import DEFAULT_SCENARIO_FILE, Scenario, ScenarioError
from drake_admittance.config.scenario_file import (
    apply_override,
    dump_scenario,
    load_scenario,
    read_scenario_file,
    resolve_scenario_path,
    shipped_scenario_files,
)
from drake_admittance.controllers.adaptive_impedance import AdaptiveImpedanceConfig
from drake_admittance.controllers.adaptive_nn import AdaptiveNNConfig
from drake_admittance.diagram.build import DiagramConfig, build_diagram
from drake_admittance.systems.external_torque import ConstantTorque, LinearStateTorque

SHIPPED = shipped_scenario_files()
SHIPPED_SCENARIOS = [
    (path, name) for path in SHIPPED for name in read_scenario_file(path).names
]


def _ids(items):
    return [f"{p.stem}:{n}" for p, n in items]


def write(tmp_path, text, name="s.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


MINIMAL = """
_base: &base
  plant: {robot: planar}
  final_time: 1.0
good:
  <<: *base
  description: "a planar run"
"""


def test_the_expected_files_are_shipped():
    names = {p.name for p in SHIPPED}
    assert names == {
        "baxter_nn_tracking.yaml", "baxter_saturation.yaml", "baxter_admittance.yaml",
        "planar_saturation_comparison.yaml", "planar_collision_comparison.yaml",
        "baxter_wall_contact.yaml", "iiwa14.yaml", "panda.yaml", "arms_admittance.yaml",
    }
    assert resolve_scenario_path(None).name == DEFAULT_SCENARIO_FILE


@pytest.mark.parametrize("path,name", SHIPPED_SCENARIOS, ids=_ids(SHIPPED_SCENARIOS))
def test_every_shipped_scenario_loads_and_builds(path, name):
    scenario_file = read_scenario_file(path)
    scenario = scenario_file.load(name)
    assert scenario.description and "\n" not in scenario.description
    config = scenario.diagram_config()
    assert type(config) is DiagramConfig
    handles = build_diagram(config)
    assert handles.n == scenario.num_joints
    # Building never mutates the scenario.
    assert dump_scenario(scenario, name) == dump_scenario(scenario_file.load(name), name)


@pytest.mark.parametrize("path,name", SHIPPED_SCENARIOS, ids=_ids(SHIPPED_SCENARIOS))
def test_resolved_scenario_round_trips(tmp_path, path, name):
    _, scenario = load_scenario(path, name, override="{final_time: 0.5, transient: 0.0}")
    text = dump_scenario(scenario, name)
    reloaded_name, reloaded = load_scenario(write(tmp_path, text), None)
    assert reloaded_name == name
    assert dump_scenario(reloaded, name) == text
    assert reloaded.diagram_config() == scenario.diagram_config()


def test_paper_numbers_in_shipped_scenarios():
    _, nn = load_scenario(resolve_scenario_path("baxter_nn_tracking"))
    assert nn.q0 == [0.06, -1.0, 1.19, 1.94, -0.67, 1.03, -0.5]
    assert nn.controller.K_v == [5.0, 6.0, 5.0, 4.0, 1.0, 1.0, 1.0]
    assert nn.controller.D.theta == [0.01] and nn.controller.G.delta == [15.0]
    _, adm = load_scenario(resolve_scenario_path(None))
    assert isinstance(adm.external_torque, LinearStateTorque)
    assert (adm.external_torque.t_on, adm.external_torque.t_off) == (13.0, 15.0)
    assert adm.admittance.M_d == [5.0] and adm.observer.K_p == [3.2]
    sat = read_scenario_file(resolve_scenario_path("baxter_saturation"))
    paper = sat.load("baxter_saturation_paper")
    assert paper.saturation.tau_max == [2.2, 5.0, 5.0, 5.0, 5.0, 5.0, 5.0]
    assert paper.compensator.K_xi == [25.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    assert sat.load("baxter_saturation_uncompensated").compensator is None
    collision = read_scenario_file(resolve_scenario_path("planar_collision_comparison"))
    assert isinstance(collision.load("planar_collision_impedance").controller,
                      AdaptiveImpedanceConfig)


def test_scenario_has_every_diagram_config_field():
    hints = typing.get_type_hints(Scenario)
    for f in dataclasses.fields(DiagramConfig):
        assert f.name in hints
        assert hints[f.name] == typing.get_type_hints(DiagramConfig)[f.name], f.name


def test_templates_and_merge_keys(tmp_path):
    scenario_file = read_scenario_file(write(tmp_path, MINIMAL))
    assert scenario_file.names == ["good"]
    scenario = scenario_file.load("good")
    assert scenario.plant.robot == "planar" and scenario.final_time == 1.0
    # Admittance is off unless a scenario sets it (DiagramConfig's default too).
    assert scenario.admittance is None


def test_typo_in_a_key_is_rejected_naming_the_key(tmp_path):
    path = write(tmp_path, MINIMAL + "  controler: {}\n")
    with pytest.raises(ScenarioError) as info:
        read_scenario_file(path).load("good")
    assert info.value.source == str(path)
    assert info.value.field == "good.controler"
    assert "unknown key" in str(info.value)

    path = write(tmp_path, MINIMAL + "  controller: !AdaptiveNNConfig {K_vv: [1.0]}\n")
    with pytest.raises(ScenarioError, match=r"good\.controller\.K_vv: unknown key"):
        read_scenario_file(path).load("good")


@pytest.mark.parametrize("text,field", [
    ("  controller: !NoSuchController {}\n", "good.controller"),
    ("  plant: {robot: kuka}\n", "good.plant.robot"),
    ("  final_time: [1.0]\n", "good.final_time"),
    ("  q0: 1.0\n", "good.q0"),
    ("  plant: {obstacle: {size: fat}}\n", "good.plant.obstacle.size"),
    ("  simulator: {acuracy: 1.0}\n", "good.simulator.acuracy"),
    ("  final_time: -1.0\n", "good.final_time"),
    ("  transient: 5.0\n", "good.transient"),
    ("  figures: [nope]\n", "good.figures[0]"),
    ("  simulator: {integration_scheme: rk4}\n", "good.simulator.integration_scheme"),
])
def test_bad_values_name_the_field(tmp_path, text, field):
    with pytest.raises(ScenarioError) as info:
        read_scenario_file(write(tmp_path, MINIMAL + text)).load("good")
    assert info.value.field == field


def test_yaml_syntax_error_names_the_line(tmp_path):
    with pytest.raises(ScenarioError, match="line 3.*YAML syntax error"):
        read_scenario_file(write(tmp_path, "a:\n  b: 1\n c: [\n"))


def test_unknown_scenario_name_lists_the_valid_ones(tmp_path):
    with pytest.raises(ScenarioError, match="unknown scenario 'bad'; valid: good"):
        read_scenario_file(write(tmp_path, MINIMAL)).load("bad")


def test_comparisons_are_checked(tmp_path):
    text = MINIMAL + "comparisons:\n  c: {scenarios: [good, missing]}\n"
    with pytest.raises(ScenarioError) as info:
        read_scenario_file(write(tmp_path, text))
    assert info.value.field == "comparisons.c.scenarios[1]"
    text = MINIMAL + "comparisons:\n  c: {scenarios: [good], figurs: []}\n"
    with pytest.raises(ScenarioError, match=r"comparisons\.c\.figurs: unknown key"):
        read_scenario_file(write(tmp_path, text))


def test_every_shipped_comparison_lists_scenarios_of_its_file():
    count = 0
    for path in SHIPPED:
        scenario_file = read_scenario_file(path)
        for comparison in scenario_file.comparisons.values():
            assert len(comparison.scenarios) >= 2
            assert set(comparison.scenarios) <= set(scenario_file.names)
            count += 1
    assert count >= 4


def test_overrides_merge_over_the_loaded_scenario():
    path = resolve_scenario_path("baxter_nn_tracking")
    _, base = load_scenario(path)
    _, merged = load_scenario(
        path, override="{final_time: 0.5, transient: 0.1, "
        "controller: !AdaptiveNNConfig {K_s: [0.5]}, saturation: {enabled: true}}"
    )
    assert merged.final_time == 0.5 and merged.transient == 0.1
    assert merged.controller.K_s == [0.5]
    # Everything not mentioned is kept, down to nested fields.
    assert merged.controller.K_v == base.controller.K_v
    assert merged.controller.boundary_width == base.controller.boundary_width
    assert merged.saturation.enabled and merged.saturation.tau_max == base.saturation.tau_max
    assert merged.q0 == base.q0
    # Lists replace rather than merge.
    _, short = load_scenario(path, override="{q0: [0.1]}")
    assert short.q0 == [0.1]


def test_override_leaves_the_input_unchanged():
    _, base = load_scenario(resolve_scenario_path(None))
    before = dump_scenario(base, "x")
    apply_override(base, "{final_time: 30.0, admittance: {K_d: [5.0]}}")
    assert dump_scenario(base, "x") == before


def test_override_errors_name_the_field():
    _, base = load_scenario(resolve_scenario_path(None))
    with pytest.raises(ScenarioError) as info:
        apply_override(base, "{controller: {K_vv: [1.0]}}")
    assert (info.value.source, info.value.field) == ("--scenario-text", "controller.K_vv")
    with pytest.raises(ScenarioError, match="must be a YAML mapping"):
        apply_override(base, "[1, 2]")
    with pytest.raises(ScenarioError, match="final_time"):
        apply_override(base, "{final_time: 0.0}")


def test_untagged_override_cannot_switch_a_union_variant():
    _, base = load_scenario(resolve_scenario_path(None))
    constant = apply_override(base, "{external_torque: !ConstantTorque {value: [1.0]}}")
    assert isinstance(constant.external_torque, ConstantTorque)
    # Untagged means the first alternative (LinearStateTorque): refused.
    with pytest.raises(ScenarioError, match="write the tag") as info:
        apply_override(constant, "{external_torque: {t_on: 1.0}}")
    assert info.value.field == "external_torque"
    tagged = apply_override(constant, "{external_torque: !ConstantTorque {t_on: 1.0}}")
    assert tagged.external_torque.value == [1.0] and tagged.external_torque.t_on == 1.0
    # Untagged over the first alternative merges as usual.
    merged = apply_override(base, "{controller: {K_s: [1.0]}}")
    assert isinstance(merged.controller, AdaptiveNNConfig) and merged.controller.K_s == [1.0]
    # null switches an Optional or nullable union off.
    assert apply_override(base, "{external_torque: null}").external_torque is None
    assert apply_override(base, "{admittance: null}").admittance is None


def test_optional_off_round_trips(tmp_path):
    """Drake's dump leaves out None Optionals of one alternative and writes
    ``null`` for a union of several (admittance: joint or task space);
    Scenario's admittance defaults to None so that either means off again
    on reload."""
    _, base = load_scenario(resolve_scenario_path(None))
    assert base.admittance is not None
    off = apply_override(base, "{admittance: null}")
    text = dump_scenario(off, "off")
    assert [line for line in text.splitlines() if "admittance" in line] in (
        [], ["  admittance: null"])
    _, reloaded = load_scenario(write(tmp_path, text))
    assert reloaded.admittance is None


def test_missing_file_and_unknown_shipped_name(tmp_path):
    with pytest.raises(ScenarioError, match="no such file"):
        resolve_scenario_path(str(tmp_path / "nope.yaml"))
    with pytest.raises(ScenarioError, match="no such file"):
        resolve_scenario_path("not_a_shipped_file")
    assert resolve_scenario_path("baxter_saturation").name == "baxter_saturation.yaml"
