"""Parameter sweeps: many variants of one scenario on the Dask engine
(:mod:`drake_admittance.studies.executor`), one table of results. The spec
is described in :mod:`drake_admittance.studies.spec`.

The output directory::

    sweep.yaml      the resolved spec and the expanded run list (id, values,
                    override)
    runs/<id>/      each run's results directory
    results.csv     one row per run: id, status (ok, failed, timeout,
                    crashed, not run), parameter values, metric columns,
                    wall_time, error; rewritten atomically after every run
    *.png           summary figures
"""

from __future__ import annotations

import copy
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

from drake_admittance.config.scenario_file import dump_scenario
from drake_admittance.studies.checks import (
    check_out,
    check_runs_dir,
    check_spec,
    read_record,
    read_run_metrics,
    read_table_rows,
)
from drake_admittance.studies.delivery import deliver
from drake_admittance.studies.executor import (
    CRASHED,
    NOT_RUN,
    Executor,
    Interrupted,
    Task,
    check_dashboard_available,
)
from drake_admittance.studies.expand import base_scenario, expand
from drake_admittance.studies.progress import Progress
from drake_admittance.studies.spec import RUNS_DIR, SPEC_FILE, TABLE_FILE, Run, SweepSpec, _err
from drake_admittance.studies.table import is_sweep_dir, write_table

# ------------------------------------------------------------------ driver


@dataclass
class SweepOutcome:
    path: Path
    runs: list[Run]
    results: dict[str, dict]
    # The signal that interrupted the sweep (SIGINT, SIGTERM), 0 if none.
    interrupted: int = 0
    skipped: int = 0

    def count(self, status: str) -> int:
        return sum(1 for r in self.runs if self.results.get(r.id, {"status": NOT_RUN})["status"]
                   == status)

    @property
    def ok(self) -> bool:
        return not self.interrupted and all(self.results.get(r.id, {}).get("status") == "ok"
                                            for r in self.runs)


def _spec_record(spec: SweepSpec, base_name: str, runs: list[Run]) -> dict:
    return {
        "spec": spec.raw,
        "base_scenario": base_name,
        "runs": [{"id": r.id,
                  "values": {k: copy.deepcopy(v) for k, v in r.values.items()},
                  "override": r.override} for r in runs],
    }


def _previous_statuses(directory: Path) -> dict[str, dict]:
    """Status and result of each run of a previous sweep in ``directory``: a
    run directory's metrics.json where there is one, else the table's row."""
    out: dict[str, dict] = {}
    if (directory / TABLE_FILE).is_file():
        for row in read_table_rows(directory):
            out[row["id"]] = {"status": row["status"], "error": row.get("error", ""),
                              "wall_time": _float(row.get("wall_time"))}
    runs = check_runs_dir(directory)
    if runs.is_dir():
        for d in runs.iterdir():
            metrics_file = d / "metrics.json"
            if d.name.startswith(".") or not metrics_file.is_file():
                continue
            metrics = read_run_metrics(d)
            if metrics is None:
                continue
            wall = (metrics.get("run") or {}).get("total_wall_time") or \
                (metrics.get("run") or {}).get("wall_time")
            out[d.name] = {"status": metrics.get("status", "failed"), "metrics": metrics,
                           "error": metrics.get("error", ""),
                           "wall_time": wall if wall is not None else float("nan")}
    return out


def _float(text) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return float("nan")


def _remove_stale(directory: Path) -> int:
    runs = directory / RUNS_DIR
    count = 0
    if runs.is_dir():
        for d in runs.iterdir():
            if d.name.startswith(".") and (d.name.endswith(".tmp") or d.name.endswith(".old")):
                shutil.rmtree(d, ignore_errors=True)
                count += 1
    for f in directory.glob(".results.*.csv.tmp"):
        f.unlink(missing_ok=True)
    return count


def prepare(spec: SweepSpec) -> tuple[str, list[Run]]:
    """The base scenario's name and the expanded, validated runs."""
    name, base = base_scenario(spec)
    check_spec(spec, base)  # the whole spec, before it is expanded or anything runs
    return name, expand(spec, base)


