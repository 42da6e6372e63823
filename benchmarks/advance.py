"""Builds a shipped scenario and advances its simulator to time T, nothing
else: the unit for a deterministic cost comparison under callgrind, whose
instruction counts do not drift with the machine's speed as wall time does.

    valgrind --tool=callgrind --collect-atstart=no \\
        --toggle-collect='*Simulator<double>::AdvanceTo*' \\
        python benchmarks/advance.py baxter_admittance 0.3

counts the instructions inside ``Simulator::AdvanceTo`` only (the "Collected"
line); build and initialization are left out. ``--scenario-text`` merges a
YAML mapping over the scenario (e.g. ``'{preset: study}'``, see
docs/study_mode.md); ``--reference`` advances the benchmark's C++ reference
diagram of the scenario instead (benchmarks/run_benchmarks.py);
``--no-python-work`` empties the project's Python callbacks first, as
benchmarks/floor.py's "no Python work" rows do (the diagram's own cost).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from drake_admittance.config.scenario_file import load_scenario, shipped_scenario_file
from drake_admittance.runs.run import build


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", help="name of a shipped scenario")
    parser.add_argument("final_time", type=float, help="simulated time T [s]")
    parser.add_argument("--scenario-text", default="", metavar="YAML",
                        help="YAML mapping merged over the scenario")
    parser.add_argument("--reference", action="store_true",
                        help="advance the C++ reference diagram instead")
    parser.add_argument("--no-python-work", action="store_true",
                        help="empty the Python callbacks' work, as floor.py does")
    args = parser.parse_args(argv)
    if not (math.isfinite(args.final_time) and args.final_time > 0):
        parser.error(f"final_time: must be a finite time > 0, got {args.final_time:g}")
    if args.reference and args.no_python_work:
        parser.error("--no-python-work: the C++ reference has no Python work")
    path = shipped_scenario_file(args.scenario)
    if path is None:
        parser.error(f"no shipped scenario named '{args.scenario}'")
    _, scenario = load_scenario(path, args.scenario, args.scenario_text)
    # The sibling scripts this one borrows from.
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    if args.reference:
        from run_benchmarks import _reference_run

        scenario.final_time = args.final_time
        figures = _reference_run(scenario)
        print(f"{args.scenario} (C++ reference): t = {args.final_time:g} s, "
              f"{round(figures['steps_per_sim_s'] * args.final_time)} steps")
        return 0
    if args.no_python_work:
        from floor import _no_python_work

        _no_python_work()
    handles = build(scenario)
    simulator = Simulator(handles.diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    handles.initialize(simulator.get_mutable_context())
    simulator.Initialize()
    simulator.AdvanceTo(args.final_time)
    integrator = simulator.get_integrator()
    print(f"{args.scenario}: t = {args.final_time:g} s, {integrator.get_num_steps_taken()} steps, "
          f"{integrator.get_num_derivative_evaluations()} derivative evaluations")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
