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
    manifest.json   what the sweep wrote and the runs it published
    .sweep.lock     held by the driver while it runs

The directory follows the rules of :mod:`.sweep_dir`: ``--overwrite``
replaces only what a previous sweep wrote, refusing any foreign file;
``--resume`` takes each run's state from its directory (a run counts as done
only when its directory verifies against its manifest and holds the
expanded run's scenario), and the table is rebuilt from the directories;
one driver at a time.
"""

from __future__ import annotations

import copy
import os
from dataclasses import dataclass
from pathlib import Path

from drake_admittance.config.scenario_file import dump_scenario
from drake_admittance.plant.robot_files import scenario_robot_files
from drake_admittance.results.store import (
    MANIFEST_FILE,
    _name_some,
    check_target,
    read_manifest,
    resolve_target,
)
from drake_admittance.studies.batches import group_runs
from drake_admittance.studies.checks import (
    check_out,
    check_runs_dir,
    check_spec,
    read_record,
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
from drake_admittance.studies.sweep_dir import (
    LOCK_FILE,
    clean_temporaries,
    foreign_entries,
    holding_lock,
    keep_aside,
    read_sweep_manifest,
    remove_previous,
    run_state,
    write_sweep_manifest,
    write_text_atomic,
)
from drake_admittance.studies.table import write_table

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


def prepare(spec: SweepSpec) -> tuple[str, list[Run]]:
    """The base scenario's name and the expanded, validated runs."""
    name, base = base_scenario(spec)
    check_spec(spec, base)  # the whole spec, before it is expanded or anything runs
    return name, expand(spec, base)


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


def _table_rows(out: Path) -> dict[str, dict]:
    """The previous table's rows (run id -> status, error): the table never
    makes a run done, it only keeps the status of runs that left no
    directory (failed before simulating, crashed, timed out). A table that
    is not one this package wrote is refused (ScenarioError naming it)."""
    if not (out / TABLE_FILE).is_file():
        return {}
    return {row["id"]: {"status": row["status"], "metrics": {},
                        "error": row.get("error", "") or "", "wall_time": float("nan")}
            for row in read_table_rows(out)}  # a tampered table: ScenarioError


def _previous(out: Path, runs: list[Run], texts: dict[str, str]) -> dict[str, dict]:
    """Each run's previous result from its directory; a directory that does
    not verify is kept aside (its run is done again)."""
    rows = _table_rows(out)
    previous = {}
    for run in runs:
        run_dir = out / RUNS_DIR / run.id
        state = run_state(run_dir, texts[run.id])
        if state is not None:
            previous[run.id] = state
            continue
        if os.path.lexists(run_dir):
            keep_aside(run_dir)
        row = rows.get(run.id)
        if row and row["status"] in ("failed", "timeout", CRASHED):
            previous[run.id] = row
    return previous


def _check_resumable(out: Path, record: dict) -> None:
    old = read_record(out)
    if old.get("runs") != record["runs"]:
        raise _err(str(out / SPEC_FILE), "runs", "the spec's runs differ from this "
                   "sweep's; resume needs the same spec (or use --overwrite)")
    if not check_runs_dir(out).is_dir():
        raise _err(str(out / RUNS_DIR), "--resume", "is not a directory of this sweep")


def _open(out: Path, record: dict, *, resume: bool, overwrite: bool) -> None:
    """Checks the sweep directory ``out`` (its lock held) and makes it ready:
    a previous sweep's files are replaced only with ``overwrite`` and only
    when nothing foreign is there; ``resume`` needs the same runs."""
    manifest = read_sweep_manifest(out)
    entries = [e for e in os.listdir(out) if e != LOCK_FILE]
    if entries and manifest is None:
        raise _err(str(out), "--out", "is a non-empty directory that does not hold a sweep "
                   f"(no {MANIFEST_FILE}; holds {_name_some(sorted(entries))}); refusing to "
                   "use it")
    if entries and resume:
        _check_resumable(out, record)
    elif entries and overwrite:
        foreign = foreign_entries(out, manifest)
        if foreign:
            raise _err(str(out), "--out", f"holds files that are not the previous sweep's "
                       f"({_name_some(foreign)}); refusing to replace it")
        remove_previous(out, manifest)
    elif entries:
        raise _err(str(out), "--out", "holds a previous sweep; pass --resume to continue "
                   "it or --overwrite to replace it")


