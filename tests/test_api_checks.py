"""The public Python API checks its arguments: a TypeError or ValueError
whose message starts with the argument's name, before anything runs."""

import math

import pytest

from drake_admittance import (
    DiagramConfig,
    PlantConfig,
    build_diagram,
    load_scenario,
    simulate,
)
from drake_admittance.config.scenario_file import dump_scenario

FILE, NAME = "planar_saturation_comparison", "planar_saturation_uncompensated"


@pytest.fixture(scope="module")
def handles():
    return build_diagram(DiagramConfig(plant=PlantConfig(robot="planar")))


def test_load_scenario_takes_its_override_as_text_or_a_mapping():
    _, from_text = load_scenario(FILE, NAME, override="{final_time: 0.5, q0: [0.1, 0.2]}")
    _, from_mapping = load_scenario(FILE, NAME, override={"final_time": 0.5, "q0": [0.1, 0.2]})
    _, nested = load_scenario(FILE, NAME, override={"saturation": {"tau_max": [1.0]}})
    assert dump_scenario(from_text, "s") == dump_scenario(from_mapping, "s")
    assert from_mapping.final_time == 0.5 and list(from_mapping.q0) == [0.1, 0.2]
    assert nested.saturation.tau_max == [1.0]
    assert dump_scenario(load_scenario(FILE, NAME, override=None)[1], "s") == \
        dump_scenario(load_scenario(FILE, NAME)[1], "s")


@pytest.mark.parametrize("args, kwargs, error, argument", [
    ((FILE, NAME), {"override": 3}, TypeError, "override: "),
    ((FILE, NAME), {"override": ["final_time", 1]}, TypeError, "override: "),
    ((FILE, NAME), {"override": {"final_time": object()}}, TypeError, "override: "),
    ((None,), {}, TypeError, "path: "),
    ((3,), {}, TypeError, "path: "),
    (("",), {}, ValueError, "path: "),
    ((FILE, 7), {}, TypeError, "name: "),
])
def test_load_scenario_names_a_bad_argument(args, kwargs, error, argument):
    with pytest.raises(error) as e:
        load_scenario(*args, **kwargs)
    assert str(e.value).startswith(argument), e.value


def test_a_bad_field_of_a_mapping_override_is_a_scenario_error():
    from drake_admittance.config.scenario import ScenarioError

    with pytest.raises(ScenarioError, match="final_time"):
        load_scenario(FILE, NAME, override={"final_time": -1.0})


@pytest.mark.parametrize("config, custom, error, argument", [
    (None, None, TypeError, "config: "),
    ({"plant": {"robot": "planar"}}, None, TypeError, "config: "),
    ("DiagramConfig()", None, TypeError, "config: "),
    (DiagramConfig(), {"observer": 42}, TypeError, "custom['observer']: "),
    (DiagramConfig(), {"observer": None}, TypeError, "custom['observer']: "),
    (DiagramConfig(), {"estimator": 42}, ValueError, "custom: unknown slot"),
    (DiagramConfig(), ["observer"], TypeError, "custom: "),
    (DiagramConfig(), 42, TypeError, "custom: "),
])
def test_build_diagram_names_a_bad_argument(config, custom, error, argument):
    with pytest.raises(error) as e:
        build_diagram(config, custom)
    assert str(e.value).startswith(argument), e.value


@pytest.mark.parametrize("kwargs, error, argument", [
    ({"final_time": "1"}, TypeError, "final_time: "),
    ({"final_time": None}, TypeError, "final_time: "),
    ({"final_time": True}, TypeError, "final_time: "),
    ({"final_time": [1.0]}, TypeError, "final_time: "),
    ({"final_time": -1.0}, ValueError, "final_time: "),
    ({"final_time": 0.0}, ValueError, "final_time: "),
    ({"final_time": math.nan}, ValueError, "final_time: "),
    ({"final_time": math.inf}, ValueError, "final_time: "),
    ({"final_time": 0.1, "wall_time_limit": "5"}, TypeError, "wall_time_limit: "),
    ({"final_time": 0.1, "wall_time_limit": 0}, ValueError, "wall_time_limit: "),
])
def test_simulate_names_a_bad_argument(handles, kwargs, error, argument):
    with pytest.raises(error) as e:
        simulate(handles, **kwargs)
    assert str(e.value).startswith(argument), e.value


def test_simulate_refuses_what_is_not_handles():
    with pytest.raises(TypeError, match="^handles: "):
        simulate(DiagramConfig(), final_time=1.0)


def test_simulate_still_runs_a_valid_final_time(handles):
    import numpy as np

    log = simulate(handles, final_time=np.float64(0.02))
    assert log.signals["t"][-1] == pytest.approx(0.02) and len(log.signals["t"]) > 1
