"""The shipped sensorless_on_a_real_arm studies: a short run of the Baxter
spec through ``drake-admittance sweep``, and the Panda spec's grid."""

import csv

import yaml

from drake_admittance.cli import main
from drake_admittance.common.resources import scenarios_dir
from drake_admittance.studies.spec import load_spec

STUDIES = scenarios_dir() / "studies"


def test_study_spec_runs_through_sweep_on_a_short_horizon(tmp_path):
    """The Baxter spec with a 0.3 s horizon, the pulse moved into it, and
    its axes cut to their first two values and zipped (method: list): the
    ideal run and the one with every imperfection and remedy."""
    spec = yaml.safe_load((STUDIES / "sensorless_on_a_real_arm_baxter.yaml").read_text())
    spec["base"]["overrides"].update({"final_time": 0.3, "transient": 0.1})
    spec["method"] = "list"
    for parameter in spec["parameters"].values():
        parameter["values"] = parameter["values"][:2]
        parameter["labels"] = parameter["labels"][:2]
    spec["parameters"]["external_torque"]["values"][1].update({"t_on": 0.15, "t_off": 0.25})
    path = tmp_path / "short.yaml"
    path.write_text(yaml.safe_dump(spec))
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "1", "--no-figures"]) == 0
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert [r["status"] for r in rows] == ["ok", "ok"]
    ideal, real = rows
    assert ideal["sensors"] == "ideal" and real["sensors"] == "realistic"
    # The pulse (5 N·m on e1) is seen, after the observer's rise.
    assert ideal["pulse.peak_estimate"] == ""
    assert float(real["pulse.estimate_ratio"]) > 0.1
    # Friction, noise and the delay make a false estimate the ideal run lacks.
    assert float(real["observer_error.max_abs[0]"]) > 10 * float(ideal["observer_error.max_abs[0]"])


def test_the_panda_study_is_the_stated_grid():
    """The Panda spec (runs where the Panda is shipped): friction {none,
    identified, x1.5} x sensors {ideal, realistic} x observer friction
    {none, identified, x1.3} x dead band {0, 0.5, 1.0} x {free space,
    pulse}, with the Panda's identified law as the preset."""
    spec = load_spec(STUDIES / "sensorless_on_a_real_arm.yaml")
    sizes = {p.path: len(p.values) for p in spec.parameters}
    assert sizes == {"external_torque": 2, "plant.joint_friction": 3, "sensors": 2,
                     "observer.friction": 3, "admittance.dead_band": 3}
    friction = {p.path: p for p in spec.parameters}["plant.joint_friction"].values
    assert friction[1] == {"model": "gaz_sigmoid", "preset": "panda_gaz2019"}
    assert friction[2]["scale"] == 1.5
