"""Bad input, stability warnings, failing, timed-out and
interrupted runs, determinism, and a fuzz test of scenario overrides."""

import json
import math
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import drake_admittance.common.resources as resources
from drake_admittance.cli import main
from drake_admittance.results.directory import load_results

from cli_helpers import one_line as one_line_error
from cli_helpers import run_main

PLANAR = "planar_saturation_comparison"
QUICK = "final_time: 0.05, transient: 0"


def cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "drake_admittance.cli", *map(str, args)],
        capture_output=True, text=True, cwd=cwd, timeout=300,
    )






def metrics_of(directory: Path) -> dict:
    return json.loads((directory / "metrics.json").read_text())


# ------------------------------------------------------------------ bad input


def test_yaml_syntax_error_in_a_file_subprocess(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("s:\n  plant: {robot: planar\n  final_time: 1.0\n")
    proc = cli("run", bad, "--out", tmp_path / "out")
    assert proc.returncode == 2
    line = one_line_error(proc.stderr)
    assert f"error: {bad}: line " in line and "YAML syntax error" in line
    assert not (tmp_path / "out").exists()


def test_wrong_length_vector_subprocess(tmp_path):
    proc = cli("run", "baxter_admittance", "--scenario-text",
               "{controller: !AdaptiveNNConfig {K_v: [1.0, 2.0, 3.0]}}", "--out", tmp_path / "o")
    assert proc.returncode == 2
    assert one_line_error(proc.stderr).endswith(
        "error: --scenario-text: controller.K_v: needs 1 or 7 entries (one per joint), got 3")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("file,text,expected", [
    (PLANAR, "{controller: !AdaptiveNNConfig {K_vv: [1.0]}}",
     "--scenario-text: controller.K_vv: unknown key"),
    (PLANAR, "{controller: !AdaptiveNNConfig {K_v: [0.0]}}",
     "--scenario-text: controller.K_v: must be > 0"),
    ("baxter_admittance", "{observer: !MomentumObserverConfig {K_p: [-1.0]}}",
     "--scenario-text: observer.K_p: must be > 0"),
    (PLANAR, "{saturation: {tau_min: [5.0], tau_max: [5.0]}}",
     "--scenario-text: saturation.tau_max: must be > tau_min on every joint"),
    (PLANAR, "{compensator: {mu: 0.0}}", "--scenario-text: compensator.mu: must be > 0"),
    (PLANAR, "{compensator: {mu: -1.0}}", "compensator.mu: must be > 0"),
    ("baxter_admittance", "{external_torque: {t_on: -1.0}}",
     "--scenario-text: external_torque.t_on: must be >= 0"),
    ("baxter_admittance", "{external_torque: {t_on: 2.0, t_off: 1.0}}",
     "--scenario-text: external_torque.t_off: must be later than t_on"),
    (PLANAR, "{simulator: {start_time: 1.0}}",
     "--scenario-text: final_time: must be > simulator.start_time (1.0)"),
    (PLANAR, "{simulator: {start_time: -1.0}}",
     "--scenario-text: simulator.start_time: must be in [0, 1e+06] s"),
    ("baxter_admittance", "{q0: [0.06, 3.0, 1.19, 1.94, -0.67, 1.03, -0.5]}",
     "--scenario-text: q0: joint left_s1 (q0[1]) = 3 rad is outside its limits"),
    (PLANAR, "{plant: {obstacle: {size: [0.2, 0.2, 0.2], position: [0.4, 0.0, 0.0]}}}",
     "--scenario-text: plant.obstacle: overlaps the robot at the initial "
     "configuration (body link"),
])
def test_bad_input_is_one_line_naming_file_and_field(tmp_path, file, text, expected):
    out = tmp_path / "out"
    code, err = run_main(["run", file, "--scenario-text", f"{{{QUICK}, " + text[1:],
                          "--out", out, "--no-figures"])
    assert code == 2
    line = one_line_error(err)
    assert expected in line, line
    assert not out.exists()


def test_obstacle_just_clear_of_the_robot_is_accepted(tmp_path):
    # The planar arm lies along +x up to 0.66 m; a box beyond its tip is fine.
    code, err = run_main(["run", PLANAR, "--scenario-text",
                          "{" + QUICK + ", plant: {obstacle: {size: [0.1, 0.1, 0.1], "
                          "position: [0.8, 0.0, 0.0]}}}", "--out", tmp_path / "o",
                          "--no-figures"])
    assert code == 0, err


def test_unknown_scenario_name_lists_the_valid_ones(capsys):
    assert main(["run", PLANAR, "--scenario-name", "nope"]) == 2
    assert one_line_error(capsys.readouterr().err).endswith(
        "--scenario-name: unknown scenario 'nope'; valid: planar_saturation_compensated, "
        "planar_saturation_uncompensated, planar_no_saturation")


def test_missing_model_file(tmp_path, monkeypatch):
    """The installed models folder without the robot's file."""
    real = resources._package_dir
    empty = tmp_path / "models"
    empty.mkdir()
    monkeypatch.setattr(resources, "_package_dir",
                        lambda sub: empty if sub == "models" else real(sub))
    code, err = run_main(["run", PLANAR, "--scenario-text", f"{{{QUICK}}}",
                          "--out", tmp_path / "out"])
    assert code == 2
    line = one_line_error(err)
    assert "planar_saturation_compensated.plant.robot: model file not found:" in line
    assert str(empty / "planar_two_link.urdf") in line


def test_bad_wall_time_limit(capsys):
    assert main(["run", PLANAR, "--wall-time-limit", "0"]) == 2
    assert "run: --wall-time-limit: must be > 0" in one_line_error(capsys.readouterr().err)


# ------------------------------------------------------------------ warnings


def test_stability_warnings_are_printed_and_recorded(tmp_path):
    out = tmp_path / "paper"
    code, err = run_main(["run", "baxter_saturation", "--scenario-name",
                          "baxter_saturation_paper", "--scenario-text", f"{{{QUICK}}}",
                          "--out", out, "--no-figures"])
    assert code == 0, err
    lines = err.strip().splitlines()
    assert lines and all(line.startswith("drake-admittance: warning: ") for line in lines)
    warnings = metrics_of(out)["warnings"]
    assert len(warnings) == len(lines)
    assert any("2K_ξ − I − K_vᵀK_v ≥ 0 violated on left_s1" in w for w in warnings)


def test_no_warnings_recorded_when_conditions_hold(tmp_path):
    out = tmp_path / "ok"
    code, err = run_main(["run", PLANAR, "--scenario-name", "planar_no_saturation",
                          "--scenario-text", f"{{{QUICK}}}", "--out", out, "--no-figures"])
    assert code == 0 and err == ""
    assert metrics_of(out)["warnings"] == []


# ------------------------------------------------------------------ failing runs

DIVERGE = ("{final_time: 2.0, transient: 0, controller: !AdaptiveNNConfig {K_v: [1.0e6]}, "
           "simulator: {integration_scheme: explicit_euler, use_error_control: false, "
           "max_step_size: 0.05}}")


def test_diverging_run_stops_early_with_partial_logs(tmp_path):
    out = tmp_path / "diverge"
    with np.errstate(all="ignore"):
        code, err = run_main(["run", PLANAR, "--scenario-name", "planar_no_saturation",
                              "--scenario-text", DIVERGE, "--out", out,
                              "--wall-time-limit", "30"])
    assert code == 1
    assert "drake-admittance: simulation failed: " in err and "Traceback" not in err
    metrics = metrics_of(out)
    assert metrics["status"] == "failed"
    # Drake's own check of the actuation input or the simulation's check of
    # the state between chunks, whichever sees the NaN first.
    assert "non-finite" in metrics["error"] or "NaN" in metrics["error"]
    assert 0 < metrics["simulated_time_reached"] < 2.0
    with np.load(out / "log.npz") as log:
        assert 0 < log["t"][-1] < 2.0
        assert log["t"][-1] <= metrics["simulated_time_reached"]
    assert not load_results(out).ok
    assert sorted(p.name for p in tmp_path.iterdir()) == ["diverge"]


def test_nan_reaching_a_drake_check_fails_the_run_with_finite_logs(tmp_path):
    """Explicit Euler at 1 ms diverges on the Baxter within 50 ms; the NaN
    first reaches the observer's nominal plant, whose check pydrake reports
    as SystemExit. The run still fails cleanly, logs cut before the NaN."""
    out = tmp_path / "nan"
    with np.errstate(all="ignore"):
        code, err = run_main(["run", "baxter_nn_tracking", "--scenario-text",
                              "{final_time: 1.0, transient: 0.0, simulator: {integration_scheme: "
                              "explicit_euler}}", "--out", out, "--no-figures"])
    assert code == 1 and "simulation failed" in err and "Traceback" not in err
    metrics = metrics_of(out)
    assert metrics["status"] == "failed" and "non-finite" in metrics["error"]
    assert 0 < metrics["simulated_time_reached"] < 1.0
    with np.load(out / "log.npz") as log:
        assert log["t"].size > 0
        assert all(np.isfinite(log[k]).all() for k in log.files)


def test_a_late_start_time_runs_from_there():
    from drake_admittance.diagram.build import DiagramConfig, build_diagram
    from drake_admittance.diagram.simulate import default_simulator_config, simulate
    from drake_admittance.plant.robot_plant import PlantConfig

    config = default_simulator_config()
    config.start_time = 1.0
    handles = build_diagram(DiagramConfig(plant=PlantConfig(robot="planar")))
    log = simulate(handles, final_time=1.3, simulator_config=config)
    t = log.signals["t"]
    assert t[0] == 1.0 and t[-1] == pytest.approx(1.3)
    np.testing.assert_allclose(np.diff(t), handles.config.log_period, rtol=1e-9)


def test_non_finite_state_that_reaches_no_port_fails_the_run():
    """A state that turns NaN without reaching the plant's input (a custom
    compensator whose ξ output stays zero) is caught between chunks."""
    from pydrake.systems.framework import LeafSystem

    from drake_admittance.diagram.build import DiagramConfig, build_diagram
    from drake_admittance.diagram.simulate import SimulationFailure, simulate
    from drake_admittance.plant.robot_plant import PlantConfig

    class BlowsUp(LeafSystem):
        def __init__(self):
            super().__init__()
            self.DeclareVectorInputPort("e_v", 2)
            self.DeclareContinuousState(1)
            self.DeclareVectorOutputPort("xi", 2, lambda c, o: o.SetFromVector(np.zeros(2)))

        def DoCalcTimeDerivatives(self, context, derivatives):
            t = context.get_time()
            derivatives.get_mutable_vector().SetAtIndex(0, np.nan if t > 0.02 else 0.0)

    handles = build_diagram(DiagramConfig(plant=PlantConfig(robot="planar")),
                            custom={"compensator": BlowsUp()})
    with pytest.raises(SimulationFailure, match="non-finite") as failure:
        simulate(handles, final_time=1.0)
    assert 0.02 < failure.value.log.final_time < 1.0


def test_wall_time_limit_ends_the_run_with_status_timeout(tmp_path):
    out = tmp_path / "slow"
    code, err = run_main(["run", "baxter_admittance", "--scenario-text",
                          "{final_time: 20.0, transient: 0}", "--out", out,
                          "--wall-time-limit", "0.3"])
    assert code == 1
    assert "simulation timed out" in err
    metrics = metrics_of(out)
    assert metrics["status"] == "timeout" and "wall-clock limit" in metrics["error"]
    assert metrics["run"]["wall_time"] < 5.0
    with np.load(out / "log.npz") as log:
        assert 0 < log["t"][-1] < 20.0


def test_wall_time_limit_holds_when_one_log_period_takes_longer(tmp_path):
    """The literal sgn in continuous time crawls (seconds of wall time per
    millisecond simulated): the limit is still checked at every step."""
    out = tmp_path / "crawl"
    code, err = run_main(["run", "baxter_nn_tracking", "--scenario-text",
                          "{final_time: 2.0, transient: 0, control_period: 0.0, "
                          "controller: {robust_term: sign}}", "--out", out,
                          "--no-figures", "--wall-time-limit", "1.0"])
    assert code == 1 and "simulation timed out" in err
    metrics = metrics_of(out)
    assert metrics["status"] == "timeout"
    assert metrics["run"]["wall_time"] < 1.5
    assert 0 < metrics["simulated_time_reached"] < 0.005


def test_compare_with_one_failing_variant(tmp_path):
    src = tmp_path / "two.yaml"
    src.write_text(
        "_b: &b\n  plant: {robot: planar}\n  final_time: 0.3\n"
        "  simulator: {integration_scheme: explicit_euler, use_error_control: false, "
        "max_step_size: 0.05}\n"
        "good:\n  <<: *b\n  controller: !AdaptiveNNConfig {K_v: [1.0], K: [1.0]}\n"
        "  simulator: {integration_scheme: runge_kutta3}\n"
        "bad:\n  <<: *b\n  controller: !AdaptiveNNConfig {K_v: [1.0e6]}\n"
        "  saturation: {enabled: false}\n  v0: [1.0, 0.0]\n")
    out = tmp_path / "cmp"
    with np.errstate(all="ignore"):
        code, err = run_main(["compare", src, "--scenario-name", "good", "--scenario-name",
                              "bad", "--out", out, "--workers", "1", "--no-figures"])
    assert code == 1
    assert f"simulation failed: {out / 'bad'}" in err
    summary = json.loads((out / "comparison.json").read_text())
    assert summary["status"] == {"good": "ok", "bad": "failed"}
    assert metrics_of(out / "good")["status"] == "ok"
    assert (out / "good" / "log.npz").is_file()


# ------------------------------------------------------------------ interrupt


def test_sigint_saves_partial_logs_atomically(tmp_path):
    out = tmp_path / "long"
    proc = subprocess.Popen(
        [sys.executable, "-m", "drake_admittance.cli", "run", "baxter_admittance",
         "--scenario-text", "{final_time: 20.0, transient: 0}", "--out", str(out),
         "--no-figures"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # The temporary directory appears once the diagram is built, just
        # before the simulation starts.
        deadline = time.monotonic() + 120
        while not list(tmp_path.glob(".long.*.tmp")):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline
            time.sleep(0.05)
        time.sleep(1.0)
        assert not out.exists()  # nothing under the target name yet
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stderr
    assert "simulation interrupted" in stderr and "Traceback" not in stderr
    metrics = metrics_of(out)
    assert metrics["status"] == "interrupted"
    with np.load(out / "log.npz") as log:
        assert 0 < log["t"][-1] < 20.0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long"]


# ------------------------------------------------------------------ determinism


def test_same_scenario_twice_gives_identical_logs(tmp_path):
    args = ["run", PLANAR, "--scenario-text", "{final_time: 0.2}", "--no-figures"]
    assert run_main(args + ["--out", tmp_path / "a"])[0] == 0
    assert run_main(args + ["--out", tmp_path / "b"])[0] == 0
    a = (tmp_path / "a" / "log.npz").read_bytes()
    assert a == (tmp_path / "b" / "log.npz").read_bytes()


# ------------------------------------------------------------------ fuzz

FIELDS = [
    "final_time", "transient", "q0", "v0", "log_period", "control_period",
    "controller.K", "controller.K_v", "controller.K_s", "controller.boundary_width",
    "controller.robust_term", "observer.K_p", "observer_torque",
    "saturation.enabled", "saturation.tau_min", "saturation.tau_max",
    "compensator", "compensator.mu", "compensator.K_xi", "admittance",
    "plant.robot", "plant.payload_mass", "plant.payload_position", "plant.obstacle",
    "plant.obstacle.size", "plant.obstacle.position", "plant.contact.point_stiffness",
    "external_torque", "trajectory.offset", "simulator.accuracy",
    "simulator.max_step_size", "simulator.integration_scheme", "figures", "plot_joints",
    "gravity_compensation", "nominal_plant", "nominal_plant.payload_mass", "bogus",
]
TAGGED = {"controller": "!AdaptiveNNConfig", "observer": "!MomentumObserverConfig"}

numbers = st.one_of(
    st.sampled_from([0.0, -1.0, 1.0, 0.5, 1e-12, 1e12, -1e9, math.nan, math.inf, -math.inf]),
    st.floats(min_value=-10, max_value=10, allow_nan=False),
    st.integers(min_value=-5, max_value=10),
)
scalars = st.one_of(numbers, st.booleans(), st.none(),
                    st.sampled_from(["abc", "", "planar", "baxter", "runge_kutta3",
                                     "applied", "sign", "1.0"]))
values = st.one_of(scalars, st.lists(scalars, max_size=8), st.lists(numbers, max_size=8),
                   st.just({}), st.dictionaries(st.sampled_from(["mu", "size", "x"]),
                                                numbers, max_size=2))


def to_yaml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(to_yaml(v) for v in value) + "]"
    return "{" + ", ".join(f"{k}: {to_yaml(v)}" for k, v in value.items()) + "}"


def override(path: str, value) -> str:
    parts = path.split(".")
    text = to_yaml(value)
    for depth in range(len(parts) - 1, 0, -1):
        head = parts[depth - 1]
        tag = f"{TAGGED[head]} " if depth == 1 and head in TAGGED else ""
        text = f"{tag}{{{parts[depth]}: {text}}}"
    return "{" + f"{QUICK}, {parts[0]}: {text}" + "}"


@settings(max_examples=30, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(changes=st.lists(st.tuples(st.sampled_from(FIELDS), values), min_size=1, max_size=2))
def test_fuzzed_overrides_run_or_fail_cleanly(changes):
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "out"
        for field_path, value in changes:
            args = ["run", PLANAR, "--scenario-text", override(field_path, value),
                    "--out", out, "--no-figures", "--wall-time-limit", "2", "--overwrite"]
            with np.errstate(all="ignore"):
                code, err = run_main(args)  # any exception fails the test
            assert code in (0, 1, 2), (args, err)
            assert "Traceback" not in err
            if code == 2:
                one_line_error(err)
                assert not out.exists() or (out / "metrics.json").is_file()
            else:
                assert metrics_of(out)["status"] in ("ok", "failed", "timeout")
