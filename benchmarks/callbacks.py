"""What each Python callback of a sampled scenario costs per control period.

    python benchmarks/callbacks.py baxter_admittance
    python benchmarks/callbacks.py baxter_admittance --scenario-text '{preset: study}'

``--only ROW`` (repeatable) times the named rows alone. Under callgrind,
the difference of the instructions of two runs that differ only in
``--number`` (with ``--repeats 1``), divided by the difference of the
numbers, is one call's instruction count (docs/study_mode.md, Speed)::

    valgrind --tool=callgrind python benchmarks/callbacks.py baxter_admittance \
        --scenario-text '{preset: study}' --only 'observer sample' --repeats 1 --number 1000

Advances the scenario to ``--at`` seconds, then times, at that context,
each piece of Python work one sampling period does (CPU time, the best of
``--repeats`` batches of ``--number`` calls), and prints the cost of one
Python operation (a port evaluation, a 7-entry numpy product) beside them:
the work per period is a few dozen such operations, so their cost sets the
floor of a Python system's period (docs/study_mode.md, Speed).

Rows, where the scenario has the system:

- ``controller law``: the control law at the present inputs (the
  inputs read, the errors, the RBF features, Ŵ r and eq. (26));
- ``controller sample``: the controller's sampling event (τ_k, e_v, the
  update laws' forcing, and per period the weights). With a discrete plant
  (direct output) the event reuses the law the ``tau`` output computed at
  that instant, so a period costs both rows; otherwise the event computes
  the law itself and this row includes it;
- ``observer sample``: the momentum observer's sampling event (eq. 23 over
  the period, then the new sample's model terms);
- ``observer model terms``: of which the nominal model's mass matrix,
  gravity and bias terms;
- ``external torque``: the external torque source's law.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_admittance.config.scenario_file import load_scenario, shipped_scenario_file
from drake_admittance.runs.run import build


def _best(call, number: int, repeats: int) -> float:
    """The best per-call CPU time [µs] of ``repeats`` batches of ``number``."""
    best = math.inf
    for _ in range(repeats):
        start = time.process_time()
        for _ in range(number):
            call()
        best = min(best, (time.process_time() - start) / number)
    return 1e6 * best


def _rows(handles, root) -> dict:
    rows = {}
    controller = handles.systems["controller"]
    context = controller.GetMyMutableContextFromRoot(root)
    if getattr(controller, "sample_period", 0.0) > 0:
        update = controller.AllocateDiscreteVariables()
        rows["controller law"] = lambda: controller._present_law(context)
        rows["controller sample"] = lambda: controller._update_sample(context, update)
    observer = handles.systems.get("observer")
    if observer is not None and getattr(observer, "_sample_period", 0.0) > 0:
        observer_context = observer.GetMyMutableContextFromRoot(root)
        state = observer.AllocateDiscreteVariables()
        rows["observer sample"] = lambda: observer._write_sampled_update(
            observer_context, state.get_mutable_value(0), state.get_mutable_value(1))
        x = np.array(observer.GetInputPort("x").Eval(observer_context))
        q, v = x.reshape(2, -1)
        D = observer._model.mass_matrix(q)
        rows["observer model terms"] = lambda: observer._model.sample_terms(q, v, D, 1e-3)
    source = handles.systems.get("external_torque")
    if source is not None:
        t = root.get_time()
        x_plant = np.array(controller.GetInputPort("x").Eval(context))
        rows["external torque"] = lambda: source.torque(t, x_plant)
    # The unit operations, on the controller's context.
    x_port = controller.GetInputPort("x")
    a, b = np.ones(7), np.ones(7)
    rows["one port evaluation (unit)"] = lambda: x_port.Eval(context)
    rows["one 7-entry numpy product (unit)"] = lambda: a * b
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", help="name of a shipped scenario")
    parser.add_argument("--scenario-text", default="", metavar="YAML",
                        help="YAML mapping merged over the scenario")
    parser.add_argument("--at", type=float, default=0.5, help="simulated time [s] to time at")
    parser.add_argument("--number", type=int, default=2000, help="calls per batch")
    parser.add_argument("--repeats", type=int, default=5, help="batches")
    parser.add_argument("--only", action="append", default=[], metavar="ROW",
                        help="time only this row (repeatable)")
    args = parser.parse_args(argv)
    if not (math.isfinite(args.at) and args.at > 0):
        parser.error(f"--at: must be a finite time > 0, got {args.at:g}")
    if args.number < 1:
        parser.error(f"--number: must be at least 1, got {args.number}")
    if args.repeats < 1:
        parser.error(f"--repeats: must be at least 1, got {args.repeats}")
    path = shipped_scenario_file(args.scenario)
    if path is None:
        parser.error(f"no shipped scenario named '{args.scenario}'")
    _, scenario = load_scenario(path, args.scenario, args.scenario_text)
    if not scenario.control_period > 0:
        parser.error(f"{args.scenario}: not a sampled scenario (control_period is 0)")
    if args.at > scenario.final_time:
        parser.error(f"--at: must be at most the scenario's final_time "
                     f"({scenario.final_time:g}), got {args.at:g}")
    handles = build(scenario)
    simulator = Simulator(handles.diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    handles.initialize(simulator.get_mutable_context())
    simulator.Initialize()
    simulator.AdvanceTo(args.at)
    rows = _rows(handles, simulator.get_mutable_context())
    unknown = [row for row in args.only if row not in rows]
    if unknown:
        parser.error(f"--only: no row '{unknown[0]}' for this scenario "
                     f"(rows: {', '.join(rows)})")
    if args.only:
        rows = {label: call for label, call in rows.items() if label in args.only}
    print(f"{args.scenario} {args.scenario_text or ''} at t = {args.at:g} s "
          f"(CPU time per call, best of {args.repeats} × {args.number})")
    for label, call in rows.items():
        print(f"{label:34s} {_best(call, args.number, args.repeats):8.2f} µs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
