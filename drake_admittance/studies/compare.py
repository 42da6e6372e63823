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
from drake_admittance.results.comparison import COMPARISON_FILE
from drake_admittance.results.store import (
    PendingDir,
    ResultsWriteError,
    check_target,
)
from drake_admittance.runs.run import RunOutcome, VariantError, build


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


def run_comparison(
    scenarios: Sequence[tuple[str, Scenario]],
    out_dir: str | Path,
    *,
    comparison: Comparison | None = None,
    overwrite: bool = False,
    jobs: int | None = None,
    progress: bool = False,
    figures: bool = True,
    wall_time_limit: float | None = None,
    scheduler: str | None = None,
    scheduler_file: str | None = None,
) -> CompareOutcome:
    """Runs each (name, scenario) as a task of the engine
    (:mod:`~drake_admittance.studies.executor`): on ``jobs`` local worker
    processes (default: the number of CPUs), or on the cluster of
    ``scheduler`` / ``scheduler_file``, into ``out_dir/<name>``, then writes
    ``comparison.json`` and, with ``figures``, each member's and the overlaid
    figures into ``out_dir``.

    A member that fails, times out or whose worker dies is a status, never
    an abort. Ctrl-C or SIGTERM cancels the members not finished: their
    status is "not run", the finished ones are kept, and nothing is drawn.

    Every scenario is validated and built once in this process first, so bad
    input raises (ValueError naming the field) before any simulation.
    ``wall_time_limit`` applies to each scenario (see :func:`run_scenario`).
    """
    check_target(out_dir, overwrite)
    names = [name for name, _ in scenarios]
    if not names:
        raise ValueError("scenarios: need at least one scenario to compare")
    if len(set(names)) != len(names):
        raise ValueError(f"scenarios: a scenario is listed twice: {names}")
    comparison = comparison or Comparison(scenarios=names)
    texts = []
    for name, scenario in scenarios:
        try:
            build(scenario)
        except ValueError as e:
            raise VariantError(name, e) from e
        validate_joints(comparison.plot_joints, scenario.num_joints, "plot_joints")
        texts.append(dump_scenario(scenario, name))
    if jobs is None:
        jobs = os.cpu_count() or 1
    if jobs < 1:
        raise ValueError(f"jobs: must be >= 1, got {jobs}")
    if wall_time_limit is not None and not wall_time_limit > 0:
        raise ValueError(f"wall_time_limit: must be > 0, got {wall_time_limit}")
    from drake_admittance.studies.executor import NOT_RUN, Executor, Interrupted, Task

    jobs = min(jobs, len(names))
    pending = PendingDir(out_dir, overwrite=overwrite, kind="comparison")
    tmp = pending.path
    interrupted = 0
    try:
        tasks = [Task(key=name, name=name, text=text, out_dir=str(tmp / name),
                      wall_time_limit=wall_time_limit, figures=figures)
                 for text, name in zip(texts, names, strict=True)]

        def report(task, result):
            if progress:
                print(f"{task.name}: {result['status']}"
                      + (f" ({result['error']})" if result["error"] else ""),
                      file=sys.stderr, flush=True)

        with Executor(None if (scheduler or scheduler_file) else jobs, scheduler=scheduler,
                      scheduler_file=scheduler_file) as executor:
            try:
                results = executor.map(tasks, on_done=report)
            except Interrupted as e:
                results, interrupted = e.results, int(e.signum)
        not_run = {"status": NOT_RUN, "metrics": {}, "error": "not run (interrupted)"}
        outcomes = [
            RunOutcome(tmp / name, name, r["status"], r["metrics"], r["error"])
            for name in names for r in [results.get(name, not_run)]
        ]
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
    except BaseException:
        pending.discard()
        raise
    if path == pending.target and os.fspath(out_dir) != os.fspath(path):
        path = Path(out_dir)  # written through a symlink: name it as given
    return CompareOutcome(path, [
        RunOutcome(path / o.name, o.name, o.status, o.metrics, o.error) for o in outcomes
    ], note, interrupted)
