"""Sweeps with ``batch: K``: compatible runs simulated as one ensemble per
task, each member's results in its own ``runs/<id>`` as a single run's, a
member that fails rerun alone, and the same table as ``batch: 1``."""

import csv
import json
import re
import textwrap

import numpy as np
import pytest

from drake_admittance.cli import main
from drake_admittance.config.scenario_file import (
    dump_scenario,
    load_scenario,
    shipped_scenario_file,
)
from drake_admittance.ensemble import diagram as ensemble_diagram
from drake_admittance.studies.batches import group_runs
from drake_admittance.studies.executor import Executor
from drake_admittance.studies.spec import parse_spec
from drake_admittance.studies.sweep import run_sweep
from drake_admittance.studies.tasks import run_batch_task

NAME = "baxter_admittance"
# Study mode, short: 0.3 s of the default scenario.
BASE = (f"base: {{file: {NAME}, overrides: {{preset: study, final_time: 0.3, "
        "transient: 0.1}}\n")


def _scenario(override: str = "", final_time: float = 0.3):
    _, scenario = load_scenario(
        shipped_scenario_file(NAME), NAME,
        "{preset: study, final_time: %g, transient: 0.1%s}" % (final_time, override))
    return scenario


def _members(overrides):
    return [(f"r{k}", dump_scenario(_scenario(o), NAME)) for k, o in enumerate(overrides)]


class _Run:
    def __init__(self, run_id, scenario):
        self.id, self.scenario = run_id, scenario


def test_runs_group_by_structure_and_batch_size():
    nn = [_Run(f"a{k}", _scenario(f", observer: {{K_p: [{2 + k}.0]}}")) for k in range(5)]
    longer = _Run("b", _scenario(final_time=0.4))
    pd = _Run("c", _scenario(", controller: !PdGravityConfig {kp: [50.0], kd: [5.0]}"))
    groups = group_runs([nn[0], longer, nn[1], pd, nn[2], nn[3], nn[4]], 3)
    ids = [[r.id for r in g] for g in groups]
    # Run order kept; a longer final time and another controller are
    # other ensembles (the PD controller has none: it runs alone).
    assert ids == [["a0", "a1", "a2"], ["b"], ["c"], ["a3", "a4"]]
    assert [[r.id for r in g] for g in group_runs(nn, 1)] == [[r.id] for r in nn]


def _statuses(result):
    return {key: (r["status"], bool(r.get("ran_alone")),
                  r["metrics"].get("run", {}).get("ensemble_members"))
            for key, r in result["members"].items()}


def test_a_member_that_fails_reruns_alone_and_costs_the_others_nothing():
    # Member 1's environment torque of 1e200 N·m makes the plant's solver
    # fail at t = 0.1 s: no member's logs are non-finite, so the halves
    # rerun as ensembles until member 1 is alone.
    result = run_batch_task(_members([
        "", ", external_torque: !LinearStateTorque {a: [0.0], b: [1.0e200], t_on: 0.1, "
        "t_off: 0.2}", ", observer: {K_p: [5.0]}", ", admittance: {K_d: [10.0]}"]), NAME)
    assert _statuses(result) == {"r0": ("ok", True, None), "r1": ("failed", True, None),
                                 "r2": ("ok", False, 2), "r3": ("ok", False, 2)}
    assert "r1" in result["members"] and "NaN" in result["members"]["r1"]["error"]


def test_a_member_with_a_nan_initial_state_fails_alone():
    # The scenario loader refuses a NaN v0; a member's text may still hold
    # one (the YAML of a task): it runs alone and fails there, naming v0,
    # and the others are an ensemble of three.
    members = _members(["", ", observer: {K_p: [2.0]}", ", observer: {K_p: [4.0]}",
                        ", admittance: {K_d: [10.0]}"])
    key, text = members[2]
    members[2] = (key, re.sub(r"v0: \[[^\]]*\]", "v0: [.nan, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
                              text))
    assert ".nan" in members[2][1]
    result = run_batch_task(members, NAME)
    assert _statuses(result) == {"r0": ("ok", False, 3), "r1": ("ok", False, 3),
                                 "r2": ("failed", True, None), "r3": ("ok", False, 3)}
    assert "v0[0]" in result["members"]["r2"]["error"]


