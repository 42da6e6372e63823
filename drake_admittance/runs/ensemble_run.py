"""Runs K scenarios that share their structure as one ensemble diagram
(:func:`drake_admittance.ensemble.diagram.build_ensemble`) and writes each
member's results directory, the same files as :func:`.run.run_scenario`
writes for the member simulated alone.

A member that does not complete in the ensemble is not written: its entry
is None, and the caller runs it alone (``studies.tasks.run_batch_task``).
A member whose scenario does not validate (a NaN initial state, say) runs
alone at once, where it fails with its error; the others form the
ensemble.
When the ensemble simulation stops early (a solver failure, a non-finite
state, its wall-clock limit), the members whose logs went non-finite are
the suspects: they run alone, and the others again as an ensemble without
them; without a suspect the two halves run again as ensembles. So one bad
member never costs the others their results, and ends up alone.

Each member's ``metrics.json`` ``run`` section gives the ensemble's
integrator figures (steps, derivative evaluations: shared by the members),
its wall time divided by K as the member's ``wall_time``, and
``ensemble_members`` (K) and ``ensemble_wall_time``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_admittance.config.scenario import Scenario
from drake_admittance.config.scenario_file import dump_scenario
from drake_admittance.diagram.simulate import (
    SimulationLog,
    Stopper,
    advance_in_chunks,
    default_simulator_config,
    finite_prefix,
)
from drake_admittance.plant.nominal_model import NominalModel
from drake_admittance.plant.robot_plant import make_nominal_plant, robot_spec
from drake_admittance.results.store import PendingDir, check_target
from drake_admittance.runs.derived import postprocess
from drake_admittance.runs.run import (
    RunOutcome,
    SimulatedRun,
    first_non_finite,
    publish_run,
    quiet_numerics,
    stability_check,
)


@dataclass
class EnsembleLog:
    """How an ensemble simulation ended: each member's log (its signals as
    a single run's SimulationLog has them), the error ("" when it reached
    the final time) and the wall time of the whole ensemble [s]."""

    logs: list[SimulationLog]
    error: str
    wall_time: float


def _member_view(scenario: Scenario, x0: np.ndarray) -> SimpleNamespace:
    """What the stability check and the post-processing read of a single
    run's DiagramHandles, for one member: its config, nominal model, robot
    and x0."""
    config = scenario.diagram_config()
    spec = robot_spec(config.plant.robot)
    nominal_config = config.nominal_plant if config.nominal_plant is not None else config.plant
    nominal = NominalModel(make_nominal_plant(nominal_config), spec)
    return SimpleNamespace(config=config, nominal=nominal, plant=SimpleNamespace(spec=spec),
                           x0=np.asarray(x0, dtype=float), n=spec.num_joints)


def _member_logs(handles, context, k: int, failed: bool) -> tuple[dict, bool]:
    """Member k's signals (a failed run's cut before the first non-finite
    sample) and whether they hold a non-finite value."""
    signals = handles.member_signals(context, k)
    if failed:
        return finite_prefix(signals)
    return signals, bool(first_non_finite(signals))


def simulate_ensemble(handles, scenario: Scenario, wall_time_limit: float | None = None
                      ) -> tuple[EnsembleLog, list[bool]]:
    """Simulates the ensemble of :func:`~drake_admittance.ensemble.diagram.
    build_ensemble` to ``scenario.final_time`` with ``scenario.simulator``
    (member 0's: the members share them) and returns each member's log,
    and per member whether its state or logs went non-finite. Never raises
    for a failed simulation: the log's ``error`` says why it stopped."""
    K = handles.num_members
    start_bad = [not np.all(np.isfinite(handles.member_state(handles.x0, k)))
                 for k in range(K)]
    if any(start_bad):  # Drake refuses a non-finite plant state outright
        return EnsembleLog([], "non-finite initial state", 0.0), start_bad
    simulator = Simulator(handles.diagram)
    ApplySimulatorConfig(scenario.simulator or default_simulator_config(), simulator)
    start = time.perf_counter()
    stopper = Stopper(start + wall_time_limit if wall_time_limit is not None else None, None)
    error = ""
    try:
        handles.initialize(simulator.get_mutable_context())
        simulator.Initialize()
        reason = advance_in_chunks(simulator, handles.members[0].log_period,
                                   scenario.final_time, None, stopper)
        if reason:
            error = f"the ensemble's wall-clock limit of {wall_time_limit:g} s reached"
    except (Exception, SystemExit) as e:
        error = f"{type(e).__name__}: {e}"
    wall_time = time.perf_counter() - start
    context, integrator = simulator.get_context(), simulator.get_integrator()
    logs, bad = [], []
    for k in range(K):
        signals, non_finite = _member_logs(handles, context, k, failed=bool(error))
        logs.append(SimulationLog(
            signals=signals, num_steps=integrator.get_num_steps_taken(),
            num_derivative_evaluations=integrator.get_num_derivative_evaluations(),
            final_time=context.get_time(), wall_time=wall_time / K))
        bad.append(non_finite or not _member_state_is_finite(handles, context, k))
    return EnsembleLog(logs, error, wall_time), bad


def _member_state_is_finite(handles, context, k: int) -> bool:
    plant = handles.plant.plant
    x = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(context))
    return bool(np.all(np.isfinite(handles.member_state(x, k))))


