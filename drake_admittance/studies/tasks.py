"""The functions a worker runs for the engine (:mod:`.executor`): a
scenario into a temporary directory of its own, returned as plain data with
its results directory as bytes; and stand-ins for tests of the engine."""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

# Environment of every worker process: one thread per worker.
THREAD_ENV = {
    "DRAKE_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
}

def one_line(text: str) -> str:
    """The last non-empty line of ``text`` (an exception's message or a
    traceback), whitespace collapsed."""
    lines = [line.strip() for line in str(text).splitlines() if line.strip()]
    return " ".join(lines[-1].split()) if lines else ""


def run_task(text: str, name: str, wall_time_limit: float | None = None,
             figures: bool = False, robot_files: dict[str, bytes] | None = None) -> dict:
    """Runs the scenario ``name`` of the YAML ``text`` into a temporary
    directory of this process's own and returns its files.

    Returns ``{"status", "metrics", "error", "wall_time", "warnings",
    "package"}``: ``package`` is the results directory as bytes
    (:func:`drake_admittance.results.transport.pack`), or None where the
    run wrote none. Never raises for a bad scenario or a failed simulation
    (status "failed" and the error's one line).

    ``robot_files``: the files of a user's arm (see
    :func:`drake_admittance.plant.robot_files.scenario_robot_files`), written
    into the task's directory for the simulation; the recorded
    ``scenario.yaml`` keeps the driver's paths, so that it reproduces the
    run where it is published."""
    for key, value in THREAD_ENV.items():
        os.environ.setdefault(key, value)
    start = time.perf_counter()
    warnings: list[str] = []
    package = None
    try:
        from pydrake.common.yaml import yaml_load_typed

        from drake_admittance.config.scenario import Scenario
        from drake_admittance.results.transport import pack
        from drake_admittance.runs.run import run_scenario

        scenario = yaml_load_typed(schema=Scenario, data=text, child_name=name)
        with tempfile.TemporaryDirectory(prefix="drake-admittance-task-") as local:
            if robot_files:
                from drake_admittance.plant.robot_files import materialize_scenario_robots

                materialize_scenario_robots(scenario, robot_files, Path(local) / "robot")
            outcome = run_scenario(scenario, Path(local) / name, name=name, figures=figures,
                                   wall_time_limit=wall_time_limit, warn=warnings.append)
            status, metrics, error = outcome.status, outcome.metrics, one_line(outcome.error)
            if robot_files:
                _record_driver_scenario(outcome.path, text)
            package = pack(outcome.path)
    except Exception as e:  # a task reports, it does not raise
        status, metrics, package = "failed", {}, None
        error = one_line(f"{type(e).__name__}: {e}")
    return {"status": status, "metrics": metrics, "error": error,
            "wall_time": time.perf_counter() - start, "warnings": warnings,
            "package": package}


def run_batch_task(members: list[tuple[str, str]], name: str,
                   wall_time_limit: float | None = None, figures: bool = False,
                   robot_files: dict[str, bytes] | None = None) -> dict:
    """Runs the scenarios ``members`` ((key, YAML text) pairs, each text's
    scenario ``name``) as one ensemble (:func:`~drake_admittance.runs.
    ensemble_run.run_ensemble`) in a temporary directory of this process's
    own; a member that does not complete there, or members that cannot
    form an ensemble, run alone (:func:`run_task`).

    Returns ``{"status": "batch", "members": {key: result}, "wall_time",
    "error"}``, each result as :func:`run_task` returns it (``error`` says
    why members ran alone, if they did). Never raises."""
    for key, value in THREAD_ENV.items():
        os.environ.setdefault(key, value)
    start = time.perf_counter()
    results: dict[str, dict] = {}
    why = ""
    try:
        results = _run_members(members, name, wall_time_limit, figures, robot_files)
    except Exception as e:  # the members run alone
        why = one_line(f"{type(e).__name__}: {e}")
    for key, text in members:
        if key not in results:
            results[key] = run_task(text, name, wall_time_limit, figures, robot_files)
            results[key]["ran_alone"] = True
    return {"status": "batch", "members": results, "error": why,
            "wall_time": time.perf_counter() - start}


def _run_members(members, name, wall_time_limit, figures, robot_files) -> dict[str, dict]:
    """The members' results that the ensemble completed (see run_batch_task)."""
    from pydrake.common.yaml import yaml_load_typed

    from drake_admittance.config.scenario import Scenario
    from drake_admittance.results.transport import pack
    from drake_admittance.runs.ensemble_run import run_ensemble

    scenarios = [yaml_load_typed(schema=Scenario, data=text, child_name=name)
                 for _, text in members]
    warnings: list[list[str]] = [[] for _ in members]
    results: dict[str, dict] = {}
    with tempfile.TemporaryDirectory(prefix="drake-admittance-task-") as local:
        if robot_files:
            from drake_admittance.plant.robot_files import materialize_scenario_robots

            for scenario in scenarios:
                materialize_scenario_robots(scenario, robot_files, Path(local) / "robot")
        dirs = [Path(local) / f"member{k}" for k in range(len(members))]
        outcomes = run_ensemble(scenarios, dirs, name=name, figures=figures,
                                wall_time_limit=wall_time_limit,
                                warn=lambda k, message: warnings[k].append(message))
        for k, ((key, text), outcome) in enumerate(zip(members, outcomes, strict=True)):
            if outcome is None:
                continue
            if robot_files:
                _record_driver_scenario(outcome.path, text)
            results[key] = {"status": outcome.status, "metrics": outcome.metrics,
                            "error": one_line(outcome.error),
                            "wall_time": outcome.metrics.get("run", {}).get("wall_time"),
                            "warnings": warnings[k], "package": pack(outcome.path)}
    return results


def sleep_task(seconds: float) -> dict:
    """A task that only sleeps (for tests of the engine: a stand-in for a hang)."""
    time.sleep(seconds)
    return {"status": "ok", "metrics": {}, "error": "", "wall_time": seconds, "warnings": []}


def _record_driver_scenario(directory: Path, text: str) -> None:
    """The results directory's scenario.yaml as the driver wrote it (its
    model paths, not this worker's copies), its manifest updated."""
    from drake_admittance.results.directory import SCENARIO_FILE
    from drake_admittance.results.store import record_files

    (directory / SCENARIO_FILE).write_text(text, encoding="utf-8")
    record_files(directory, [directory / SCENARIO_FILE])


def sized_results_task(size: int) -> dict:
    """A task whose results directory holds one file of ``size`` bytes plus
    its manifest (for tests of the transport at its size limit)."""
    from drake_admittance.results.store import write_manifest
    from drake_admittance.results.transport import TransportError, pack

    with tempfile.TemporaryDirectory(prefix="drake-admittance-task-") as local:
        (Path(local) / "log.npz").write_bytes(os.urandom(size))
        write_manifest(Path(local), "run", "ok")
        try:
            package = pack(local)
        except TransportError as e:
            return {"status": "failed", "metrics": {}, "error": str(e), "wall_time": 0.0,
                    "warnings": [], "package": None}
    return {"status": "ok", "metrics": {}, "error": "", "wall_time": 0.0, "warnings": [],
            "package": package}
