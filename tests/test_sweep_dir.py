"""The sweep directory as safe as a run's (studies/sweep_dir.py): nothing
the package did not write is deleted or overwritten, the table never says
what the run directories contradict, and one driver at a time."""

from __future__ import annotations

import csv
import hashlib
import json
import os
import shutil
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from drake_admittance.results.store import read_manifest
from drake_admittance.studies.executor import Executor
from drake_admittance.studies.spec import parse_spec
from drake_admittance.studies.sweep import run_sweep
from drake_admittance.studies.sweep_dir import holding_lock, run_state

from cli_helpers import one_line, run_main

SPEC = textwrap.dedent("""\
    base: {file: planar_saturation_comparison, scenario: planar_saturation_uncompensated,
           overrides: {final_time: 0.1}}
    parameters: {saturation.tau_max: {values: [0.5, 1.0, 1.65]}}
    metrics: [tracking_error.rms]
    """)
IDS = ["r0000", "r0001", "r0002"]


@pytest.fixture(scope="module")
def executor():
    with Executor(2) as ex:
        yield ex


@pytest.fixture(scope="module")
def finished(executor, tmp_path_factory):
    """A finished sweep, copied afresh for each test that damages it."""
    out = tmp_path_factory.mktemp("finished") / "sweep"
    outcome = run_sweep(parse_spec(SPEC), out, executor=executor, progress=False)
    assert outcome.ok
    return out


@pytest.fixture
def sweep(finished, tmp_path):
    out = tmp_path / "sweep"
    shutil.copytree(finished, out, symlinks=True)
    (out / ".sweep.lock").unlink(missing_ok=True)
    return out


def _snapshot(root: Path) -> dict[str, str]:
    """Every file below ``root`` (not following links) -> SHA-256."""
    out = {}
    for dirpath, dirs, files in os.walk(root):
        for name in files + [d for d in dirs if os.path.islink(os.path.join(dirpath, d))]:
            path = Path(dirpath) / name
            rel = path.relative_to(root).as_posix()
            out[rel] = ("link:" + os.readlink(path)) if path.is_symlink() else \
                hashlib.sha256(path.read_bytes()).hexdigest()
    return out


def _rows(out: Path) -> dict[str, dict]:
    with open(out / "results.csv", newline="") as f:
        return {r["id"]: r for r in csv.DictReader(f)}


def _spec_file(tmp_path: Path) -> Path:
    path = tmp_path / "spec.yaml"
    path.write_text(SPEC)
    return path


def _resume(sweep: Path, tmp_path: Path, *extra) -> tuple[int, str]:
    return run_main(["sweep", _spec_file(tmp_path), "--out", sweep, "--resume",
                     "--no-figures", "--workers", "1", *extra])


def _agrees(out: Path) -> None:
    """The table agrees with every run directory."""
    rows = _rows(out)
    text = {rid: (out / "runs" / rid / "scenario.yaml").read_text() for rid in IDS
            if (out / "runs" / rid / "scenario.yaml").is_file()}
    for rid in IDS:
        state = run_state(out / "runs" / rid, text.get(rid, ""))
        if rows[rid]["status"] == "ok":
            assert state is not None and state["status"] == "ok", rid
            assert float(rows[rid]["tracking_error.rms[0]"]) == pytest.approx(
                state["metrics"]["tracking_error"]["rms"][0], rel=1e-12)


# ------------------------------------------------------------- deletion


def test_overwrite_refuses_foreign_files_and_names_them(sweep, tmp_path):
    (sweep / "notes.txt").write_text("mine\n")
    (sweep / "my_figure.png").write_bytes(b"\x89PNG mine")
    (sweep / "runs" / "analysis").mkdir()
    (sweep / "runs" / "r0001" / "extra.csv").write_text("1,2\n")
    before = _snapshot(sweep)
    code, err = run_main(["sweep", _spec_file(tmp_path), "--out", sweep, "--overwrite",
                          "--no-figures"])
    assert code == 2
    line = one_line(err)
    for name in ("my_figure.png", "notes.txt", "runs/analysis/", "runs/r0001/extra.csv"):
        assert name in line, line
    assert _snapshot(sweep) == before


def test_overwrite_replaces_exactly_a_previous_sweep(sweep, tmp_path):
    code, err = run_main(["sweep", _spec_file(tmp_path), "--out", sweep, "--overwrite",
                          "--no-figures", "--workers", "1"])
    assert code == 0, err
    assert sorted(_rows(sweep)) == IDS and all(
        r["status"] == "ok" for r in _rows(sweep).values())
    _agrees(sweep)


