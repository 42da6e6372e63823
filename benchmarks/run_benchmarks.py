"""Times every shipped scenario at full length, against a C++ reference diagram.

For each scenario (every named scenario of every shipped file) it reports the
wall time, real-time factor, integrator steps and derivative evaluations per
simulated second, and µs per derivative evaluation; and, in the same run, the
same figures for a reference diagram with the same plant, obstacle and
trajectory driven by Drake's C++ ``InverseDynamicsController``: each
scenario's own arm (``plant.robot``: Baxter, the iiwa 14, the Panda, the
planar arm or a user's model), its nominal model built from the same file. With
``--accuracy-check`` it also reruns each scenario at accuracy 1e-7 and reports
the largest joint-position deviation of the benchmarked run from it.

    python benchmarks/run_benchmarks.py --out benchmark.json
    python benchmarks/run_benchmarks.py --only baxter_admittance --accuracy-check
    python benchmarks/run_benchmarks.py --no-reference   # the scenarios alone
    python benchmarks/run_benchmarks.py --mode all --accuracy-check

``--mode`` picks what is timed: ``default`` (the scenarios as shipped),
``per_period`` (``controller.weight_update: per_period`` only), ``study``
(``preset: study``: per-period weights and the discrete SAP plant, see
docs/study_mode.md), ``both`` (default and study) or ``all``. The modes
other than the default apply to sampled-controller scenarios only. Every
mode is compared with the same C++ reference (the default scenario's
continuous plant, its command held at the control period), measured in the
same run: the table ends with each mode's real-time factor as a ratio to the
reference's, and with ``--accuracy-check`` each mode's largest joint-position
deviation from the default scenario rerun at accuracy 1e-7.

Independent runs go in parallel across the cores (``--jobs``). ``--clock
cpu`` times each run by its process's CPU time instead of wall time ("wall
[s]" and the real-time factors are then CPU seconds), which other work on a
shared machine disturbs less. ``--repeats N`` times each scenario N times in
rounds, every round running each mode and then the reference, and keeps
each one's fastest run: the ratios then compare best with best, from runs
spread over the same minutes, which matters on a machine whose speed
drifts between minutes.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np


def _reference_run(scenario, clock=time.perf_counter) -> dict:
    """The scenario's plant, obstacle and trajectory under Drake's C++
    InverseDynamicsController (PID on the full nominal model), its command
    held by a C++ ZeroOrderHold when the scenario's controller is sampled
    (so both take the same integrator steps between samples). ``clock``
    times the run (its "wall_time_s"): wall time unless told otherwise."""
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
    from pydrake.systems.controllers import InverseDynamicsController
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource, Multiplexer, ZeroOrderHold

    from drake_admittance.plant.robot_plant import add_robot_plant, make_nominal_plant
    from drake_admittance.systems.trajectory import SinusoidTrajectory

    builder = DiagramBuilder()
    handles = add_robot_plant(builder, scenario.plant)
    n = handles.spec.num_joints
    zeros = builder.AddSystem(ConstantVectorSource(np.zeros(n)))
    builder.Connect(zeros.get_output_port(), handles.applied_torque_input)
    nominal = make_nominal_plant(scenario.plant)
    kp, kd = np.full(n, 51.0), np.full(n, 5.0)
    controller = builder.AddSystem(
        InverseDynamicsController(nominal, kp, np.zeros(n), kd, True)
    )
    trajectory = builder.AddSystem(SinusoidTrajectory(n, scenario.trajectory))
    mux = builder.AddSystem(Multiplexer([n, n]))
    builder.Connect(trajectory.GetOutputPort("q_d"), mux.get_input_port(0))
    builder.Connect(trajectory.GetOutputPort("v_d"), mux.get_input_port(1))
    builder.Connect(mux.get_output_port(), controller.get_input_port_desired_state())
    builder.Connect(
        trajectory.GetOutputPort("a_d"), controller.get_input_port_desired_acceleration()
    )
    plant = handles.plant
    builder.Connect(
        plant.get_state_output_port(handles.model_instance),
        controller.get_input_port_estimated_state(),
    )
    command = controller.get_output_port_control()
    if scenario.control_period > 0:
        hold = builder.AddSystem(ZeroOrderHold(scenario.control_period, n))
        builder.Connect(command, hold.get_input_port())
        command = hold.get_output_port()
    builder.Connect(command, plant.get_actuation_input_port(handles.model_instance))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    context = simulator.get_mutable_context()
    q0 = np.asarray(scenario.q0 or handles.spec.q0, dtype=float)
    plant.SetPositions(plant.GetMyMutableContextFromRoot(context), q0 * np.ones(n))
    simulator.Initialize()
    start = clock()
    simulator.AdvanceTo(scenario.final_time)
    wall = clock() - start
    integrator = simulator.get_integrator()
    return _figures(scenario.final_time, wall, integrator.get_num_steps_taken(),
                    integrator.get_num_derivative_evaluations())


def _figures(final_time, wall, steps, derivatives) -> dict:
    # CENIC reports no derivative evaluations (it solves a convex problem
    # per step instead): µs per derivative is then None, µs per step stays.
    return {
        "wall_time_s": wall,
        "real_time_factor": final_time / wall,
        "steps_per_sim_s": steps / final_time,
        "derivatives_per_sim_s": derivatives / final_time,
        "us_per_derivative": 1e6 * wall / derivatives if derivatives else None,
        "us_per_step": 1e6 * wall / max(steps, 1),
    }


CLOCKS = {"wall": time.perf_counter, "cpu": time.process_time}


def _scenario_run(scenario, accuracy=None, clock=time.perf_counter) -> tuple[dict, dict]:
    from drake_admittance.diagram.simulate import simulate
    from drake_admittance.runs.run import build

    scenario = copy.deepcopy(scenario)
    if accuracy is not None:
        scenario.simulator.accuracy = accuracy
        if not scenario.simulator.use_error_control:
            scenario.simulator.max_step_size /= 10.0
    handles = build(scenario)
    start = clock()
    log = simulate(handles, final_time=scenario.final_time,
                   simulator_config=scenario.simulator)
    wall = clock() - start
    return (
        _figures(scenario.final_time, wall, log.num_steps, log.num_derivative_evaluations),
        {"t": log.signals["t"], "q": log.signals["q"]},
    )


MODES = {"default": ("default",), "per_period": ("per_period",), "study": ("study",),
         "both": ("default", "study"), "all": ("default", "per_period", "study")}


def _variant(scenario, mode: str):
    """The scenario in ``mode`` (a copy), or None where the mode does not
    apply (a continuous-time controller)."""
    from drake_admittance.config.scenario import expand_preset

    if mode == "default":
        return scenario
    if not scenario.control_period > 0:
        return None
    variant = copy.deepcopy(scenario)
    if mode == "study":
        variant.preset = "study"
        return expand_preset(variant)
    controller = getattr(variant.controller, "nn", variant.controller)
    if not hasattr(controller, "weight_update"):
        return None
    controller.weight_update = "per_period"
    return variant


def _max_deviation(log, tight_log) -> float:
    q_tight = np.column_stack([
        np.interp(log["t"], tight_log["t"], tight_log["q"][:, j])
        for j in range(log["q"].shape[1])
    ])
    return float(np.abs(log["q"] - q_tight).max())


def benchmark_one(args) -> dict:
    path, name, accuracy_check, final_time, reference, modes, clock_name, repeats = args
    clock = CLOCKS[clock_name]
    from drake_admittance.config.scenario_file import load_scenario

    _, scenario = load_scenario(path, name)
    if final_time is not None:
        scenario.final_time = final_time
        scenario.transient = 0.0
    row = {"scenario": name, "file": os.path.basename(str(path)),
           "final_time_s": scenario.final_time,
           "integrator": scenario.simulator.integration_scheme,
           "accuracy": scenario.simulator.accuracy,
           "error_control": scenario.simulator.use_error_control,
           "control_period_s": scenario.control_period}
    logs = {}
    row["modes"] = {}
    row["cpp_reference"] = None
    row["repeats"] = repeats
    # Every run of the modes, all rounds.
    row["modes_wall_time_sum_s"] = 0.0

    def faster(best, figures):
        return figures if best is None or figures["wall_time_s"] < best["wall_time_s"] else best

    variants = {mode: _variant(scenario, mode) for mode in modes}
    # In rounds, each mode then the reference; each keeps its fastest run
    # (the logs, identical from round to round, from the first).
    for _ in range(repeats):
        for mode, variant in variants.items():
            if variant is not None:
                figures, log = _scenario_run(variant, clock=clock)
                row["modes_wall_time_sum_s"] += figures["wall_time_s"]
                row["modes"][mode] = faster(row["modes"].get(mode), figures)
                logs.setdefault(mode, log)
        if reference:
            row["cpp_reference"] = faster(row["cpp_reference"],
                                          _reference_run(scenario, clock=clock))
    row["diagram"] = row["modes"].get("default")
    d = row["diagram"]["us_per_derivative"] if row["diagram"] else None
    c = row["cpp_reference"]["us_per_derivative"] if reference else None
    row["derivative_cost_ratio"] = d / c if d and c else None
    row["rtf_ratio_to_reference"] = {
        mode: figures["real_time_factor"] / row["cpp_reference"]["real_time_factor"]
        for mode, figures in row["modes"].items()
    } if reference else {}
    if accuracy_check:
        # The default at accuracy 1e-7 (a step ten times smaller for a
        # fixed-step scenario) is every mode's reference.
        tight, tight_log = _scenario_run(scenario, accuracy=1e-7, clock=clock)
        row["accuracy_1e-7_wall_time_s"] = tight["wall_time_s"]
        row["max_q_deviation_rad_by_mode"] = {
            mode: _max_deviation(log, tight_log) for mode, log in logs.items()}
        row["max_q_deviation_rad"] = row["max_q_deviation_rad_by_mode"].get("default")
    return row


def _expected_cost(task) -> tuple:
    from drake_admittance.config.scenario_file import load_scenario
    from drake_admittance.plant.robot_plant import robot_name

    path, name = task[:2]
    _, scenario = load_scenario(path, name)
    seven_joints = robot_name(scenario.plant.robot) != "planar"
    return (scenario.plant.obstacle is not None and seven_joints, seven_joints,
            scenario.final_time)


def main(argv=None) -> int:
    from drake_admittance.config.scenario_file import read_scenario_file, shipped_scenario_files

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="benchmark.json", help="JSON file to write")
    parser.add_argument("--only", action="append", default=[],
                        help="benchmark only this scenario name (repeatable)")
    parser.add_argument("--accuracy-check", action="store_true",
                        help="also rerun at accuracy 1e-7 and report the deviation")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--final-time", type=float, default=None,
                        help="simulate every scenario to this time instead of its own "
                             "(a quick check of the script, not a benchmark)")
    parser.add_argument("--mode", choices=sorted(MODES), default="default",
                        help="what to time: the shipped default, per-period weights only, "
                             "the study preset, both (default and study) or all")
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="wall",
                        help="what times each run: wall-clock time, or the process's CPU "
                             "time (steadier on a machine shared with other work)")
    parser.add_argument("--repeats", type=int, default=1,
                        help="time each scenario this many times in rounds (every mode, "
                             "then the reference) and keep each one's fastest run")
    parser.add_argument("--no-reference", action="store_true",
                        help="skip the C++ reference runs: the total wall time is then "
                             "that of the scenarios alone")
    args = parser.parse_args(argv)
    if args.final_time is not None and not (math.isfinite(args.final_time)
                                            and args.final_time > 0):
        parser.error(f"--final-time: must be a finite time > 0, got {args.final_time:g}")
    if args.jobs < 1:
        parser.error(f"--jobs: must be at least 1, got {args.jobs}")
    if args.repeats < 1:
        parser.error(f"--repeats: must be at least 1, got {args.repeats}")

    tasks = []
    known = set()
    for path in shipped_scenario_files():
        for name in read_scenario_file(path).names:
            known.add(name)
            if not args.only or name in args.only:
                tasks.append((str(path), name, args.accuracy_check, args.final_time,
                              not args.no_reference, MODES[args.mode], args.clock,
                              args.repeats))
    unknown = [name for name in args.only or [] if name not in known]
    if unknown:
        parser.error(f"--only: no shipped scenario named '{unknown[0]}' "
                     f"(drake-admittance list shows them)")
    # Longest first (contact scenarios, then by length), so that the last
    # job to finish is a short one; the table keeps the files' order.
    order = sorted(range(len(tasks)), key=lambda i: _expected_cost(tasks[i]), reverse=True)
    start = time.perf_counter()
    with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        done = dict(zip(order, pool.map(benchmark_one, [tasks[i] for i in order]), strict=True))
    rows = [done[i] for i in range(len(tasks))]
    total = time.perf_counter() - start

    header = (f"{'scenario':34s} {'T [s]':>6s} {'h [ms]':>6s} {'wall [s]':>9s} {'RTF':>7s} "
              f"{'steps/s':>9s} {'derivs/s':>9s} {'µs/deriv':>9s} {'C++ RTF':>8s} "
              f"{'C++ µs/d':>9s} {'ratio':>6s} {'max Δq':>9s}")
    print(header)

    def number(value, width: int) -> str:
        return f"{value:{width}.1f}" if value is not None else f"{'n/a':>{width}s}"

    for r in rows:
        if r["diagram"] is None:
            continue
        d, c = r["diagram"], r["cpp_reference"] or {}
        dev = r.get("max_q_deviation_rad")
        print(f"{r['scenario']:34s} {r['final_time_s']:6.1f} {1e3 * r['control_period_s']:6.1f} "
              f"{d['wall_time_s']:9.2f} "
              f"{d['real_time_factor']:7.2f} {d['steps_per_sim_s']:9.0f} "
              f"{d['derivatives_per_sim_s']:9.0f} {number(d['us_per_derivative'], 9)} "
              f"{number(c.get('real_time_factor'), 8)} {number(c.get('us_per_derivative'), 9)} "
              f"{number(r['derivative_cost_ratio'], 6)} "
              f"{'' if dev is None else format(dev, '9.2e')}")
    modes = MODES[args.mode]
    if modes != ("default",):
        print()
        print(f"{'scenario':34s} " + " ".join(
            f"{mode + ' RTF':>15s} {'/C++':>6s} {'max Δq':>9s}" for mode in modes))
        for r in rows:
            cells = []
            for mode in modes:
                figures = r["modes"].get(mode)
                ratio = r["rtf_ratio_to_reference"].get(mode)
                dev = r.get("max_q_deviation_rad_by_mode", {}).get(mode)
                cells.append(
                    f"{format(figures['real_time_factor'], '15.2f') if figures else 'n/a':>15s} "
                    f"{'n/a' if ratio is None else format(ratio, '6.2f'):>6s} "
                    f"{'' if dev is None else format(dev, '9.2e'):>9s}")
            print(f"{r['scenario']:34s} " + " ".join(cells))
    scenarios = sum(r["modes_wall_time_sum_s"] for r in rows)
    print(f"total wall time {total:.1f} s with {args.jobs} parallel jobs "
          f"({'no C++ references; ' if args.no_reference else ''}"
          f"the scenarios alone: {scenarios:.1f} s of simulation, "
          f"{scenarios / max(1, args.jobs):.1f} s per job)")
    with open(args.out, "w") as f:
        json.dump({"total_wall_time_s": total, "jobs": args.jobs,
                   "scenario_wall_time_sum_s": scenarios, "rows": rows}, f, indent=2)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