def run_ensemble(scenarios: list[Scenario], out_dirs: list[str | Path], *, name: str,
                 figures: bool = False, wall_time_limit: float | None = None,
                 warn: Callable[[int, str], None] | None = None
                 ) -> list[RunOutcome | None]:
    """Simulates the scenarios (validated, structure shared) as ensembles
    and writes member k's results directory ``out_dirs[k]``; entry k is
    its RunOutcome, or None where member k must run alone (see the module
    docstring). ``wall_time_limit`` is per member: the ensemble's is K
    times it. ``warn(k, message)`` receives member k's stability warnings.
    ValueError where the members cannot form an ensemble."""
    from drake_admittance.ensemble.diagram import build_ensemble

    K = len(scenarios)
    if K < 2:
        return [None] * K
    for out_dir in out_dirs:
        check_target(out_dir, False)
    invalid = [k for k, s in enumerate(scenarios) if not _valid(s, name)]
    if invalid:  # they run alone, and fail there with their error
        return _rerun_without_suspects(scenarios, out_dirs, [k in invalid for k in range(K)],
                                       name=name, figures=figures,
                                       wall_time_limit=wall_time_limit, warn=warn)
    start = time.perf_counter()
    handles = build_ensemble([s.diagram_config() for s in scenarios])
    views = [_member_view(s, handles.member_state(handles.x0, k))
             for k, s in enumerate(scenarios)]
    warnings = [stability_check(s, v, (lambda m, k=k: warn(k, m)) if warn else None)
                for k, (s, v) in enumerate(zip(scenarios, views, strict=True))]
    pending = [PendingDir(out_dir) for out_dir in out_dirs]
    outcomes: list[RunOutcome | None] = [None] * K
    try:
        with quiet_numerics():
            ensemble, bad = simulate_ensemble(
                handles, scenarios[0], K * wall_time_limit if wall_time_limit else None)
            extra = {"ensemble_members": K, "ensemble_wall_time": ensemble.wall_time}
            for k, scenario in enumerate(scenarios):
                if ensemble.error or bad[k]:
                    continue
                log = ensemble.logs[k]
                run = SimulatedRun("ok", "", log, postprocess(views[k], log))
                outcomes[k] = publish_run(scenario, out_dirs[k], pending[k], name, run,
                                          warnings[k], start, figures=figures,
                                          extra_run_stats=extra)
    finally:
        for outcome, p in zip(outcomes, pending, strict=True):
            if outcome is None:
                p.discard()
    if ensemble.error:
        return _rerun_without_suspects(scenarios, out_dirs, bad, name=name, figures=figures,
                                       wall_time_limit=wall_time_limit, warn=warn)
    return outcomes


def _valid(scenario: Scenario, name: str) -> bool:
    """Whether the scenario validates and round-trips as a single run's must."""
    try:
        scenario.validate()
        dump_scenario(scenario, name)
    except ValueError:
        return False
    return True


def _rerun_without_suspects(scenarios, out_dirs, bad, **options) -> list[RunOutcome | None]:
    """After an ensemble that stopped early: the suspects (``bad``) alone
    and the others again as an ensemble; without a suspect to name (or all
    of them), the two halves again as ensembles, so that a failing member
    ends alone after at most log2 K reruns."""
    K = len(scenarios)
    suspects = [k for k in range(K) if bad[k]]
    if suspects and len(suspects) < K:
        parts = [[k for k in range(K) if not bad[k]]]
    else:
        parts = [list(range(K // 2)), list(range(K // 2, K))]
    outcomes: list[RunOutcome | None] = [None] * K
    warn = options.pop("warn")
    for part in parts:
        again = run_ensemble([scenarios[k] for k in part], [out_dirs[k] for k in part],
                             warn=(lambda j, m, part=part: warn(part[j], m)) if warn else None,
                             **options)
        for j, k in enumerate(part):
            outcomes[k] = again[j]
    return outcomes