def test_cleanup_leaves_a_users_dotted_directories_and_never_follows_runs(sweep, tmp_path):
    mine = sweep / "runs" / ".backup.old"
    mine.mkdir()
    (mine / "keep.txt").write_text("mine\n")
    (sweep / "runs" / ".scratch.tmp").write_text("mine too\n")
    code, err = _resume(sweep, tmp_path)
    assert code == 0, err
    assert (mine / "keep.txt").read_text() == "mine\n"
    assert (sweep / "runs" / ".scratch.tmp").is_file()

    outside = tmp_path / "elsewhere"
    outside.mkdir()
    (outside / ".r0000.1.1.deadbeef.tmp").mkdir()
    shutil.rmtree(sweep / "runs")
    (sweep / "runs").symlink_to(outside)
    before = _snapshot(outside)
    code, err = _resume(sweep, tmp_path)
    assert code == 2
    assert "runs" in one_line(err)
    assert _snapshot(outside) == before and (outside / ".r0000.1.1.deadbeef.tmp").is_dir()


def test_a_moved_aside_result_is_restored_not_deleted(sweep, tmp_path):
    # A publish killed between its two renames leaves the earlier result as
    # .<id>.<pid>.<start>.<random>.old, the run's own directory missing.
    aside = sweep / "runs" / ".r0001.999999999.1.0badcafe.old"
    (sweep / "runs" / "r0001").rename(aside)
    before = _snapshot(aside)
    code, err = _resume(sweep, tmp_path)
    assert code == 0, err
    assert not aside.exists()
    assert _snapshot(sweep / "runs" / "r0001") == before
    assert _rows(sweep)["r0001"]["status"] == "ok"


def test_plot_never_writes_through_a_symlink(tmp_path):
    from drake_admittance.config.scenario_file import load_scenario
    from drake_admittance.runs.run import run_scenario

    _, scenario = load_scenario("planar_saturation_comparison",
                                "planar_saturation_uncompensated", "{final_time: 0.1}")
    run_dir = tmp_path / "run"
    run_scenario(scenario, run_dir, name="planar_saturation_uncompensated", figures=True)
    figure = next(run_dir.glob("*.png"))
    victim = tmp_path / "victim.txt"
    victim.write_text("not a figure\n")
    figure.unlink()
    figure.symlink_to(victim)
    code, err = run_main(["plot", run_dir])
    assert code == 2 and "symlink" in one_line(err)
    assert victim.read_text() == "not a figure\n"

    comparison = tmp_path / "cmp"
    comparison.mkdir()
    (comparison / "comparison.json").write_text(json.dumps({"scenarios": ["a"]}))
    elsewhere = tmp_path / "elsewhere"
    shutil.copytree(run_dir, elsewhere, symlinks=True)
    (elsewhere / figure.name).unlink()
    (comparison / "a").symlink_to(elsewhere)
    before = _snapshot(elsewhere)
    code, err = run_main(["plot", comparison])
    assert code == 2 and "symlink" in one_line(err)
    assert _snapshot(elsewhere) == before


# ------------------------------------------------------------- the table


def test_resume_reruns_a_run_whose_directory_is_gone_or_damaged(sweep, tmp_path):
    shutil.rmtree(sweep / "runs" / "r0000")
    (sweep / "runs" / "r0001" / "metrics.json").write_text("{damaged")
    code, err = _resume(sweep, tmp_path)
    assert code == 0, err
    rows = _rows(sweep)
    assert all(r["status"] == "ok" and r["tracking_error.rms[0]"] for r in rows.values()), rows
    _agrees(sweep)
    kept = [p for p in (sweep / "runs").iterdir() if p.name.startswith("r0001.damaged-")]
    assert len(kept) == 1 and (kept[0] / "metrics.json").read_text() == "{damaged"


def test_resume_rejects_a_copy_of_another_runs_directory(sweep, tmp_path):
    shutil.rmtree(sweep / "runs" / "r0002")
    shutil.copytree(sweep / "runs" / "r0000", sweep / "runs" / "r0002")
    code, err = _resume(sweep, tmp_path)
    assert code == 0, err
    scenario = (sweep / "runs" / "r0002" / "scenario.yaml").read_text()
    assert "1.65" in scenario and scenario != (sweep / "runs" / "r0000" /
                                               "scenario.yaml").read_text()
    _agrees(sweep)