def _prepare_directory(out_dir) -> Path:
    """Resolves and probes ``--out`` before anything is written."""
    out = resolve_target(out_dir)
    if os.path.lexists(out) and not out.is_dir():
        raise _err(str(out), "--out", "exists and is not a directory")
    if not os.path.lexists(out):
        check_target(out)  # can it be written at all (a probe)
    out.mkdir(parents=True, exist_ok=True)
    return out


class _Published:
    """The sweep's own record of what it wrote, kept in its manifest."""

    def __init__(self, out: Path, runs: list[Run], previous: dict):
        self.out = out
        self.files = {SPEC_FILE, TABLE_FILE}
        self.runs = {r.id for r in runs
                     if r.id in previous and (out / RUNS_DIR / r.id).is_dir()}

    def add_run(self, run_id: str) -> None:
        run_dir = self.out / RUNS_DIR / run_id
        if read_manifest(run_dir) is not None and not run_dir.is_symlink():
            self.runs.add(run_id)

    def write(self) -> None:
        write_sweep_manifest(self.out, sorted(self.files), sorted(self.runs))


def _recover(out: Path, todo: list[Run], texts: dict, results: dict,
             published: _Published) -> None:
    """Runs published but not yet recorded when the sweep stopped: their
    directories verify, so they are done."""
    for run in todo:
        if run.id not in results:
            state = run_state(out / RUNS_DIR / run.id, texts[run.id])
            if state is not None:
                results[run.id] = state
                published.add_run(run.id)


def run_sweep(spec: SweepSpec, out_dir: str | Path, *, workers: int | None = None,
              scheduler: str | None = None, scheduler_file: str | None = None,
              resume: bool = False, retry_failed: bool = False, overwrite: bool = False,
              figures: bool = True, progress: Progress | bool | None = None,
              executor: Executor | None = None, dashboard: bool = False,
              on_dashboard=None, batch: int | None = None) -> SweepOutcome:
    """Runs the sweep ``spec`` into ``out_dir`` (see the module docstring).

    Bad input raises ScenarioError (or OutputDirError) naming the field or
    file before anything runs. ``resume`` keeps the runs whose directory
    verifies and, with ``retry_failed``, reruns the failed, timed-out and
    crashed ones (else keeps their rows); it needs the same spec.
    ``overwrite`` replaces a previous sweep's own files. Each run's files
    come back through the engine and are published into ``runs/<id>`` as it
    finishes (``out_dir`` exists on the driver only). ``dashboard`` /
    ``on_dashboard``: see :class:`Executor`. ``batch`` (default: the
    spec's ``batch``) groups compatible runs into ensemble tasks of up to
    that many members (:mod:`.batches`). Ctrl-C or SIGTERM cancels what
    did not finish; the table then marks it "not run" and the outcome is
    ``interrupted``."""

    base_name, runs = prepare(spec)
    record = _spec_record(spec, base_name, runs)
    texts = {run.id: dump_scenario(run.scenario, base_name) for run in runs}
    own = executor is None
    if own and (scheduler or scheduler_file):  # a cluster that is not there: before any write
        executor = Executor(scheduler=scheduler, scheduler_file=scheduler_file,
                            dashboard=dashboard, on_dashboard=on_dashboard)
        executor.start()
    elif own and dashboard:
        check_dashboard_available()
    try:
        check_out(out_dir)  # writable, as run's --out, before anything is written
        out = _prepare_directory(out_dir)
        with holding_lock(out):
            return _run_locked(spec, out, runs, texts, record, base_name, executor,
                               resume=resume, retry_failed=retry_failed, overwrite=overwrite,
                               figures=figures, progress=progress, workers=workers,
                               dashboard=dashboard, on_dashboard=on_dashboard,
                               batch=batch)
    finally:
        if own and executor is not None:
            executor.close()