def test_a_member_whose_state_is_nan_in_the_ensemble_reruns_alone(monkeypatch):
    # A scenario that validates, and a NaN in member 2's part of the
    # ensemble's x0 after it is built: Drake refuses the state, member 2 is
    # the suspect and reruns alone (from its valid scenario: ok), the
    # others are the ensemble's without it.
    build = ensemble_diagram.build_ensemble

    def poisoned(members):
        handles = build(members)
        if handles.num_members == 4:
            n, K = handles.n, handles.num_members
            handles.x0[K * n + 2 * n] = np.nan
        return handles

    monkeypatch.setattr(ensemble_diagram, "build_ensemble", poisoned)
    result = run_batch_task(_members(["", ", observer: {K_p: [2.0]}",
                                      ", observer: {K_p: [4.0]}", ", admittance: {K_d: [10.0]}"]),
                            NAME)
    assert _statuses(result) == {"r0": ("ok", False, 3), "r1": ("ok", False, 3),
                                 "r2": ("ok", True, None), "r3": ("ok", False, 3)}


SPEC = BASE + textwrap.dedent("""\
    method: grid
    parameters:
      observer.K_p: {values: [2.0, 3.2, 5.0]}
      admittance.K_d: {values: [10.0, 20.0]}
      plant.payload_mass: {values: [0.0, 0.5]}
    metrics: [tracking_error.rms, observer_error.max_abs]
    """)


def _table(path):
    with open(path / "results.csv", newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def executor():
    with Executor(2) as ex:
        yield ex


def test_a_sweep_with_batch_4_gives_the_table_of_batch_1(tmp_path, executor):
    spec = parse_spec(SPEC, "spec.yaml")
    one = run_sweep(spec, tmp_path / "one", executor=executor, figures=False, progress=False)
    four = run_sweep(spec, tmp_path / "four", executor=executor, figures=False,
                     progress=False, batch=4)
    assert one.ok and four.ok and len(four.runs) == 12
    rows_1, rows_4 = _table(tmp_path / "one"), _table(tmp_path / "four")
    metrics = [c for c in rows_1[0] if c.startswith(("tracking_error", "observer"))]
    assert metrics
    for a, b in zip(rows_1, rows_4, strict=True):
        assert (a["id"], a["status"]) == (b["id"], b["status"])
        # Study mode: a member equals its run alone to rounding (measured:
        # metrics equal, logs within 3e-19 of each other).
        np.testing.assert_allclose([float(b[c]) for c in metrics],
                                   [float(a[c]) for c in metrics], rtol=1e-12, atol=0)
    for row in rows_4:
        run = json.loads((tmp_path / "four" / "runs" / row["id"] / "metrics.json").read_text())
        assert run["run"]["ensemble_members"] == 4
        recorded = (tmp_path / "four" / "runs" / row["id"] / "scenario.yaml").read_text()
        assert recorded == (tmp_path / "one" / "runs" / row["id"] / "scenario.yaml").read_text()


@pytest.mark.parametrize("argument, message", [
    ("0", "--batch: must be > 0, got 0"), ("257", "--batch: must be <= 256, got 257")])
def test_bad_batch_exits_2_with_one_line(tmp_path, capsys, argument, message):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC)
    code = main(["sweep", str(spec), "--out", str(tmp_path / "out"), "--batch", argument])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].endswith(message), err
    assert not (tmp_path / "out").exists()


def test_a_spec_batch_that_is_not_a_positive_integer_is_refused(tmp_path, capsys):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC + "batch: four\n")
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{spec}: batch: must be an integer" in err[0], err
