"""A property of ``drake-admittance sweep`` over random specs (random keys,
numbers with huge integers, inf and nan, nested and clashing parameter
paths, labels of any Unicode, formulas): it ends either in exit 2 with one
line of at most 300 characters and nothing written, or in a completed sweep
whose results.csv agrees with every run directory's metrics.json and
manifest.

Most specs fail validation (fast); those that pass run a tiny planar base
(0.05 s) on one in-process worker shared by all examples."""

import json
import math
import shutil
import tempfile
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from drake_admittance.results.store import read_manifest
from drake_admittance.studies import sweep as sweep_module
from drake_admittance.studies.executor import Executor
from drake_admittance.studies.table import load_sweep, metric_value

from cli_helpers import one_line, run_main

BASE = {"file": "planar_saturation_comparison", "scenario": "planar_saturation_uncompensated",
        "overrides": {"final_time": 0.05}}
HUGE = st.sampled_from([10**400, -(10**400), 2**53 + 1, 1e308, -1e308, 1e-320])
NUMBER = st.one_of(HUGE, st.integers(-3, 3), st.floats(allow_nan=True, allow_infinity=True),
                   HUGE, st.floats(0.5, 2.0))
ANY_TEXT = st.text(st.characters(blacklist_categories=()), max_size=12)
PATHS = st.one_of(st.sampled_from(["saturation.tau_max", "plant.payload_mass", "_k",
                                   "compensator", "compensator.K_v", "admittance.K_d",
                                   "saturation", "plant", "nominal_plant.link_mass_scale"]),
                  ANY_TEXT)
SANE_VALUES = st.lists(st.floats(0.5, 2.0), min_size=1, max_size=2, unique=True)


@st.composite
def formulas(draw):
    """A formula from a small grammar over _k and numbers, or any text."""
    if draw(st.booleans()):
        return draw(ANY_TEXT)
    terms = draw(st.lists(st.one_of(st.sampled_from(["_k", "pi", "saturation.tau_max"]),
                                    NUMBER.map(repr)), min_size=1, max_size=4))
    ops = draw(st.lists(st.sampled_from([" + ", " - ", " * ", " / "]),
                        min_size=len(terms) - 1, max_size=len(terms) - 1))
    text = terms[0] + "".join(o + t for o, t in zip(ops, terms[1:], strict=True))
    wrap = draw(st.sampled_from(["{}", "sqrt(abs({}))", "exp({})", "min({}, 2.0)",
                                 "(" * 60 + "{}" + ")" * 60, "{}" + " + 1" * 400]))
    return wrap.format(text)


@st.composite
def parameters(draw):
    kind = draw(st.sampled_from(["values", "sane", "uniform", "normal", "formula", "junk"]))
    if kind == "sane":
        values = draw(SANE_VALUES)
        p = {"values": values}
        if draw(st.booleans()):
            p["labels"] = draw(st.lists(ANY_TEXT, min_size=len(values), max_size=len(values)))
        return p
    if kind == "values":
        return {"values": draw(st.lists(NUMBER, min_size=0, max_size=3))}
    if kind == "uniform":
        return {"distribution": "uniform", "low": draw(NUMBER), "high": draw(NUMBER)}
    if kind == "normal":
        return {"distribution": "normal", "mean": draw(NUMBER), "std": draw(NUMBER)}
    if kind == "formula":
        return {"formula": draw(formulas())}
    return draw(st.dictionaries(ANY_TEXT, NUMBER, max_size=2))


@st.composite
def specs(draw):
    spec = {"base": dict(BASE)}
    if draw(st.booleans()):  # a spec that can pass: a sane axis first
        spec["parameters"] = {"saturation.tau_max": {"values": draw(SANE_VALUES)}}
        if draw(st.booleans()):
            spec["parameters"]["_k"] = {"values": [draw(st.floats(0.5, 2.0))]}
            spec["parameters"]["plant.payload_mass"] = {"formula": draw(formulas())}
        elif draw(st.booleans()):
            labels = draw(st.lists(ANY_TEXT, min_size=2, max_size=2))
            spec["parameters"]["compensator"] = {"values": [None, {"law": "paper"}],
                                                 "labels": labels}
    else:
        spec["parameters"] = draw(st.dictionaries(PATHS, parameters(), max_size=3))
    for key, value in draw(st.dictionaries(
            st.sampled_from(["seed", "replicas", "wall_time_limit", "method", "num_samples"]),
            NUMBER, max_size=1)).items():
        spec[key] = value
    if draw(st.integers(0, 4)) == 0:
        spec[draw(ANY_TEXT)] = draw(NUMBER)
    if draw(st.integers(0, 3)) == 0:
        spec["metrics"] = draw(st.lists(st.one_of(
            st.sampled_from(["tracking_error.rms", "saturation.fraction_whole_run[0]",
                             "nothing.here", "tracking_error.rms[9]"]), ANY_TEXT),
            min_size=1, max_size=2))
    return spec


@pytest.fixture(scope="module")
def engine():
    with Executor(1) as ex:
        real = sweep_module.run_sweep

        def shared(spec, out, **kwargs):
            kwargs.update(executor=ex, progress=False, dashboard=False, on_dashboard=None)
            return real(spec, out, **kwargs)

        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(sweep_module, "run_sweep", shared)
            yield


def _agrees(out: Path) -> None:
    """results.csv against every run directory: the status, the metrics and
    a manifest of the same status."""
    table = load_sweep(out)
    metric_columns = [c for c in table.columns if c not in ("id", "status", "wall_time",
                                                            "error")
                      and any(c.startswith(m) for m in ("tracking_error", "saturation"))]
    for row in table.rows:
        run = out / "runs" / row["id"]
        metrics = json.loads((run / "metrics.json").read_text())
        assert metrics["status"] == row["status"], row
        manifest = read_manifest(run)
        assert manifest is not None and manifest["status"] == row["status"]
        for column in metric_columns:
            value = metric_value(metrics, column)
            if isinstance(value, float):
                assert math.isclose(float(row[column]), value), (column, row)


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                 HealthCheck.function_scoped_fixture])
@given(spec=specs(), figures=st.booleans())
def test_a_sweep_is_one_line_or_a_table_that_agrees(engine, spec, figures):
    d = Path(tempfile.mkdtemp(prefix="sweep-property-"))
    try:
        path = d / "spec.yaml"
        path.write_text(yaml.safe_dump(spec), encoding="ascii")  # escapes any Unicode
        out = d / "out"
        code, err = run_main(["sweep", path, "--out", out, *([] if figures else
                                                             ["--no-figures"])])
        if code == 2:
            line = one_line(err)
            assert len(line) <= 300, line
            assert not out.exists(), line
            assert path.read_text(encoding="ascii") == yaml.safe_dump(spec)
        else:
            assert code in (0, 1), err
            assert "Traceback" not in err, err
            _agrees(out)
            assert (out / "status_counts.png").is_file() == figures
    finally:
        shutil.rmtree(d, ignore_errors=True)
