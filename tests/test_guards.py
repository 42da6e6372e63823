"""The input guards of the command line, each class through ``main``: exit
2, one short line naming the field or the file, no traceback, the user's
files byte-identical and no temporary left behind, and nothing run.

(A 400-digit integer in any number field, formulas of extreme length or
depth or value, a parameter inside a replaced one, a uniform range that
overflows, the heatmap's keys, unknown metrics, an unwritable --out,
tampered files before --resume, an immutable results.csv, a 3 GB spec, a
huge message, a hostile comparison.json, a label outside the Basic
Multilingual Plane.)"""

import json
import os
import shutil
import subprocess
import time

import pytest

from drake_admittance.studies.executor import Executor
from drake_admittance.studies.spec import load_spec
from drake_admittance.studies.sweep import run_sweep
from drake_admittance.studies.table import load_sweep

from cli_helpers import one_line, run_main

BASE = ("base: {file: planar_saturation_comparison, scenario: planar_saturation_uncompensated,"
        " overrides: {final_time: 0.05}}\n")
BIG = "9" * 400
ONE = "parameters: {saturation.tau_max: {values: [1.0]}}\n"


@pytest.fixture(scope="module")
def executor():
    with Executor(1) as ex:
        yield ex


def snapshot(root):
    """Every file under ``root`` (path -> bytes) and every directory."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for d in dirnames:
            out[os.path.join(dirpath, d)] = "dir"
        for f in filenames:
            p = os.path.join(dirpath, f)
            if os.path.islink(p):
                out[p] = os.readlink(p)
            elif os.path.getsize(p) > 1 << 24:  # a huge (sparse) file: its size and time
                out[p] = (os.path.getsize(p), os.path.getmtime(p))
            else:
                out[p] = open(p, "rb").read()
    return out


def refused(tmp_path, args, *words):
    """Runs ``main(args)``: exit 2, one line (at most 300 characters) holding
    ``words``, and the files under tmp_path as they were."""
    before = snapshot(tmp_path)
    code, err = run_main(args)
    line = one_line(err)
    assert code == 2, err
    assert len(line) <= 300, line
    for w in words:
        assert w in line, line
    assert snapshot(tmp_path) == before
    return line


def sweep_refused(tmp_path, body, *words, data=None):
    spec = tmp_path / "spec.yaml"
    if data is None:
        spec.write_text(BASE + body, encoding="utf-8")
    else:
        spec.write_bytes(data)
    line = refused(tmp_path, ["sweep", spec, "--out", tmp_path / "out", "--no-figures"],
                   f"{spec}: ", *words)
    assert not (tmp_path / "out").exists()
    return line


# ---------------------------------------------------------------- numbers


@pytest.mark.parametrize("body, field", [
    (f"seed: {BIG}\n" + ONE, "seed"),
    (f"method: random\nnum_samples: {BIG}\n" + ONE, "num_samples"),
    (f"replicas: {BIG}\n" + ONE, "replicas"),
    (f"wall_time_limit: {BIG}\n" + ONE, "wall_time_limit"),
    (f"parameters: {{saturation.tau_max: {{values: [1.0, {BIG}]}}}}\n",
     "parameters.saturation.tau_max.values[1]"),
    (f"parameters: {{_k: {{values: [-{BIG}]}}}}\n", "parameters._k.values[0]"),
    (f"parameters: {{plant.payload_mass: {{distribution: uniform, low: 0, high: {BIG}}}}}\n",
     "parameters.plant.payload_mass.high"),
    (f"parameters: {{plant.payload_mass: {{distribution: uniform, low: -{BIG}, high: 1}}}}\n",
     "parameters.plant.payload_mass.low"),
    (f"parameters: {{plant.payload_mass: {{distribution: normal, mean: {BIG}, std: 1}}}}\n",
     "parameters.plant.payload_mass.mean"),
    (f"parameters: {{plant.payload_mass: {{distribution: normal, mean: 0, std: {BIG}}}}}\n",
     "parameters.plant.payload_mass.std"),
    ("parameters: {nominal_plant.link_mass_scale: {distribution: uniform, low: 0.8, "
     f"high: 1.2, size: {BIG}}}}}\n", "parameters.nominal_plant.link_mass_scale.size"),
    ("parameters: {saturation.tau_max: {values: [0x" + "f" * 30 + "]}}\n",
     "parameters.saturation.tau_max.values[0]"),
    ("seed: " + "9" * 5000 + "\n" + ONE, "seed"),  # past int()'s own digit limit
])
def test_a_huge_integer_in_any_spec_field_is_one_line_naming_it(tmp_path, body, field):
    sweep_refused(tmp_path, body, f": {field}: ", "out of range")


def test_a_huge_integer_in_the_base_overrides_is_one_line_naming_it(tmp_path):
    data = (BASE.replace("final_time: 0.05", f"final_time: {BIG}") + ONE).encode()
    sweep_refused(tmp_path, "", ": base.overrides.final_time: ", "out of range", data=data)


@pytest.mark.parametrize("text, field", [
    (f"{{final_time: {BIG}}}", "final_time"),
    (f"{{final_time: -{BIG}}}", "final_time"),
    ("{final_time: 1e400}", "final_time"),
    (f"{{q0: [{BIG}, 0.0]}}", "q0[0]"),
    (f"{{saturation: {{tau_max: [1.0, {BIG}]}}}}", "saturation.tau_max[1]"),
    (f"{{simulator: {{max_step_size: {BIG}}}}}", "simulator.max_step_size"),
    (f"{{controller: {{K_v: [{BIG}]}}}}", "controller.K_v[0]"),
    (f"{{plot_joints: [{BIG}]}}", "plot_joints[0]"),
    ("{description: \"\\ud800\"}", "description"),
])
def test_a_huge_number_in_scenario_text_is_one_line_naming_it(tmp_path, text, field):
    out = tmp_path / "out"
    refused(tmp_path, ["run", "planar_saturation_comparison", "--scenario-text", text,
                       "--out", out, "--no-figures"], f"--scenario-text: {field}: ")
    assert not out.exists()


def test_a_huge_number_in_a_scenario_file_names_its_scenario(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(f"mine:\n  plant: {{robot: planar}}\n  final_time: {BIG}\n")
    refused(tmp_path, ["run", path, "--out", tmp_path / "out"], f"{path}: mine.final_time: ",
            "out of range")


def test_a_uniform_range_that_overflows_names_the_parameter(tmp_path):
    sweep_refused(tmp_path, "parameters: {plant.payload_mass: {distribution: uniform, "
                  "low: -1e308, high: 1e308}}\n", ": parameters.plant.payload_mass.high: ")


# --------------------------------------------------------------- formulas


@pytest.mark.parametrize("formula, what", [
    ("+".join(["_k"] * 2000), "longer than 1000"),
    ("-" * 900 + "_k", "too complex"),
    ("(" * 300 + "_k" + ")" * 300, "not an expression"),
    ("+".join(["_k"] * 300), "too complex"),
    ("exp(exp(10 * _k))", "OverflowError"),
    ("9" * 400 + " * " + "9" * 400 + " * _k", "OverflowError"),
    ("_s * 1000000000", "is not a number"),  # would build a long string
    ("_s + _s", "is not a number"),
    ("_k / (_k - _k)", "ZeroDivisionError"),
    ("True + _k", "not a number"),
    ("min()", "TypeError"),
    ("log(-_k)", "ValueError"),
])
def test_a_hostile_formula_is_one_short_line_naming_it(tmp_path, formula, what):
    body = ("parameters:\n  _k: {values: [3.0]}\n  _s: {values: [" + "x" * 200 + "]}\n"
            f"  plant.payload_mass: {{formula: \"{formula}\"}}\n")
    sweep_refused(tmp_path, body, ": parameters.plant.payload_mass.formula: ", what)


def test_a_parameter_inside_a_replaced_one_names_both(tmp_path):
    line = sweep_refused(tmp_path, "parameters:\n  compensator: {values: [null, {law: paper}]}\n"
                         "  compensator.K_v: {values: [1.0]}\n", "parameters.compensator.K_v",
                         "parameters.compensator,")
    assert ": parameters.compensator.K_v: " in line


# ---------------------------------------------------- the whole spec, first


@pytest.mark.parametrize("body, field", [
    (ONE + "heatmap: {x: saturation.tau_max, y: saturation.tau_max, metrics: 5}\n",
     "heatmap.metrics"),
    (ONE + "heatmap: {x: saturation.tau_max, y: saturation.tau_max, "
     "metrics: [saturation.fraction]}\n", "heatmap.metrics"),
    (ONE + "heatmap: {x: saturation.tau_max, y: nope}\n", "heatmap.y"),
    ("parameters: {saturation.tau_max: {values: [1.0]}, compensator: {values: [null], "
     "labels: [none]}}\nheatmap: {x: saturation.tau_max, y: saturation.tau_max, "
     "facet: compensator, baseline: none}\n", "heatmap.baseline"),
    (ONE + "metrics: [nothing.here]\n", "metrics[0]"),
    (ONE + "metrics: [tracking_error.rms, tracking_error.rmss]\n", "metrics[1]"),
    (ONE + "metrics: [\"tracking_error.rms[2]\"]\n", "metrics[0]"),  # a planar arm: 2 joints
    (ONE + "metrics: [\"contact_force.episodes[0]\"]\n", "metrics[0]"),
])
def test_the_heatmap_and_metrics_are_checked_before_any_run(tmp_path, body, field):
    start = time.monotonic()
    sweep_refused(tmp_path, body, f": {field}: ")
    assert time.monotonic() - start < 20  # nothing ran


def test_every_shipped_study_passes_the_checks():
    from drake_admittance.studies.checks import check_spec
    from drake_admittance.studies.expand import base_scenario
    from drake_admittance.studies.spec import shipped_studies

    for path in shipped_studies():
        spec = load_spec(path)
        check_spec(spec, base_scenario(spec)[1])


def test_the_known_metrics_follow_the_metric_code():
    """Every metric of a real run's metrics.json is known (a run of the
    base, and the optional sections of any run)."""
    from drake_admittance.studies.checks import known_metrics

    shipped = json.loads((_results_of_a_run() / "metrics.json").read_text())
    tree = known_metrics(_planar())

    def paths(d, prefix=""):
        for k, v in d.items():
            yield prefix + k
            if isinstance(v, dict):
                yield from paths(v, prefix + k + ".")

    assert set(paths(shipped)) <= set(paths(tree))
    assert {"compensator.max_abs_xi", "wall.normal_yield_max",
            "contact_force.episodes"} <= set(paths(tree))


def _planar():
    from drake_admittance.config.scenario_file import load_scenario

    return load_scenario("planar_saturation_comparison", "planar_saturation_uncompensated",
                         "{final_time: 0.05}")[1]


_RUN = {}


def _results_of_a_run():
    if "dir" not in _RUN:
        import tempfile

        from drake_admittance.runs.run import run_scenario

        d = tempfile.mkdtemp(prefix="guards-run-")
        _RUN["dir"] = run_scenario(_planar(), os.path.join(d, "r"), name="p",
                                   figures=False).path
    return _RUN["dir"]


# ------------------------------------------------------------ files and --out


def test_a_3_gb_spec_is_refused_without_reading_it(tmp_path):
    spec = tmp_path / "spec.yaml"
    with open(spec, "wb") as f:
        f.truncate(3 << 30)  # sparse
    start = time.monotonic()
    refused(tmp_path, ["sweep", spec, "--out", tmp_path / "out"], f"{spec}: ", "larger than")
    assert time.monotonic() - start < 5
    assert not (tmp_path / "out").exists()


def test_a_huge_message_is_capped_with_an_ellipsis(tmp_path):
    line = sweep_refused(tmp_path, ONE + "method: " + "x" * 5000 + "\n", "unknown method")
    assert line.endswith("…") and len(line) == 300


@pytest.mark.parametrize("where", ["proc", "under a file", "immutable parent"])
def test_an_unwritable_out_is_refused_before_any_run(tmp_path, where):
    spec = tmp_path / "spec.yaml"
    spec.write_text(BASE + ONE)
    if where == "proc":
        out = "/proc/drake-admittance-sweep"
    elif where == "under a file":
        (tmp_path / "file").write_text("mine")
        out = tmp_path / "file" / "out"
    else:
        parent = tmp_path / "ro"
        parent.mkdir()
        _immutable(parent)
        out = parent / "out"
    try:
        start = time.monotonic()
        refused(tmp_path, ["sweep", spec, "--out", out], "--out")
        assert time.monotonic() - start < 20
    finally:
        if where == "immutable parent":
            subprocess.run(["chattr", "-i", str(tmp_path / "ro")], check=False)
    assert not os.path.lexists(out)


def _immutable(path):
    if shutil.which("chattr") is None or subprocess.run(
            ["chattr", "+i", str(path)], capture_output=True).returncode != 0:
        if os.geteuid() == 0:
            pytest.skip("no chattr +i here, and root writes a read-only directory")
        os.chmod(path, 0o555)


# ------------------------------------------- a finished sweep, then tampered


@pytest.fixture(scope="module")
def finished(tmp_path_factory, executor):
    d = tmp_path_factory.mktemp("finished")
    spec = d / "spec.yaml"
    spec.write_text(BASE + "parameters: {saturation.tau_max: {values: [0.8, 1.65]}}\n")
    outcome = run_sweep(load_spec(spec), d / "sweep", executor=executor, progress=False,
                        figures=False)
    assert outcome.ok
    return spec, d / "sweep"


def _copy(finished, tmp_path):
    spec, sweep = finished
    shutil.copy(spec, tmp_path / "spec.yaml")
    shutil.copytree(sweep, tmp_path / "sweep", symlinks=True)
    return tmp_path / "spec.yaml", tmp_path / "sweep"


def _no_temporaries(sweep):
    left = [p for p in sweep.rglob("*") if p.name.endswith((".tmp", ".probe"))]
    assert not left, left


@pytest.mark.parametrize("damage, what", [
    ("sweep.yaml: garbage", "sweep.yaml"),
    ("sweep.yaml: list", "sweep.yaml"),
    ("sweep.yaml: binary", "sweep.yaml"),
    ("sweep.yaml: runs", "sweep.yaml: runs"),
    ("sweep.yaml: bomb", "expands to more than"),
    ("sweep.yaml: digits", "sweep.yaml"),
    ("results.csv: header", "results.csv"),
    ("results.csv: status", "results.csv: line 2"),
    ("results.csv: width", "results.csv"),
    ("results.csv: binary", "results.csv"),
    ("runs: a file", "runs"),
    ("runs: a symlink", "runs"),
])
def test_tampered_files_before_resume_are_one_line(tmp_path, finished, damage, what):
    spec, sweep = _copy(finished, tmp_path)
    target, kind = damage.split(": ")
    path = sweep / target
    if target == "runs":
        shutil.rmtree(path)
        if kind == "a file":
            path.write_text("mine")
        else:
            (tmp_path / "elsewhere").mkdir()
            path.symlink_to(tmp_path / "elsewhere")
    elif kind == "binary":
        path.write_bytes(b"\xff\xfe\x00\x01" * 100)
    elif kind == "garbage":
        path.write_text("spec: [unclosed\n")
    elif kind == "bomb":
        path.write_text("".join(f"a{i}: &a{i} [" + ", ".join(
            [f"*a{i - 1}" if i else "x"] * 9) + "]\n" for i in range(12)))
    elif kind == "digits":
        path.write_text("spec: {}\nruns: [{id: r0000, values: {x: " + "9" * 5000 + "}}]\n")
    elif kind == "list":
        path.write_text("- 1\n- 2\n")
    elif kind == "runs":
        path.write_text("spec: {}\nruns: 5\n")
    elif kind == "header":
        path.write_text("a,b\n1,2\n")
    elif kind == "status":
        path.write_text("id,status\nr0000,great\n")
    else:
        path.write_text("id,status\nr0000,ok,extra\n")
    refused(tmp_path, ["sweep", spec, "--out", sweep, "--resume", "--no-figures"],
            f"{sweep / target}", *([what] if what != target else []))
    _no_temporaries(sweep)


@pytest.mark.parametrize("damage", ["list", "status", "run", "binary", "empty"])
def test_a_damaged_metrics_json_is_no_traceback_on_resume(tmp_path, finished, executor,
                                                          damage):
    """(Which runs a resume reruns is the resume's own business; here only
    that a damaged metrics.json is read without an exception.)"""
    spec, sweep = _copy(finished, tmp_path)
    metrics = sweep / "runs" / "r0001" / "metrics.json"
    good = json.loads(metrics.read_text())
    data = {"list": b"[1, 2]", "status": json.dumps({**good, "status": 5}).encode(),
            "run": json.dumps({**good, "run": "fast"}).encode(), "binary": b"\xff\x00" * 9,
            "empty": b""}[damage]
    metrics.write_bytes(data)
    from drake_admittance.studies.checks import read_run_metrics

    assert read_run_metrics(metrics.parent) is None
    outcome = run_sweep(load_spec(spec), sweep, resume=True, executor=executor,
                        progress=False, figures=False)
    rows = load_sweep(sweep).rows
    assert [r["id"] for r in rows] == ["r0000", "r0001"] and outcome.count("ok") >= 1


def test_an_immutable_results_csv_leaves_no_temporary(tmp_path, finished):
    spec, sweep = _copy(finished, tmp_path)
    table = sweep / "results.csv"
    if subprocess.run(["chattr", "+i", str(table)], capture_output=True).returncode != 0:
        # A directory in its place fails the rename as well.
        table.unlink()
        table.mkdir()
        (table / "mine").write_text("mine")
    try:
        refused(tmp_path, ["sweep", spec, "--out", sweep, "--resume", "--no-figures"],
                "results.csv", "cannot write the sweep table")
        _no_temporaries(sweep)
        assert not list(sweep.glob(".results.*"))
    finally:
        subprocess.run(["chattr", "-i", str(table)], check=False, capture_output=True)


# ------------------------------------------------------------- comparisons


@pytest.mark.parametrize("summary, field", [
    ({"figures": ["../../x"]}, "figures[0]"),
    ({"figures": ["joint_tracking", "/etc/passwd"]}, "figures[1]"),
    ({"plot_joints": [99]}, "plot_joints[0]"),
    ({"plot_joints": [0, -1]}, "plot_joints[1]"),
    ({"plot_joints": [True]}, "plot_joints"),
])
def test_a_hostile_comparison_json_is_one_line_for_plot(tmp_path, finished, summary, field):
    _, sweep = finished
    d = tmp_path / "cmp"
    d.mkdir()
    for name, run in (("a", "r0000"), ("b", "r0001")):
        shutil.copytree(sweep / "runs" / run, d / name)
    (d / "comparison.json").write_text(json.dumps({"scenarios": ["a", "b"], **summary}))
    refused(tmp_path, ["plot", d], f"{d / 'comparison.json'}: {field}: ")
    _no_temporaries(d)


# ------------------------------------------------------------------ labels


def test_labels_outside_the_basic_plane_are_drawn_and_kept(tmp_path, executor):
    spec = tmp_path / "spec.yaml"
    spec.write_text(BASE + "parameters:\n"
                    "  saturation.tau_max: {values: [0.8, 1.65], labels: [\"😀\", \"$x^{\"]}\n"
                    "  compensator: {values: [null, {law: paper}], labels: [\"𝔸 🚀\", "
                    "\"\\t\\x85\\u2028\\x9f\\r\"]}\n"
                    "heatmap: {x: saturation.tau_max, y: compensator}\n", encoding="utf-8")
    out = tmp_path / "sweep"
    outcome = run_sweep(load_spec(spec), out, executor=executor, progress=False)
    assert outcome.ok
    rows = load_sweep(out).rows
    ODD = "\t\x85\u2028\x9f\r"  # a carriage return: quoted in the table
    assert [(r["saturation.tau_max"], r["compensator"]) for r in rows] == [
        ("😀", "𝔸 🚀"), ("😀", ODD), ("$x^{", "𝔸 🚀"), ("$x^{", ODD)]
    assert (out / "heatmap_tracking_error.rms_0.png").is_file()
    assert (out / "metric_tracking_error.rms_0.png").is_file()


def test_values_that_share_a_label_are_drawn(tmp_path, executor):
    spec = tmp_path / "spec.yaml"
    spec.write_text(BASE + "parameters:\n"
                    "  saturation.tau_max: {values: [0.8, 0.8]}\n"
                    "  compensator: {values: [null, {law: paper}], labels: [\"\", \"\"]}\n"
                    "heatmap: {x: saturation.tau_max, y: compensator}\n")
    out = tmp_path / "sweep"
    assert run_sweep(load_spec(spec), out, executor=executor, progress=False).ok
    assert (out / "metric_tracking_error.rms_0.png").is_file()
    assert (out / "heatmap_tracking_error.rms_0.png").is_file()


def test_a_large_record_of_many_runs_is_read(tmp_path):
    """The record's guard is not the scenario files' 20 000-node limit: a
    sweep of many runs (with the aliases safe_dump writes for shared
    values) reads back."""
    import yaml

    from drake_admittance.studies.checks import read_record

    shared = {"law": "paper", "K_v": [1.0, 2.0]}
    runs = [{"id": f"r{i:05d}", "values": {"compensator": shared, "x": float(i)},
             "override": {"compensator": shared, "saturation": {"tau_max": [1.0]}}}
            for i in range(5000)]
    (tmp_path / "sweep.yaml").write_text(yaml.safe_dump({"spec": {"a": 1}, "runs": runs}))
    assert len(read_record(tmp_path)["runs"]) == 5000
