"""The command line, run in subprocesses on short horizons, and the results
directories it writes."""

import json
import subprocess
import sys

import numpy as np
import pytest

from drake_admittance.cli import main
from drake_admittance.config.scenario_file import read_scenario_file, shipped_scenario_files
from drake_admittance.plant.robot_plant import robot_spec
from drake_admittance.results.directory import load_results

from cli_helpers import one_line as one_line_error

SHORT = "{final_time: 0.3, transient: 0.1}"
SHIPPED_SCENARIOS = [
    (path.name, name) for path in shipped_scenario_files()
    for name in read_scenario_file(path).names
]


def cli(*args, cwd=None):
    """Runs the command line in a fresh interpreter."""
    return subprocess.run(
        [sys.executable, "-m", "drake_admittance.cli", *map(str, args)],
        capture_output=True, text=True, cwd=cwd, timeout=300,
    )


def check_results_dir(directory, name):
    """Every file of the results contract, with the right shapes."""
    for f in ("scenario.yaml", "log.npz", "metrics.json"):
        assert (directory / f).is_file(), f
    results = load_results(directory)
    scenario = results.scenario
    n = robot_spec(scenario.plant.robot).num_joints
    with np.load(directory / "log.npz") as log:
        N = log["t"].shape[0]
        assert log["t"].shape == (N,) and N > 10
        for k in ("q", "v", "q_d", "q_r", "tau_cmd", "tau_applied", "tau_ext", "tau_ext_hat"):
            assert log[k].shape == (N, n), k
        assert ("xi" in log.files) == (scenario.compensator is not None)
        if "xi" in log.files:
            assert log["xi"].shape == (N, n)
        assert log["p_ee"].shape == (N, 3) and log["p_ee_d"].shape == (N, 3)
        assert log["weights_norm"].shape == (N, 3)
        assert np.all(np.isfinite(log["q"]))
    metrics = json.loads((directory / "metrics.json").read_text())
    assert metrics["status"] == "ok" and metrics["scenario_name"] == name
    for key in ("rms", "max_abs"):
        assert len(metrics["tracking_error"][key]) == n
    assert len(metrics["saturation"]["fraction"]) == n
    assert len(metrics["observer_error"]["rms"]) == n
    assert len(metrics["external_torque"]["per_joint"]) == n
    assert len(metrics["ee_error"]["min"]) == 3
    for key in ("wall_time", "real_time_factor", "num_steps", "num_derivative_evaluations"):
        assert metrics["run"][key] > 0
    assert metrics["window"]["t_start"] >= scenario.transient
    pngs = sorted(p.name for p in directory.glob("*.png"))
    assert pngs, "no figures"
    if scenario.figures:
        assert pngs == sorted(f"{k}.png" for k in scenario.figures)
    return results


@pytest.mark.parametrize("file,name", SHIPPED_SCENARIOS,
                         ids=[n for _, n in SHIPPED_SCENARIOS])
def test_run_every_shipped_scenario(tmp_path, file, name):
    out = tmp_path / name
    proc = cli("run", file, "--scenario-name", name, "--scenario-text", SHORT, "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == str(out)
    # Not a terminal: no progress; only stability warnings (if any).
    warnings = proc.stderr.splitlines()
    assert all(line.startswith("drake-admittance: warning: stability: ") for line in warnings)
    results = check_results_dir(out, name)
    assert results.t[-1] == pytest.approx(0.3)


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    """The default scenario (no file given), shortened, run from a fresh cwd."""
    cwd = tmp_path_factory.mktemp("cwd")
    proc = cli("run", "--scenario-text", SHORT, cwd=cwd)
    assert proc.returncode == 0, proc.stderr
    out = cwd / "results" / "baxter_admittance"
    assert proc.stdout.strip() == str(out.relative_to(cwd))
    return out


def test_default_run_writes_the_contract(default_run):
    check_results_dir(default_run, "baxter_admittance")


def test_loader_round_trips_the_results_dir(default_run):
    results = load_results(default_run)
    assert results.name == "baxter_admittance" and results.ok
    with np.load(default_run / "log.npz") as log:
        for k in log.files:
            np.testing.assert_array_equal(getattr(results, k), log[k])
    assert results.xi is None  # no compensator in this scenario
    assert results.metrics == json.loads((default_run / "metrics.json").read_text())
    assert results.scenario.final_time == pytest.approx(0.3)
    assert results.joint_names[0] == "left_s0"


def test_rerunning_scenario_yaml_reproduces_the_run(default_run, tmp_path):
    again = tmp_path / "again"
    proc = cli("run", default_run / "scenario.yaml", "--out", again)
    assert proc.returncode == 0, proc.stderr
    assert (again / "scenario.yaml").read_text() == (default_run / "scenario.yaml").read_text()
    with np.load(default_run / "log.npz") as a, np.load(again / "log.npz") as b:
        assert a.files == b.files
        for k in a.files:
            np.testing.assert_array_equal(a[k], b[k])


def test_plot_remakes_figures(default_run):
    pngs = sorted(default_run.glob("*.png"))
    assert pngs
    for p in pngs:
        p.unlink()
    proc = cli("plot", default_run)
    assert proc.returncode == 0, proc.stderr
    assert sorted(default_run.glob("*.png")) == pngs
    assert sorted(proc.stdout.split()) == sorted(str(p) for p in pngs)


def test_list_prints_every_scenario_and_comparison():
    proc = cli("list")
    assert proc.returncode == 0, proc.stderr
    for path in shipped_scenario_files():
        scenario_file = read_scenario_file(path)
        assert path.name in proc.stdout
        for name in [*scenario_file.names, *scenario_file.comparisons]:
            assert f"  {name} " in proc.stdout, name
        for description in scenario_file.descriptions.values():
            assert description in proc.stdout


def test_compare_a_listed_comparison(tmp_path):
    out = tmp_path / "cmp"
    proc = cli("compare", "planar_saturation_comparison", "--comparison", "planar_saturation",
               "--scenario-text", SHORT, "--out", out, "--jobs", "2")
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "comparison.json").read_text())
    members = summary["scenarios"]
    assert len(members) == 3 and set(summary["status"].values()) == {"ok"}
    for name in members:
        check_results_dir(out / name, name)
    assert sorted(p.name for p in out.glob("*.png")) == sorted(
        f"{k}.png" for k in summary["figures"])
    # The overlaid runs differ only where the scenarios do.
    a, b = (load_results(out / n) for n in ("planar_no_saturation",
                                            "planar_saturation_uncompensated"))
    assert np.max(np.abs(a.tau_applied)) > 1.65 >= np.max(np.abs(b.tau_applied)) - 1e-9
    # plot on a comparison dir redraws members and overlays.
    proc = cli("plot", out)
    assert proc.returncode == 0, proc.stderr


