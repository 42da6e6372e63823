"""The signal registry: what the diagram logs, what a results directory holds
and what the loader accepts all follow diagram/signals.py."""

import dataclasses

import numpy as np
import pytest

from drake_admittance.config.scenario_file import load_scenario
from drake_admittance.diagram.signals import (
    BY_NAME,
    DERIVED,
    NAMES,
    SIGNALS,
    SignalError,
    check_signals,
    logged_wires,
    signals_table,
)
from drake_admittance.results.directory import Results, load_results
from drake_admittance.runs.run import run_scenario

EVERY_RUN = {s.name for s in SIGNALS if s.variants == "every run"}

CASES = [
    # shipped file, scenario, the signals it has besides those of every run
    ("planar_saturation_comparison", "planar_saturation_compensated", {"xi", "weights_norm"}),
    ("planar_collision_comparison", "planar_collision_admittance",
     {"weights_norm", "contact_force"}),
    ("baxter_wall_contact", "baxter_task_space_admittance",
     {"weights_norm", "contact_force", "x_r", "x_d", "f_hat", "sigma_min"}),
]


@pytest.mark.parametrize("file, name, optional", CASES, ids=[c[1] for c in CASES])
def test_a_run_holds_the_registry_signals_of_its_variant(tmp_path, file, name, optional):
    _, scenario = load_scenario(file, name, "{final_time: 0.1, transient: 0.0}")
    outcome = run_scenario(scenario, tmp_path / name, name=name, figures=False,
                           warn=lambda message: None)
    assert outcome.status == "ok"
    results = load_results(outcome.path)
    signals = results.signals()
    assert set(signals) == EVERY_RUN | optional
    n = results.n
    N = signals["t"].size
    for key, value in signals.items():
        if key != "t":
            assert value.shape[0] == N and value.shape[1] in BY_NAME[key].widths(n), key
    # q and v are the two halves of the plant state: v is the rate of q.
    t, q, v = signals["t"], signals["q"], signals["v"]
    rate = np.diff(q, axis=0) / np.diff(t)[:, None]
    midpoint_v = 0.5 * (v[1:] + v[:-1])
    assert np.max(np.abs(rate - midpoint_v)) < 0.05 * max(np.max(np.abs(v)), 1e-3)


def test_the_loggers_are_the_registry_wires_the_diagram_has():
    from drake_admittance.diagram.build import build_diagram

    _, scenario = load_scenario("planar_saturation_comparison", "planar_saturation_compensated")
    handles = build_diagram(scenario)
    assert list(handles.loggers) == [w for w in logged_wires()
                                     if w in {"x", "q_d", "q_r", "tau_cmd", "tau_applied",
                                              "tau_ext", "tau_ext_hat", "xi", "weights_norm"}]
    scenario.compensator = None
    assert "xi" not in build_diagram(scenario).loggers


def test_results_attributes_are_the_registry_signals():
    fields = [f.name for f in dataclasses.fields(Results)]
    assert [f for f in fields if f in BY_NAME] == list(NAMES)
    assert set(fields) - set(NAMES) == {"name", "scenario", "metrics", "path"}


def _minimal(n=2, N=4):
    signals = {"t": np.arange(N, dtype=float)}
    for s in SIGNALS:
        if s.required and s.name != "t":
            signals[s.name] = np.zeros((N, n))
    return signals


def test_check_signals_names_the_bad_signal():
    check_signals(_minimal(), 2)
    with pytest.raises(SignalError, match="^q_r: missing"):
        check_signals({k: v for k, v in _minimal().items() if k != "q_r"}, 2)
    with pytest.raises(SignalError, match="^bogus: unknown signal"):
        check_signals({**_minimal(), "bogus": np.zeros((4, 2))}, 2)
    with pytest.raises(SignalError, match=r"^f_hat: expected shape .*\(3, 6\)"):
        check_signals({**_minimal(), "f_hat": np.zeros((4, 4))}, 2)
    for width in (3, 6):
        check_signals({**_minimal(), "f_hat": np.zeros((4, width))}, 2)
    with pytest.raises(SignalError, match=r"^tau_cmd: expected shape \(4, 2\)"):
        check_signals({**_minimal(), "tau_cmd": np.zeros((4, 3))}, 2)
    with pytest.raises(SignalError, match=r"^p_ee: expected shape \(4, 3\)"):
        check_signals({**_minimal(), "p_ee": np.zeros((3, 3))}, 2)


def test_every_signal_has_one_source():
    for s in SIGNALS:
        assert s.unit and s.description and s.variants and s.source, s.name
        kinds = [bool(s.wire), bool(s.derived_from), s.name == "t"]
        assert sum(kinds) == 1, s.name
    assert {s.derived_from for s in DERIVED} <= set(NAMES)


def test_signals_table_has_one_row_per_signal():
    table = signals_table()
    lines = table.strip().splitlines()
    assert len(lines) == 2 + len(SIGNALS)
    for s, line in zip(SIGNALS, lines[2:], strict=True):
        assert line.startswith(f"| `{s.name}` | {s.shape} | {s.unit} |")
    assert "| `f_hat` | [N, 3 or 6] |" in table
    assert "| `q` | [N, n] | rad |" in table
