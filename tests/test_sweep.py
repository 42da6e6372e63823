"""Sweeps on the Dask engine: spec errors, a short planar sweep on a
2-worker local cluster, reproducibility, resume, failures and a killed
worker; the contact metrics the studies use."""

import os
import signal
import textwrap
import threading
import time

import numpy as np
import pytest

from drake_admittance.cli import main
from drake_admittance.results.metrics import contact_episodes, contact_metrics
from drake_admittance.studies.executor import Executor
from drake_admittance.studies.spec import load_spec, parse_spec
from drake_admittance.studies.sweep import run_sweep
from drake_admittance.studies.table import load_sweep

BASE = ("base: {file: planar_saturation_comparison, scenario: planar_saturation_uncompensated,"
        " overrides: {final_time: 0.4}}\n")
# With K_p = 1e4, explicit Euler at 0.05 s is unstable: the run diverges.
# A box around the base overlaps the arm at q0: valid input that fails at build.
OVERLAP = "{size: [1.0, 1.0, 1.0], position: [0.0, 0.0, 0.0]}"
EULER = "{integration_scheme: explicit_euler, max_step_size: 0.05, use_error_control: false}"


@pytest.fixture(scope="module")
def executor():
    with Executor(2) as ex:
        yield ex


def write(tmp_path, text, name="spec.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


# ------------------------------------------------------------- spec errors


@pytest.mark.parametrize("body, field", [
    ("method: grid\nparameters: {saturation.tau_max: {values: [1.0]}}\nsede: 3\n", "sede"),
    ("parameters: {plant.payload_mass: {distribution: gauss, low: 0, high: 1}}\n",
     "parameters.plant.payload_mass.distribution"),
    ("parameters: {plant.payload_mass: {distribution: uniform, low: 0}}\n",
     "parameters.plant.payload_mass.high"),
    ("parameters: {saturation.tau_maxx: {values: [1.0]}}\n", "parameters.saturation.tau_maxx"),
    ("parameters: {saturation.tau_max: {values: []}}\n", "parameters.saturation.tau_max.values"),
    ("parameters: {}\n", "parameters"),
    ("parameters: {plant.payload_mass: {values: [heavy]}}\n", "parameters.plant.payload_mass"),
])
def test_spec_errors_exit_2_naming_the_field(tmp_path, capsys, body, field):
    spec = write(tmp_path, BASE + body)
    code = main(["sweep", str(spec), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and err[0].startswith(f"drake-admittance: error: {spec}: {field}: "), err
    assert not (tmp_path / "out").exists()


BOMB = "".join(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}" if i else "x"] * 9) + "]\n"
               for i in range(6))


@pytest.mark.parametrize("data, what", [
    (BOMB.encode() + BASE.encode(), "expands to more than"),
    (BASE.encode() + b"seed: 1\nseed: 2\n", "duplicate key 'seed'"),
    (b"\xda\xff\x00binary", "is not"),
    (BASE.encode() + b"#" * (2 << 20), "is larger than"),
    (b"base: " + b"[" * 5000 + b"]" * 5000 + b"\n", "nested too deeply"),
])
def test_hostile_spec_files_exit_2_at_once(tmp_path, capsys, data, what):
    spec = tmp_path / "spec.yaml"
    spec.write_bytes(data)
    start = time.monotonic()
    code = main(["sweep", str(spec), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and what in err[0], err
    assert time.monotonic() - start < 30  # no expansion happened
    assert not (tmp_path / "out").exists()


def test_a_formula_cannot_reach_python_attributes():
    text = BASE + textwrap.dedent("""\
        parameters:
          _k: {values: [1.0]}
          admittance.K_d: {formula: "_k.__class__"}
        """)
    with pytest.raises(ValueError, match="__"):
        parse_spec(text)


def test_random_draws_are_reproducible_and_recorded():
    text = BASE + textwrap.dedent("""\
        method: random
        seed: 11
        num_samples: 5
        parameters:
          plant.payload_mass: {distribution: uniform, low: 0.0, high: 1.0}
          nominal_plant.link_mass_scale: {distribution: loguniform, low: 0.8, high: 1.2}
          compensator: {distribution: choice, values: [null, {law: anti_windup}]}
        """)
    from drake_admittance.studies.sweep import prepare

    _, a = prepare(parse_spec(text))
    _, b = prepare(parse_spec(text))
    _, c = prepare(parse_spec(text.replace("seed: 11", "seed: 12")))
    assert [r.values for r in a] == [r.values for r in b] != [r.values for r in c]
    masses = [r.values["plant.payload_mass"] for r in a]
    assert len(set(masses)) == 5 and all(0 <= m <= 1 for m in masses)
    for r in a:  # the resolved scenario carries the drawn values
        assert r.scenario.plant.payload_mass == r.values["plant.payload_mass"]
        assert r.scenario.nominal_plant.payload_mass == 0.0
        assert r.scenario.nominal_plant.link_mass_scale == [r.values[
            "nominal_plant.link_mass_scale"]]
        assert (r.scenario.compensator is None) == (r.values["compensator"] is None)


# ------------------------------------------------------------ running sweeps


GRID = BASE + textwrap.dedent("""\
    method: grid
    parameters:
      saturation.tau_max: {values: [0.8, 1.65]}
      compensator: {values: [null, {law: paper}], labels: [none, paper]}
    metrics: [tracking_error.rms, "saturation.fraction_whole_run[0]"]
    """)


def test_grid_sweep_rows_rerun_identical_and_resume(tmp_path, executor):
    spec = load_spec(write(tmp_path, GRID))
    out = tmp_path / "sweep"
    outcome = run_sweep(spec, out, executor=executor, progress=False, figures=True)
    assert outcome.ok
    table = load_sweep(out)
    assert table.columns == ["id", "status", "saturation.tau_max", "compensator",
                             "tracking_error.rms[0]", "tracking_error.rms[1]",
                             "saturation.fraction_whole_run[0]", "wall_time", "error"]
    assert [r["status"] for r in table.rows] == ["ok"] * 4
    assert [(r["saturation.tau_max"], r["compensator"]) for r in table.rows] == [
        ("0.8", "none"), ("0.8", "paper"), ("1.65", "none"), ("1.65", "paper")]
    # The tighter limit saturates longer: physics, not a constant.
    f = table.column("saturation.fraction_whole_run[0]")
    assert f[0] > f[2] > 0 and f[1] > f[3] > 0
    for r in table.rows:
        assert (out / "runs" / r["id"] / "log.npz").is_file()
        assert not list((out / "runs" / r["id"]).glob("*.png"))  # run figures off
    assert (out / "status_counts.png").is_file()

    # A second directory from the same spec: bit-identical logs.
    again = tmp_path / "again"
    run_sweep(spec, again, executor=executor, progress=False, figures=False)
    for r in table.rows:
        with np.load(out / "runs" / r["id"] / "log.npz") as a, \
                np.load(again / "runs" / r["id"] / "log.npz") as b:
            assert set(a.files) == set(b.files)
            for k in a.files:
                assert np.array_equal(a[k], b[k]), k
    assert (out / "sweep.yaml").read_text() == (again / "sweep.yaml").read_text()

    # --resume runs nothing new; without it the directory is refused.
    mtimes = {p: p.stat().st_mtime_ns for p in (out / "runs").rglob("log.npz")}
    resumed = run_sweep(spec, out, executor=executor, resume=True, progress=False,
                        figures=False)
    assert resumed.skipped == 4 and resumed.ok
    assert mtimes == {p: p.stat().st_mtime_ns for p in (out / "runs").rglob("log.npz")}
    with pytest.raises(ValueError, match="holds a previous sweep"):
        run_sweep(spec, out, executor=executor, progress=False)


def test_failures_are_rows_and_the_sweep_finishes(tmp_path, executor):
    text = BASE + textwrap.dedent(f"""\
        method: list
        parameters:
          plant.obstacle: {{values: [null, {OVERLAP}, null]}}
          observer.K_p: {{values: [3.2, 3.2, 1.0e4]}}
          simulator: {{values: [{{}}, {{}}, {EULER}]}}
        """)
    out = tmp_path / "sweep"
    outcome = run_sweep(parse_spec(text, "fail.yaml"), out, executor=executor,
                        progress=False, figures=False)
    rows = load_sweep(out).rows
    assert [r["status"] for r in rows] == ["ok", "failed", "failed"]
    assert "plant.obstacle: overlaps the robot" in rows[1]["error"]
    assert "non-finite" in rows[2]["error"]
    assert not outcome.ok
    # --resume keeps failed rows; --retry-failed reruns them (and they fail again).
    again = run_sweep(parse_spec(text, "fail.yaml"), out, executor=executor, resume=True,
                      progress=False, figures=False)
    assert again.skipped == 3
    retried = run_sweep(parse_spec(text, "fail.yaml"), out, executor=executor, resume=True,
                        retry_failed=True, progress=False, figures=False)
    assert retried.skipped == 1
    assert [r["status"] for r in load_sweep(out).rows] == ["ok", "failed", "failed"]


def test_a_killed_worker_leaves_its_row(tmp_path):
    text = BASE.replace("final_time: 0.4", "final_time: 6.0") + \
        "parameters: {saturation.tau_max: {values: [1.65]}}\n"
    out = tmp_path / "sweep"
    with Executor(1) as ex:
        pids = list(ex.client.run(os.getpid).values())

        killed = []

        def kill_when_running():
            # The task is on the worker (results come back through Dask, so
            # the sweep directory shows nothing until the run is done).
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline:
                if any(ex.client.processing().values()):
                    time.sleep(0.3)  # into the 6 s simulation (about 2 s of CPU)
                    for pid in pids:
                        os.kill(pid, signal.SIGKILL)
                    killed.append(True)
                    return
                time.sleep(0.05)

        killer = threading.Thread(target=kill_when_running)
        killer.start()
        outcome = run_sweep(parse_spec(text), out, executor=ex, progress=False,
                            figures=False)
        killer.join()
    assert killed, "the worker was never seen running the task"
    (row,) = load_sweep(out).rows
    assert row["status"] in ("ok", "crashed")
    assert row["status"] == outcome.results["r0000"]["status"]
    if row["status"] == "ok":  # retried once on the restarted worker
        assert (out / "runs" / "r0000" / "log.npz").is_file()


# ------------------------------------------------------------------ metrics


def test_contact_episodes_count_bounces_with_hysteresis():
    f = np.array([0, 1, 2, 0.3, 0.2, 1.0, 0.05, 0.0, 0.7, 0.4, 0.6, 0.0])
    # Above 0.5 N from the 2nd and the 9th sample, with a fall below 0.1 N
    # between; dips to 0.3, 0.2 and 0.4 N are not releases.
    assert contact_episodes(f) == 2
    assert contact_episodes(np.zeros(5)) == 0


def test_contact_metrics_steady_penetration_is_force_over_stiffness():
    t = np.linspace(0.0, 10.0, 1001)
    force = np.zeros((t.size, 3))
    force[t > 2.0, 0] = 30.0
    force[t > 2.0, 1] = 40.0  # |f| = 50 N at rest
    m = contact_metrics(t, force, stiffness=1.0e4)
    assert m["episodes"] == 1
    assert m["steady_force"] == pytest.approx(50.0)
    assert m["steady_penetration"] == pytest.approx(5.0e-3)


def test_sigterm_cancels_the_rest_and_keeps_the_table(tmp_path):
    import subprocess
    import sys

    spec = write(tmp_path, BASE.replace("final_time: 0.4", "final_time: 1.5")
                 + "parameters: {saturation.tau_max: {values: [1.0, 1.2, 1.4, 1.65]}}\n")
    out = tmp_path / "sweep"
    proc = subprocess.Popen(
        [sys.executable, "-m", "drake_admittance.cli", "sweep", str(spec),
         "--out", str(out), "--workers", "1"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and proc.poll() is None:
        if (out / "results.csv").is_file() and ",ok," in (out / "results.csv").read_text():
            break
        time.sleep(0.1)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 143, err  # 128 + SIGTERM, as for a single run
    statuses = [r["status"] for r in load_sweep(out).rows]
    assert len(statuses) == 4 and statuses[0] == "ok" and statuses[-1] == "not run", statuses
    assert "Traceback" not in err


def test_a_hung_task_is_a_timeout_and_its_worker_restarts():
    from drake_admittance.studies.executor import Task
    from drake_admittance.studies.tasks import sleep_task

    with Executor(1, timeout_margin=1.0) as ex:
        pid = list(ex.client.run(os.getpid).values())
        hung = Task("hung", "", "", wall_time_limit=1.0, function=sleep_task, args=(600.0,))
        quick = Task("quick", "", "", wall_time_limit=30.0, function=sleep_task,
                     args=(0.1,))
        start = time.monotonic()
        results = ex.map([hung, quick])
        assert time.monotonic() - start < 60
        assert results["hung"]["status"] == "timeout"
        assert results["quick"]["status"] == "ok"  # ran on the restarted worker
        assert list(ex.client.run(os.getpid).values()) != pid


def test_connects_to_a_running_scheduler(executor):
    from drake_admittance.studies.executor import Task
    from drake_admittance.studies.tasks import sleep_task

    address = executor.cluster.scheduler_address
    with Executor(scheduler=address) as remote:
        assert remote.cluster is None and remote.num_threads() == 2
        results = remote.map([Task(f"t{i}", "", "", function=sleep_task, args=(0.01,))
                              for i in range(3)])
    assert [results[f"t{i}"]["status"] for i in range(3)] == ["ok"] * 3


def test_ctrl_c_in_compare_cancels_the_members_not_finished(tmp_path):
    import json
    import subprocess
    import sys

    out = tmp_path / "cmp"
    proc = subprocess.Popen(
        [sys.executable, "-m", "drake_admittance.cli", "compare",
         "planar_saturation_comparison", "--comparison", "planar_saturation",
         # Members of 2–4 s of CPU each, so that the second is still running
         # when the interrupt comes a second after the first is delivered.
         "--scenario-text", "{final_time: 15.0}", "--workers", "1", "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and proc.poll() is None:
        if list(tmp_path.glob(".cmp.*.tmp/planar_no_saturation/metrics.json")):
            time.sleep(1.0)  # the first member is done; let the driver collect it
            break
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    status = json.loads((out / "comparison.json").read_text())["status"]
    assert status["planar_no_saturation"] == "ok"
    assert status["planar_saturation_compensated"] == "not run", status
    assert not list(out.glob("*.png"))