def test_a_second_driver_on_a_live_directory_is_refused_naming_the_holder(sweep, tmp_path):
    with holding_lock(sweep):
        code, err = _resume(sweep, tmp_path)
    assert code == 2
    assert f"another sweep (pid {os.getpid()})" in one_line(err)


def test_a_run_published_before_sigterm_is_recorded_ok(sweep, tmp_path):
    # A driver stopped between publishing a run and writing its row: the
    # run's directory verifies, so the table says ok.
    rows = (sweep / "results.csv").read_text().splitlines()
    (sweep / "results.csv").write_text("\n".join(
        [rows[0]] + [r.replace(",ok,", ",not run,", 1) for r in rows[1:]]) + "\n")
    code, err = _resume(sweep, tmp_path)
    assert code == 0, err
    assert "3 ok (3 kept from before)" in err
    _agrees(sweep)


def test_sigterm_during_a_sweep_leaves_a_table_that_agrees(tmp_path):
    spec = tmp_path / "long.yaml"
    spec.write_text(SPEC.replace("final_time: 0.1", "final_time: 2.0"))
    out = tmp_path / "sweep"
    proc = subprocess.Popen([sys.executable, "-m", "drake_admittance.cli", "sweep", str(spec),
                             "--out", str(out), "--workers", "1", "--no-figures"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline:
        if (out / "runs" / "r0000").is_dir():
            break
        time.sleep(0.05)
    proc.terminate()
    proc.communicate(timeout=120)
    assert proc.returncode == 143
    rows = _rows(out)
    for rid in IDS:
        published = read_manifest(out / "runs" / rid) is not None
        assert (rows[rid]["status"] == "ok") == published, (rid, rows[rid])
    assert not [p for p in (out / "runs").iterdir() if p.name.startswith(".")]


# ------------------------------------------------------------- property

DAMAGE = st.lists(st.tuples(
    st.sampled_from(["remove", "truncate", "edit_row", "user_file", "user_dir"]),
    st.sampled_from(IDS),
    st.sampled_from(["metrics.json", "log.npz", "scenario.yaml", "manifest.json"])),
    min_size=1, max_size=4)


@settings(max_examples=8, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(damage=DAMAGE)
def test_resume_after_random_damage_agrees_and_loses_no_user_file(
        finished, tmp_path_factory, executor, damage):
    out = tmp_path_factory.mktemp("damaged") / "sweep"
    shutil.copytree(finished, out, symlinks=True)
    user = {}
    for kind, rid, name in damage:
        run_dir = out / "runs" / rid
        if kind == "remove" and run_dir.is_dir():
            shutil.rmtree(run_dir)  # with what the user had put there
            user = {k: v for k, v in user.items() if not k.startswith(f"runs/{rid}/")}
        elif kind == "truncate" and (run_dir / name).is_file():
            data = (run_dir / name).read_bytes()
            (run_dir / name).write_bytes(data[: len(data) // 2])
        elif kind == "edit_row":
            text = (out / "results.csv").read_text()
            (out / "results.csv").write_text(text.replace(f"{rid},ok,", f"{rid},failed,", 1))
        elif kind == "user_file" and run_dir.is_dir():
            (run_dir / "my_notes.txt").write_text(f"notes {rid}\n")
            user[f"runs/{rid}/my_notes.txt"] = f"notes {rid}\n"
        elif kind == "user_dir":
            (out / "my_analysis").mkdir(exist_ok=True)
            (out / "my_analysis" / f"{rid}.txt").write_text(rid)
            user[f"my_analysis/{rid}.txt"] = rid
    outcome = run_sweep(parse_spec(SPEC), out, resume=True, executor=executor,
                        progress=False, figures=False)
    rows = _rows(out)
    assert sorted(rows) == IDS
    for rid in IDS:
        text = outcome.runs[IDS.index(rid)]
        from drake_admittance.config.scenario_file import dump_scenario

        state = run_state(out / "runs" / rid, dump_scenario(text.scenario,
                                                            "planar_saturation_uncompensated"))
        assert (rows[rid]["status"] == "ok") == (state is not None and state["status"] == "ok")
    # Every file the user put there is still somewhere in the tree, unchanged.
    everything = {}
    for path in out.rglob("*"):
        if path.is_file():
            everything.setdefault(path.name, []).append(path.read_text(errors="replace"))
    for rel, content in user.items():
        assert content in everything.get(Path(rel).name, []), rel
