"""Several scenarios side by side: each a task of the engine
(:mod:`drake_admittance.studies.executor`), their results directories
gathered into one comparison directory with overlaid figures."""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from drake_admittance.config.scenario import Comparison, Scenario, validate_joints
from drake_admittance.config.scenario_file import dump_scenario
from drake_admittance.figures.remake import save_comparison_figures
from drake_admittance.plant.robot_files import scenario_robot_files
from drake_admittance.results.comparison import COMPARISON_FILE
from drake_admittance.results.store import (
    PendingDir,
    ResultsWriteError,
    check_target,
)
from drake_admittance.runs.run import RunOutcome, VariantError, build
from drake_admittance.studies.delivery import deliver_into
from drake_admittance.studies.executor import NOT_RUN, Executor, Interrupted, Task


@dataclass
class CompareOutcome:
    path: Path
    outcomes: list[RunOutcome]
    note: str = ""
    # The signal that interrupted the comparison (SIGINT, SIGTERM), 0 if none.
    interrupted: int = 0

    @property
    def ok(self) -> bool:
        return all(o.ok for o in self.outcomes)


def _texts(scenarios, comparison: Comparison) -> list[str]:
    """Each member validated and built once in this process, as YAML text."""
    names = [name for name, _ in scenarios]
    if not names:
        raise ValueError("scenarios: need at least one scenario to compare")
    if len(set(names)) != len(names):
        raise ValueError(f"scenarios: a scenario is listed twice: {names}")
    texts = []
    for name, scenario in scenarios:
        try:
            build(scenario)
        except ValueError as e:
            raise VariantError(name, e) from e
        validate_joints(comparison.plot_joints, scenario.num_joints, "plot_joints")
        texts.append(dump_scenario(scenario, name))
    return texts


def _run_members(tasks: list[Task], directory: Path, executor: Executor,
                 progress: bool) -> tuple[dict[str, dict], int]:
    """Runs the members, each delivered into ``directory/<name>`` as it
    finishes; returns (name -> result, the interrupting signal or 0)."""
    results: dict[str, dict] = {}

    def done(task, result):
        results[task.key] = deliver_into(result, directory / task.name)
        if progress:
            r = results[task.key]
            print(f"{task.name}: {r['status']}" + (f" ({r['error']})" if r["error"] else ""),
                  file=sys.stderr, flush=True)

    try:
        executor.map(tasks, on_done=done)
    except Interrupted as e:
        return results, int(e.signum)
    return results, 0


def run_comparison(
    scenarios: Sequence[tuple[str, Scenario]],
    out_dir: str | Path,
    *,
    comparison: Comparison | None = None,
    overwrite: bool = False,
    workers: int | None = None,
    jobs: int | None = None,
    progress: bool = False,
    figures: bool = True,
    wall_time_limit: float | None = None,
    scheduler: str | None = None,
    scheduler_file: str | None = None,
    dashboard: bool = False,
    on_dashboard=None,
) -> CompareOutcome:
    """Runs each (name, scenario) as a task of the engine
    (:mod:`~drake_admittance.studies.executor`): on ``workers`` local worker
    processes (default: the number of CPUs; ``jobs`` is the same), or on the
    cluster of ``scheduler`` / ``scheduler_file``. Each member's files come
    back through the engine into ``out_dir/<name>``; then ``comparison.json``
    and, with ``figures``, the overlaid figures are written into ``out_dir``.

    A member that fails, times out, whose worker dies or whose files do not
    arrive intact is a status, never an abort. Ctrl-C or SIGTERM cancels the
    members not finished: their status is "not run", the finished ones are
    kept, and nothing is drawn.

    Every scenario is validated and built once in this process first, so bad
    input raises (ValueError naming the field) before any simulation.
    ``wall_time_limit`` applies to each scenario (see :func:`run_scenario`).
    """
    check_target(out_dir, overwrite)
    comparison = comparison or Comparison(scenarios=[name for name, _ in scenarios])
    texts = _texts(scenarios, comparison)
    names = [name for name, _ in scenarios]
    if workers is not None and jobs is not None and workers != jobs:
        raise ValueError(f"workers: given twice, as workers={workers} and jobs={jobs}")
    workers = workers if workers is not None else jobs
    if workers is not None and workers < 1:
        raise ValueError(f"workers: must be >= 1, got {workers}")
    if wall_time_limit is not None and not wall_time_limit > 0:
        raise ValueError(f"wall_time_limit: must be > 0, got {wall_time_limit}")
    local = min(workers or os.cpu_count() or 1, len(names))
    pending = PendingDir(out_dir, overwrite=overwrite, kind="comparison")
    try:
        tasks = [Task(key=name, name=name, text=text, wall_time_limit=wall_time_limit,
                      figures=figures, robot_files=scenario_robot_files(scenario) or None)
                 for text, (name, scenario) in zip(texts, scenarios, strict=True)]
        with Executor(None if (scheduler or scheduler_file) else local, scheduler=scheduler,
                      scheduler_file=scheduler_file, dashboard=dashboard,
                      on_dashboard=on_dashboard) as executor:
            results, interrupted = _run_members(tasks, pending.path, executor, progress)
        path, note, outcomes = _finish(pending, comparison, names, results, interrupted,
                                       figures)
    except BaseException:
        pending.discard()
        raise
    if path == pending.target and os.fspath(out_dir) != os.fspath(path):
        path = Path(out_dir)  # written through a symlink: name it as given
    return CompareOutcome(path, [
        RunOutcome(path / o.name, o.name, o.status, o.metrics, o.error) for o in outcomes
    ], note, interrupted)


def _finish(pending: PendingDir, comparison: Comparison, names: list[str],
            results: dict[str, dict], interrupted: int, figures: bool):
    """Writes comparison.json (and the overlaid figures when every member is
    ok) and publishes the comparison directory."""
    tmp = pending.path
    not_run = {"status": NOT_RUN, "metrics": {}, "error": "not run (interrupted)"}
    outcomes = [RunOutcome(tmp / name, name, r["status"], r["metrics"], r["error"])
                for name in names for r in [results.get(name, not_run)]]
    summary = {
        "description": comparison.description,
        "scenarios": names,
        "figures": list(comparison.figures),
        "plot_joints": list(comparison.plot_joints),
        "status": {o.name: o.status for o in outcomes},
    }
    complete = all(o.ok for o in outcomes)
    try:
        (tmp / COMPARISON_FILE).write_text(json.dumps(summary, indent=2) + "\n")
        if figures and complete:
            save_comparison_figures(tmp)
        path, note = pending.publish(
            "ok" if complete else "interrupted" if interrupted else "failed")
    except OSError as e:
        raise ResultsWriteError(
            f"{pending.target}: could not write the results: {e.strerror or e}") from None
    return path, note, outcomes