def test_compare_named_scenarios_in_process(tmp_path, capsys):
    out = tmp_path / "cmp"
    code = main(["compare", "planar_collision_comparison",
                 "--scenario-name", "planar_collision_admittance",
                 "--scenario-name", "planar_collision_impedance",
                 "--scenario-text", SHORT, "--out", str(out), "--workers", "1", "--no-figures"])
    assert code == 0, capsys.readouterr().err
    assert (out / "planar_collision_impedance" / "log.npz").is_file()
    assert not list(out.glob("*.png"))
    assert not list(out.glob("*/*.png"))  # nor the members' own figures




def test_bad_input_is_one_line_exit_2_in_a_subprocess(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("s:\n  plant: {robot: planar}\n  controller: !AdaptiveNNConfig {Kv: [1.0]}\n")
    proc = cli("run", bad, "--out", tmp_path / "out")
    assert proc.returncode == 2
    assert one_line_error(proc) == (
        f"drake-admittance: error: {bad}: s.controller.Kv: unknown key; valid keys of "
        "AdaptiveNNConfig: K, K_v, K_s, robust_term, boundary_width, e_q_coupling, "
        "tau_ext_feedforward, weight_update, D, C, G, rbf"
    )
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("args,expected", [
    (["run", "baxter_saturation", "--scenario-name", "nope"],
     "--scenario-name: unknown scenario 'nope'; valid: baxter_saturation_paper, "
     "baxter_saturation_uncompensated, baxter_saturation_anti_windup"),
    (["run", "--scenario-text", "{final_time: [1"], "--scenario-text: line 1"),
    (["run", "--scenario-text", "{controller: !AdaptiveNNConfig {K_v: [1.0, 2.0]}}"],
     "--scenario-text: controller.K_v: needs 1 or 7 entries"),
    (["run", "--scenario-text", "{final_time: 0.3}"],
     "--scenario-text: transient: must be in"),
    (["run", "no_such_file.yaml"], "no_such_file.yaml: no such file"),
    (["compare", "baxter_saturation", "--comparison", "nope"],
     "--comparison: unknown comparison 'nope'; valid: baxter_saturation"),
    (["compare", "baxter_saturation"], "compare: give --comparison"),
    (["plot", "/nonexistent/dir"], "/nonexistent/dir: not a directory"),
    (["run", "--bogus"], "unrecognized arguments: --bogus"),
])
def test_bad_input_messages(args, expected, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no results/ of an earlier run in the way
    assert main(args) == 2
    captured = capsys.readouterr()
    assert expected in one_line_error(captured.err)
    assert captured.out == ""


def test_previous_run_needs_overwrite(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["run", "planar_saturation_comparison", "--scenario-text",
            "{final_time: 0.1}", "--out", str(out), "--no-figures"]
    assert main(args) == 0
    first = (out / "log.npz").stat().st_mtime_ns
    capsys.readouterr()
    assert main(args) == 2
    assert "holds a previous run; pass --overwrite" in one_line_error(capsys.readouterr().err)
    assert (out / "log.npz").stat().st_mtime_ns == first
    assert main(args + ["--overwrite"]) == 0
    # No temporary directories are left beside the target.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    # A non-empty directory that is not a run is never replaced.
    other = tmp_path / "other"
    other.mkdir()
    (other / "keep.txt").write_text("x")
    capsys.readouterr()
    assert main(["run", "--out", str(other), "--overwrite"]) == 2
    assert "does not hold a previous run" in one_line_error(capsys.readouterr().err)
    assert (other / "keep.txt").is_file()


def test_simulation_failure_exits_1_and_records_it(tmp_path, capsys):
    out = tmp_path / "fail"
    text = ("{final_time: 2.0, controller: !AdaptiveNNConfig {K_v: [1000.0]}, simulator: "
            "{integration_scheme: explicit_euler, use_error_control: false, "
            "max_step_size: 0.05}}")
    with np.errstate(all="ignore"):
        code = main(["run", "planar_saturation_comparison", "--scenario-name",
                     "planar_no_saturation", "--scenario-text", text, "--out", str(out)])
    assert code == 1
    err = capsys.readouterr().err
    assert "simulation failed" in err
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "failed" and metrics["error"]
    results = load_results(out)
    assert not results.ok


def test_a_closed_stdout_pipe_is_no_traceback():
    """`drake-admittance list | head -1`: the reader leaves early."""
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-m", "drake_admittance.cli", "list"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # before the command has written anything
    err = proc.stderr.read().decode()
    proc.wait(timeout=120)
    assert "Traceback" not in err