def _tasks(spec: SweepSpec, groups: list[list[Run]], texts: dict, base_name: str
           ) -> list[Task]:
    """A task per group of runs: a single run's, or an ensemble's (a batch
    task keyed by its first member)."""
    tasks = []
    for group in groups:
        files: dict = {}
        for run in group:
            files.update(scenario_robot_files(run.scenario) or {})
        options = {"name": base_name, "wall_time_limit": spec.wall_time_limit,
                   "figures": spec.run_figures, "robot_files": files or None}
        if len(group) == 1:
            tasks.append(Task(key=group[0].id, text=texts[group[0].id], **options))
        else:
            tasks.append(Task(key=f"batch-{group[0].id}", text="", **options,
                              members=[(run.id, texts[run.id]) for run in group]))
    return tasks


def _member_results(task: Task, result: dict) -> dict[str, dict]:
    """Run id -> result of a task's result: a batch's per member (a batch
    that crashed or timed out gives each member its status)."""
    if task.members is None:
        return {task.key: result}
    members = result.get("members")
    if isinstance(members, dict):
        return {key: members.get(key, _missing(result)) for key, _ in task.members}
    return {key: dict(result) for key, _ in task.members}


def _missing(result: dict) -> dict:
    return {"status": "failed", "metrics": {}, "wall_time": float("nan"), "warnings": [],
            "error": "its ensemble task returned no result for it"}


def _run_locked(spec, out, runs, texts, record, base_name, executor, *, resume, retry_failed,
                overwrite, figures, progress, workers, dashboard, on_dashboard, batch=None):
    import yaml

    _open(out, record, resume=resume, overwrite=overwrite)
    clean_temporaries(out, [r.id for r in runs])
    previous = _previous(out, runs, texts) if resume else {}
    (out / RUNS_DIR).mkdir(exist_ok=True)
    write_text_atomic(out, SPEC_FILE,
                      yaml.safe_dump(record, sort_keys=False, default_flow_style=None))
    published = _Published(out, runs, previous)
    results: dict[str, dict] = {}
    todo = _todo(runs, previous, retry_failed, results)
    write_table(out, spec, runs, results)
    published.write()
    if isinstance(progress, bool) or progress is None:
        progress = Progress(len(todo)) if progress or progress is None else None
    tasks = _tasks(spec, group_runs(todo, batch or spec.batch), texts, base_name)

    def deliver_one(key: str, result: dict) -> None:
        target = out / RUNS_DIR / key
        results[key] = deliver(result, target, overwrite=target.exists())
        published.add_run(key)
        if progress is not None:
            progress.update(key, results[key])

    def done(task: Task, result: dict) -> None:
        for key, member in _member_results(task, result).items():
            deliver_one(key, member)
        write_table(out, spec, runs, results)
        published.write()

    interrupted = 0
    local = None
    try:
        if tasks and executor is None:
            executor = local = Executor(workers=min(workers or os.cpu_count() or 1, len(tasks)),
                                        dashboard=dashboard, on_dashboard=on_dashboard)
            local.start()
        if tasks:
            executor.map(tasks, on_done=done)
    except Interrupted as e:
        interrupted = int(e.signum)
    finally:
        if local is not None:
            local.close()
    _recover(out, todo, texts, results, published)
    write_table(out, spec, runs, results)
    if figures and not interrupted:
        from drake_admittance.studies.figures import save_sweep_figures

        published.files |= {p.name for p in save_sweep_figures(out)}
    published.write()
    return SweepOutcome(out, runs, results, interrupted, len(runs) - len(todo))