def _open(out: Path, record: dict, record_text: str, *, resume: bool,
          overwrite: bool) -> dict[str, dict]:
    """Checks and prepares the sweep directory ``out``; returns the previous
    results of a resumed sweep (run id -> result)."""
    previous: dict[str, dict] = {}
    if out.exists() and not out.is_dir():
        raise _err(str(out), "--out", "exists and is not a directory")
    if out.is_dir() and any(out.iterdir()):
        if not is_sweep_dir(out):
            raise _err(str(out), "--out", "is a non-empty directory that does not hold a "
                       "sweep; refusing to use it")
        if resume:
            old = read_record(out)
            if old.get("runs") != record["runs"]:
                raise _err(str(out / SPEC_FILE), "runs", "the spec's runs differ from this "
                           "sweep's; resume needs the same spec (or use --overwrite)")
            previous = _previous_statuses(out)
        elif overwrite:
            shutil.rmtree(out / RUNS_DIR, ignore_errors=True)
            for f in (SPEC_FILE, TABLE_FILE):
                (out / f).unlink(missing_ok=True)
            for f in out.glob("*.png"):
                f.unlink()
        else:
            raise _err(str(out), "--out", "holds a previous sweep; pass --resume to continue "
                       "it or --overwrite to replace it")
    check_runs_dir(out).mkdir(parents=True, exist_ok=True)
    _remove_stale(out)
    (out / SPEC_FILE).write_text(record_text, encoding="utf-8")
    return previous


def _todo(runs: list[Run], previous: dict, retry_failed: bool, results: dict) -> list[Run]:
    """The runs to simulate; the others' previous results go to ``results``."""
    todo = []
    for run in runs:
        before = previous.get(run.id)
        status = before["status"] if before else NOT_RUN
        if status == "ok" or (status in ("failed", "timeout", CRASHED, "interrupted")
                              and not retry_failed):
            results[run.id] = before
            continue
        todo.append(run)
    return todo


def run_sweep(spec: SweepSpec, out_dir: str | Path, *, workers: int | None = None,
              scheduler: str | None = None, scheduler_file: str | None = None,
              resume: bool = False, retry_failed: bool = False, overwrite: bool = False,
              figures: bool = True, progress: Progress | bool | None = None,
              executor: Executor | None = None, dashboard: bool = False,
              on_dashboard=None) -> SweepOutcome:
    """Runs the sweep ``spec`` into ``out_dir`` (see the module docstring).

    Bad input raises ScenarioError naming the field before anything runs.
    ``resume`` keeps the runs whose results directory says ok and, with
    ``retry_failed``, reruns the failed, timed-out and crashed ones (else
    keeps their rows); it needs the same spec. ``overwrite`` replaces a
    previous sweep. Each run's files come back through the engine and are
    published into ``runs/<id>`` as it finishes (``out_dir`` exists on the
    driver only). ``dashboard``/``on_dashboard``: see :class:`Executor`.
    Ctrl-C or SIGTERM cancels what did not finish; the table then marks it
    "not run" and the outcome is ``interrupted``."""
    import yaml

    out = Path(out_dir)
    base_name, runs = prepare(spec)
    check_out(out)  # writable, as run's --out, before anything is written
    record = _spec_record(spec, base_name, runs)
    record_text = yaml.safe_dump(record, sort_keys=False, default_flow_style=None)
    own = executor is None
    if own and (scheduler or scheduler_file):  # a cluster that is not there: before any write
        executor = Executor(scheduler=scheduler, scheduler_file=scheduler_file,
                            dashboard=dashboard, on_dashboard=on_dashboard)
        executor.start()
    elif own and dashboard:
        check_dashboard_available()
    try:
        previous = _open(out, record, record_text, resume=resume, overwrite=overwrite)
    except BaseException:
        if own and executor is not None:
            executor.close()
        raise
    results: dict[str, dict] = {}
    todo = _todo(runs, previous, retry_failed, results)
    write_table(out, spec, runs, results)
    if isinstance(progress, bool) or progress is None:
        progress = Progress(len(todo)) if progress or progress is None else None
    tasks = [Task(key=run.id, name=base_name, text=dump_scenario(run.scenario, base_name),
                  wall_time_limit=spec.wall_time_limit, figures=spec.run_figures)
             for run in todo]

    def done(task: Task, result: dict) -> None:
        target = out / RUNS_DIR / task.key
        results[task.key] = deliver(result, target, overwrite=target.exists())
        write_table(out, spec, runs, results)
        if progress is not None:
            progress.update(task.key, results[task.key])

    interrupted = 0
    try:
        if tasks and executor is None:
            executor = Executor(workers=min(workers or os.cpu_count() or 1, len(tasks)),
                                dashboard=dashboard, on_dashboard=on_dashboard)
            executor.start()
        if tasks:
            executor.map(tasks, on_done=done)
    except Interrupted as e:
        interrupted = int(e.signum)
    finally:
        if own and executor is not None:
            executor.close()
    write_table(out, spec, runs, results)
    if figures and not interrupted:
        from drake_admittance.studies.figures import save_sweep_figures

        save_sweep_figures(out)
    return SweepOutcome(out, runs, results, interrupted, len(runs) - len(todo))
