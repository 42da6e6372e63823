"""Runs a scenario end to end: build, simulate, post-process, write the
results directory.

The results directory is written through :mod:`.store`: into a temporary
directory beside the target, moved into place at the end, never replacing
anything but exactly a previous run's files (and that only with
``overwrite``), never replacing a complete result with a partial one.
Signals are handled by :mod:`.interrupt`: SIGINT and SIGTERM during a run
stop it with its logs so far and status "interrupted".
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import time
import warnings as warnings_module
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_admittance.common.interrupt import stop_requests
from drake_admittance.config.scenario import Scenario
from drake_admittance.config.scenario_file import dump_scenario
from drake_admittance.diagram.build import DiagramHandles, build_diagram
from drake_admittance.diagram.simulate import SimulationFailure, SimulationLog, simulate
from drake_admittance.plant.robot_plant import robot_name, robot_spec
from drake_admittance.results.directory import (
    Results,
    ResultsError,
    check_signals,
    write_log,
    write_metrics,
    write_scenario,
)
from drake_admittance.results.metrics import compute_metrics, run_statistics, wall_frame
from drake_admittance.results.store import (
    PendingDir,
    ResultsWriteError,
    check_target,
)
from drake_admittance.runs.derived import postprocess
from drake_admittance.runs.stability import sampled_loop_warnings, stability_warnings

WARNING_PREFIX = "drake-admittance: warning: "
# Statuses of a results directory: a complete run, and three ways to end early.
STATUSES = ("ok", "failed", "timeout", "interrupted")

class VariantError(ValueError):
    """A scenario of a comparison failed validation; ``name`` says which."""

    def __init__(self, name: str, error: ValueError):
        super().__init__(str(error))
        self.name = name
        self.error = error


@dataclass
class RunOutcome:
    """What :func:`run_scenario` did: the results directory, the status
    ("ok", "failed", "timeout" or "interrupted", see :data:`STATUSES`), the
    metrics written, the reason when the run did not complete, the signal
    that interrupted it, and a note (e.g. that a partial result was kept
    beside a complete earlier one instead of replacing it)."""

    path: Path
    name: str
    status: str
    metrics: dict
    error: str = ""
    signum: int = 0
    note: str = ""

    @property
    def ok(self) -> bool:
        return self.status == "ok"

def check_output_dir(path: str | Path, overwrite: bool) -> Path:
    """Raises OutputDirError unless ``path`` can receive new results (see
    :func:`.store.check_target`); returns the directory to write."""
    return check_target(path, overwrite)


def first_non_finite(signals: dict[str, np.ndarray]) -> str:
    for name, value in signals.items():
        bad = ~np.isfinite(value)
        if bad.any():
            row = int(np.argwhere(bad)[0][0])
            return f"non-finite {name} at t = {signals['t'][row]:.6g} s"
    return ""


def _run_stats(scenario: Scenario, log: SimulationLog) -> dict:
    return run_statistics(
        wall_time=log.wall_time,
        simulated_time=log.final_time - scenario.simulator.start_time,
        num_steps=log.num_steps,
        num_derivative_evaluations=log.num_derivative_evaluations,
    )


def run_metrics(scenario: Scenario, name: str, signals, log: SimulationLog,
             total_wall: float) -> dict:
    n = scenario.num_joints
    tau_min, tau_max = scenario.saturation.limits(n)
    metrics = {"status": "ok", "scenario_name": name, "robot": robot_name(scenario.plant.robot)}
    metrics["joint_names"] = list(robot_spec(scenario.plant.robot).joint_names)
    metrics["transient"] = scenario.transient
    metrics.update(compute_metrics(
        signals, transient=scenario.transient, tau_min=tau_min, tau_max=tau_max,
        saturation_enabled=scenario.saturation.enabled,
        wall_normal=_wall_normal(scenario, signals),
        contact_stiffness=scenario.plant.contact.point_stiffness,
    ))
    metrics["run"] = _run_stats(scenario, log)
    metrics["run"]["total_wall_time"] = total_wall
    return metrics


def early_end_metrics(scenario: Scenario, name: str, run: SimulatedRun,
                      warnings: list[str]) -> dict:
    return {
        "status": run.status, "scenario_name": name, "error": run.error,
        "simulated_time_reached": run.log.final_time,
        "final_time": scenario.final_time,
        "warnings": warnings,
        "run": _run_stats(scenario, run.log),
    }


def _wall_normal(scenario: Scenario, signals) -> np.ndarray | None:
    """The obstacle's wall normal (towards the hand's start), if any."""
    o = scenario.plant.obstacle
    if o is None or "p_ee" not in signals:
        return None
    return wall_frame(o.size, o.position, o.rpy_deg, signals["p_ee"][0])[0]


@contextlib.contextmanager
def quiet_numerics():
    """No numpy floating-point warnings (a diverging run overflows; its
    status says it failed). Changes no number."""
    with np.errstate(all="ignore"), warnings_module.catch_warnings():
        warnings_module.simplefilter("ignore", RuntimeWarning)
        yield


def build(scenario: Scenario) -> DiagramHandles:
    """Validates ``scenario`` and builds its diagram (ValueError naming the
    field on bad configuration)."""
    scenario.validate()
    return build_diagram(scenario.diagram_config())


@dataclass
class SimulatedRun:
    """How the simulation ended: status, reason, the log, the signals
    (logs and derived), and the signal that stopped it."""

    status: str
    error: str
    log: SimulationLog
    signals: dict
    signum: int = 0


def _check_arguments(name: str, wall_time_limit: float | None) -> None:
    if not name:
        raise ValueError("name: must not be empty")
    if wall_time_limit is not None and not wall_time_limit > 0:
        raise ValueError(f"wall_time_limit: must be > 0, got {wall_time_limit}")


def stability_check(scenario: Scenario, handles: DiagramHandles,
                     warn: Callable[[str], None] | None) -> list[str]:
    """The violated stability conditions, each passed to ``warn``."""
    joint_names = robot_spec(scenario.plant.robot).joint_names
    warnings = stability_warnings(scenario, joint_names)
    warnings += sampled_loop_warnings(
        scenario, handles.nominal.mass_matrix(handles.x0[: handles.n]), joint_names
    )
    for message in warnings:
        if warn is not None:
            warn(message)
        else:
            print(f"{WARNING_PREFIX}{message}", file=sys.stderr, flush=True)
    return warnings


def _simulate(scenario: Scenario, handles: DiagramHandles, progress, wall_time_limit,
              signalled: Callable[[], int]) -> SimulatedRun:
    """Simulates and post-processes; a failure, timeout or stop request
    ends the run early with the logs so far."""
    status, error = "ok", ""
    try:
        log = simulate(handles, final_time=scenario.final_time,
                       simulator_config=scenario.simulator, progress=progress,
                       wall_time_limit=wall_time_limit,
                       stop_requested=lambda: bool(signalled()))
    except SimulationFailure as e:
        log, status, error = e.log, "failed", str(e)
    signum = 0
    if status == "ok" and log.stop_reason:
        status = log.stop_reason
        if status == "timeout":
            error = f"wall-clock limit of {wall_time_limit:g} s reached"
        else:
            signum = signalled()
            error = f"interrupted ({_signal_name(signum)})"
        error = f"at t = {log.final_time:.6g} s: {error}"
    signals = postprocess(handles, log)
    if status == "ok":
        error = first_non_finite(signals)
        status = "failed" if error else "ok"
    return SimulatedRun(status, error, log, signals, signum)


def _signal_name(signum: int) -> str:
    return signal.Signals(signum).name if signum else "stop request"


def write_run_files(directory: Path, scenario: Scenario, name: str, run: SimulatedRun,
                    metrics: dict, figures: bool) -> None:
    """The results files of ``run`` into ``directory``: the scenario, the
    log (if anything usable was logged), the metrics and the figures."""
    write_scenario(directory, name, scenario)
    if run.status == "ok":
        write_log(directory, run.signals, scenario.num_joints)
    else:
        try:
            check_signals(run.signals, scenario.num_joints)
        except ResultsError:
            pass  # nothing usable was logged
        else:
            write_log(directory, run.signals, scenario.num_joints)
    write_metrics(directory, metrics)
    if figures and run.status == "ok":
        from drake_admittance.figures.plotting import save_figures

        save_figures(_results_from(name, scenario, metrics, run.signals, directory),
                     directory)


def run_scenario(
    scenario: Scenario,
    out_dir: str | Path,
    *,
    name: str,
    overwrite: bool = False,
    progress: Callable[[float], None] | None = None,
    figures: bool = True,
    handles: DiagramHandles | None = None,
    wall_time_limit: float | None = None,
    warn: Callable[[str], None] | None = None,
) -> RunOutcome:
    """Simulates ``scenario`` and writes its results directory ``out_dir``.

    Bad input raises before anything is written: ValueError naming the field
    for the configuration, OutputDirError for the directory (see
    :func:`.store.check_target`; it is checked to be writable first). A run
    that does not complete does not raise: the directory is written with the
    signals logged until it stopped and a status (``metrics.json``):

    - "failed": a simulation error (non-finite state, integrator step below
      its minimum, an exception of a system);
    - "timeout": ``wall_time_limit`` seconds of wall-clock time elapsed;
    - "interrupted": SIGINT (Ctrl-C) or SIGTERM during the run (in the main
      thread; a second signal aborts without writing anything).

    Such a partial result never replaces a complete earlier one in
    ``out_dir``: it is kept beside it (``RunOutcome.path`` and ``note`` say
    where). If ``out_dir`` appeared while the run simulated,
    :class:`PublishConflict` (an OutputDirError) names where the result was
    kept instead; if the results cannot be written (e.g. a full disk),
    :class:`ResultsWriteError`, with ``out_dir`` as it was.

    The stability conditions of the paper (:func:`stability_warnings`) and,
    for a sampled controller, of the sampled loop
    (:func:`sampled_loop_warnings`) are checked first; each violation is
    passed to ``warn`` (default: one line ``drake-admittance: warning: ...``
    on stderr) and listed under ``warnings`` in ``metrics.json``.

    ``handles`` may pass a diagram already built from ``scenario`` by
    :func:`build`.
    """
    check_target(out_dir, overwrite)
    _check_arguments(name, wall_time_limit)
    start = time.perf_counter()
    if handles is None:
        handles = build(scenario)
    dump_scenario(scenario, name)  # fails before any work if it cannot round-trip
    warnings = stability_check(scenario, handles, warn)
    pending = PendingDir(out_dir, overwrite=overwrite)
    with stop_requests() as signalled, quiet_numerics():
        try:
            run = _simulate(scenario, handles, progress, wall_time_limit, signalled)
        except BaseException:
            pending.discard()
            raise
        return publish_run(scenario, out_dir, pending, name, run, warnings, start,
                           figures=figures)


def publish_run(scenario: Scenario, out_dir: str | Path, pending: PendingDir, name: str,
                run: SimulatedRun, warnings: list[str], start: float, *, figures: bool,
                extra_run_stats: dict | None = None) -> RunOutcome:
    """The results directory of a simulated ``run`` of ``scenario``: its
    metrics (with ``extra_run_stats`` merged into their ``run`` section),
    files and publication at ``out_dir`` through ``pending`` (made before
    the run simulated) as :func:`run_scenario` describes; ``start`` is the
    run's start on ``time.perf_counter``'s clock."""
    try:
        if run.status == "ok":
            metrics = run_metrics(scenario, name, run.signals, run.log,
                                  time.perf_counter() - start)
            metrics["warnings"] = warnings
        else:
            metrics = early_end_metrics(scenario, name, run, warnings)
        if extra_run_stats:
            metrics["run"].update(extra_run_stats)
        try:
            write_run_files(pending.path, scenario, name, run, metrics, figures)
            path, note = pending.publish(run.status)
        except OSError as e:
            raise ResultsWriteError(
                f"{pending.target}: could not write the results: {e.strerror or e}"
            ) from None
    except BaseException:
        pending.discard()
        raise
    if path == pending.target and os.fspath(out_dir) != os.fspath(path):
        path = Path(out_dir)  # written through a symlink: name it as given
    return RunOutcome(path, name, run.status, metrics, run.error, run.signum, note)


def _results_from(name, scenario, metrics, signals, path) -> Results:
    results = Results(name=name, scenario=scenario, metrics=metrics, path=path)
    for k, v in signals.items():
        setattr(results, k, v)
    return results
