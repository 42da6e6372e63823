"""How fast can a shipped scenario's diagram run at best? Times it as
shipped and with the work of its Python systems removed.

    python benchmarks/floor.py baxter_admittance --final-time 3
    python benchmarks/floor.py planar_no_saturation --final-time 5 --repeats 5

Measurements each in a fresh process, CPU time, the best of
``--repeats`` alternated runs (the machine's speed drifts, see
benchmarks/README.md):

- ``shipped``: the scenario as it is;
- ``no Python work``: the same diagram, but the callbacks that do the
  Python systems' work return at once with zero or held values: the
  controllers' torque, sample and e_v, the NN weights' derivative, the
  observer's sample, model terms and derivative, the sampled admittance
  model, the compensator's right-hand side, the external torque, the
  task-space IK update and the contact force (the NN weights' norm, logged
  every 5 ms, and the task-space pose and wrench estimate still compute).
  A sampled controller's ``tau`` and ``e_v`` and the sampled observer's
  estimate are state output ports, which hold their first sample's values.
  Drake still calls them, evaluates their ports and runs their events, so
  this is the cost of the diagram's structure: what no optimization of
  that Python code can go below. The
  closed loop changes (zero or frozen commands), so only the cost per step
  and per evaluation are meaningful; the bound on the real-time factor
  applies that cost to the shipped run's steps and evaluations;
- ``per_period`` and ``per_period, no Python``: the scenario with
  ``controller.weight_update: per_period`` alone (the continuous plant),
  as shipped and with the same callbacks emptied, for a sampled NN
  controller only;
- ``study mode``: the scenario with ``preset: study`` (per-period weights,
  discrete SAP plant; docs/study_mode.md), for a sampled controller only:
  its steps and evaluations are the discrete plant's, so compare its
  real-time factor;
- ``study, no Python work``: study mode with the same callbacks emptied,
  the floor of study mode's diagram (the discrete plant's steps, the
  events and port evaluations that remain, and the joint admittance, which
  study mode runs as Drake's discrete-time ``LinearSystem``);
- ``C++ reference``: the benchmark's reference diagram (same plant, obstacle
  and trajectory under Drake's C++ ``InverseDynamicsController``);
- ``C++ integrator only``: Drake's C++ ``Integrator`` systems with the same
  continuous-state sizes as the scenario's subsystems, under the scenario's
  integrator at fixed steps: the integrator's own arithmetic over the
  diagram state, per step.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def _no_python_work() -> None:
    """Replaces the work of the project's Python callbacks by constant
    results (class attributes, so this must run before the diagram is
    built: ports keep the bound methods they were declared with)."""
    from drake_admittance.controllers import adaptive_nn as adaptive_nn_controller
    from drake_admittance.controllers import base as controller_base
    from drake_admittance.plant import contact_force
    from drake_admittance.systems import (
        admittance,
        external_torque,
        momentum_observer,
        saturation_compensator,
    )
    from drake_admittance.task_space import differential_ik as task_admittance

    def zero_derivatives(self, context, derivatives):
        derivatives.get_mutable_vector().SetZero()

    def zero_output(self, context, output):
        output.SetZero()

    base = controller_base.ControllerBase
    base._update_sample = lambda self, context, state: None
    base._calc_tau = zero_output
    base._calc_e_v = zero_output
    nn = adaptive_nn_controller.AdaptiveNNController
    nn._calc_e_v = zero_output
    nn.DoCalcTimeDerivatives = zero_derivatives
    observer = momentum_observer.MomentumObserver
    observer._write_sampled_update = lambda self, context, out, estimate: None
    observer._terms = lambda self, context: (np.zeros(self._n), np.zeros(self._n))
    observer.DoCalcTimeDerivatives = zero_derivatives
    admittance.SampledAdmittanceModel._deviation = lambda self, context: np.zeros(3 * self._n)
    compensator = saturation_compensator.SaturationCompensator
    compensator.xi_dot = lambda self, xi, e_v, delta_tau: np.zeros(self._n)
    external_torque.ExternalTorqueSource.torque = lambda self, t, x: np.zeros(self._n)
    task_admittance.DifferentialIKReference._update = lambda self, context, state: None
    contact_force.RobotContactForce._calc = zero_output


def _scenario(name: str, final_time: float):
    from drake_admittance.config.scenario_file import load_scenario, shipped_scenario_file

    path = shipped_scenario_file(name)
    if path is None:
        raise SystemExit(f"floor.py: no shipped scenario named '{name}'")
    _, scenario = load_scenario(path, name)
    scenario.final_time = final_time
    scenario.transient = 0.0  # metrics only; any horizon is valid
    return scenario


def _run(simulator, final_time: float) -> dict:
    simulator.Initialize()
    start = time.process_time()
    simulator.AdvanceTo(final_time)
    cpu = time.process_time() - start
    integrator = simulator.get_integrator()
    return {"cpu_s": cpu, "steps": integrator.get_num_steps_taken(),
            "evaluations": integrator.get_num_derivative_evaluations()}


def _diagram_run(name: str, final_time: float, stub: bool, mode: str = "default") -> dict:
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

    from drake_admittance.config.scenario import expand_preset
    from drake_admittance.runs.run import build

    if stub:
        _no_python_work()
    scenario = _scenario(name, final_time)
    if mode == "study":
        scenario.preset = "study"
        expand_preset(scenario)
    elif mode == "per_period":
        scenario.controller.weight_update = "per_period"
    handles = build(scenario)
    simulator = Simulator(handles.diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    handles.initialize(simulator.get_mutable_context())
    row = _run(simulator, final_time)
    row["state_sizes"] = [
        s.num_continuous_states() for s in handles.diagram.GetSystems()
        if s.num_continuous_states() > 0
    ]
    return row


def _reference(name: str, final_time: float) -> dict:
    sys.path.insert(0, str(HERE))
    from run_benchmarks import _reference_run

    figures = _reference_run(_scenario(name, final_time), clock=time.process_time)
    return {"cpu_s": figures["wall_time_s"],
            "steps": round(figures["steps_per_sim_s"] * final_time),
            "evaluations": round(figures["derivatives_per_sim_s"] * final_time)}


def _integrator_only(name: str, final_time: float, sizes: list[int], step: float) -> dict:
    from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource, Integrator

    scenario = _scenario(name, final_time)
    builder = DiagramBuilder()
    for size in sizes:
        integrator = builder.AddSystem(Integrator(size))
        source = builder.AddSystem(ConstantVectorSource(np.full(size, 1e-3)))
        builder.Connect(source.get_output_port(), integrator.get_input_port())
    simulator = Simulator(builder.Build())
    integrator = ResetIntegratorFromFlags(
        simulator, scenario.simulator.integration_scheme, step)
    integrator.set_fixed_step_mode(True)
    return _run(simulator, final_time)


def _one(kind: str, name: str, final_time: float, extra: str) -> dict:
    if kind == "shipped":
        return _diagram_run(name, final_time, stub=False)
    if kind == "stubbed":
        return _diagram_run(name, final_time, stub=True)
    for mode in ("study", "per_period"):
        if kind == mode:
            return _diagram_run(name, final_time, stub=False, mode=mode)
        if kind == f"{mode}_stubbed":
            return _diagram_run(name, final_time, stub=True, mode=mode)
    if kind == "reference":
        return _reference(name, final_time)
    sizes, step = json.loads(extra)
    return _integrator_only(name, final_time, sizes, step)


def _measure(kind: str, name: str, final_time: float, extra: str = "") -> dict:
    out = subprocess.run(
        [sys.executable, __file__, "--one", kind, name, str(final_time), extra],
        check=True, capture_output=True, text=True,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", help="name of a shipped scenario")
    parser.add_argument("--final-time", type=float, default=3.0, help="simulated time [s]")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--one", nargs=4, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one:
        kind, name, final_time, extra = args.one
        print(json.dumps(_one(kind, name, float(final_time), extra)))
        return 0
    if args.scenario is None:
        parser.error("a scenario name is required")
    if not (math.isfinite(args.final_time) and args.final_time > 0):
        parser.error(f"--final-time: must be a finite time > 0, got {args.final_time:g}")
    if args.repeats < 1:
        parser.error(f"--repeats: must be at least 1, got {args.repeats}")
    # (Also a clear error for an unknown name.)
    scenario = _scenario(args.scenario, args.final_time)
    sampled = scenario.control_period > 0
    name, T = args.scenario, args.final_time
    kinds = ["shipped", "stubbed"]
    if sampled:
        if hasattr(scenario.controller, "weight_update"):
            kinds += ["per_period", "per_period_stubbed"]
        kinds += ["study", "study_stubbed"]
    kinds.append("reference")
    best: dict[str, dict] = {}
    for _ in range(args.repeats):
        for kind in kinds:
            row = _measure(kind, name, T)
            if kind not in best or row["cpu_s"] < best[kind]["cpu_s"]:
                best[kind] = row
        shipped = best["shipped"]
        extra = json.dumps([shipped["state_sizes"], T / max(shipped["steps"], 1)])
        row = _measure("integrator", name, T, extra)
        if "integrator" not in best or row["cpu_s"] < best["integrator"]["cpu_s"]:
            best["integrator"] = row
    shipped = best["shipped"]
    print(f"{name}, {T:g} s simulated, best of {args.repeats} (CPU time); continuous "
          f"states {shipped['state_sizes']}")
    print(f"{'':22s} {'steps':>7s} {'evals':>7s} {'µs/step':>8s} {'µs/eval':>8s} {'RTF':>7s}")
    labels = {"shipped": "shipped", "stubbed": "no Python work",
              "per_period": "per_period", "per_period_stubbed": "per_period, no Python",
              "study": "study mode", "study_stubbed": "study, no Python work",
              "reference": "C++ reference", "integrator": "C++ integrator only"}
    for kind, label in labels.items():
        if kind not in best:
            continue
        row = best[kind]
        per_step = 1e6 * row["cpu_s"] / row["steps"] if row["steps"] else float("nan")
        per_eval = 1e6 * row["cpu_s"] / row["evaluations"] if row["evaluations"] else float("nan")
        print(f"{label:22s} {row['steps']:7d} {row['evaluations']:7d} {per_step:8.1f} "
              f"{per_eval:8.1f} {T / row['cpu_s']:7.2f}")
    stub = best["stubbed"]
    per_eval = stub["cpu_s"] / stub["evaluations"]
    bound = T / (per_eval * shipped["evaluations"])
    print(f"bound on the shipped run's real-time factor with no Python work: {bound:.2f} "
          f"(its {shipped['evaluations']} evaluations at {1e6 * per_eval:.1f} µs each)")
    reference = best["reference"]["cpu_s"]
    ratios = [f"{labels[kind]} {reference / best[kind]['cpu_s']:.2f}"
              for kind in labels if kind in best and kind not in ("reference", "integrator")]
    print("real-time factor ÷ the C++ reference's: " + ", ".join(ratios))
    return 0


if __name__ == "__main__":
    sys.exit(main())
