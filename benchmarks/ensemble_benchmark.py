"""Throughput per core of ensembles (K members of one scenario in one
diagram, ``drake_admittance.ensemble``) against the benchmark's C++
reference, measured in the same run.

    python benchmarks/ensemble_benchmark.py --final-time 2 --sizes 1 4 16 64 --repeats 3
    python benchmarks/ensemble_benchmark.py --mode default --final-time 2 --sizes 1 4 16 64
    python benchmarks/ensemble_benchmark.py --scenario baxter_wall_admittance --final-time 6
    python benchmarks/ensemble_benchmark.py --accuracy 4 --mode default --final-time 2
    python benchmarks/ensemble_benchmark.py --profile 16 --final-time 1
    python benchmarks/ensemble_benchmark.py --advance 16 --final-time 0.3   # for callgrind
    python benchmarks/ensemble_benchmark.py --instructions --final-time 0.3 --sizes 1 16

``--mode study`` (the default) runs the scenario with ``preset: study``
(the discrete SAP plant at the control period, per-period weights, the
sample difference); ``--mode default`` runs it as shipped (the continuous
plant under its error-controlled integrator, continuous weights). A
scenario without a sampled loop (the planar arm's) gets ``control_period:
0.001`` in study mode.

Throughput is members × simulated seconds / CPU seconds of
``Simulator.AdvanceTo`` (build and initialization left out), and each row
gives it as a ratio to the real-time factor of the C++ 1 kHz
``InverseDynamicsController`` reference (``run_benchmarks._reference_run``
on the scenario as shipped, its continuous plant) and to the ensemble of
K = 1, with the integrator's steps. Every measurement is its own fresh
process; the rounds alternate reference, single run, K = 1, 4, 16, … and
each keeps its best of ``--repeats`` (the machine's speed drifts, see
benchmarks/README.md); the median over the rounds of each round's ratio
to the reference of the same round is given too. The ``single
run`` row is the diagram of ``runs.run.build`` in the same mode.

Member 0 is the scenario as shipped (in the mode); member k > 0 differs
in its numbers (gains, Θ, K_p, admittance, payload, q0, the external
torque's coefficients, the obstacle's position), drawn from a generator
seeded by k, so member k is the same in every ensemble.

``--accuracy K`` simulates K members as an ensemble, each alone, and each
alone at integrator accuracy 1e-7 (the tight reference), and prints each
member's largest error in q against the tight reference, in the ensemble
and alone. ``--profile K`` runs cProfile over ``AdvanceTo`` and prints
the calls per control period and the CPU time of the Python functions
that take the most. ``--advance K`` only builds and advances (the unit for
``valgrind --tool=callgrind --collect-atstart=no
--toggle-collect='*Simulator<double>::AdvanceTo*'``). ``--instructions``
runs the reference and each size under that callgrind command instead of
timing them, and gives the ratios in instructions, which do not drift
with the machine (valgrind must be installed; a few minutes per size).
"""

from __future__ import annotations

import argparse
import copy
import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
MODES = ("study", "default")


def base_scenario(name: str, mode: str):
    """The scenario as shipped (``default``) or in study mode."""
    from drake_admittance.config.scenario_file import load_scenario, shipped_scenario_file

    path = shipped_scenario_file(name)
    if mode == "default":
        return load_scenario(path, name)[1]
    _, shipped = load_scenario(path, name)
    period = "" if shipped.control_period > 0 else "control_period: 0.001, "
    return load_scenario(path, name, "{%spreset: study}" % period)[1]


def _vary(m, rng) -> None:
    """Member k's numbers: gains, Θ, K_p, admittance, payload, q0, the
    external torque and the obstacle's position."""

    def scaled(values, spread):
        return [float(v * (1.0 + spread * rng.uniform(-1.0, 1.0))) for v in values]

    c = m.controller
    c.K_v, c.K_s = scaled(c.K_v, 0.2), scaled(c.K_s, 0.2)
    for net in (c.D, c.C, c.G):
        net.theta = scaled(net.theta, 0.5)
    m.observer.K_p = scaled(m.observer.K_p, 0.25)
    if m.admittance is not None:
        m.admittance.K_d = scaled(m.admittance.K_d, 0.25)
        m.admittance.C_d = scaled(m.admittance.C_d, 0.25)
    if m.plant.robot == "baxter":
        m.plant.payload_mass = float(rng.uniform(0.0, 0.5))
    q0 = list(m.q0)
    q0[0] += float(rng.uniform(-0.02, 0.02))
    m.q0 = q0
    if m.external_torque is not None:
        m.external_torque.a = scaled(m.external_torque.a, 0.3)
        m.external_torque.b = scaled(m.external_torque.b, 0.3)
    if m.plant.obstacle is not None:
        m.plant.obstacle.position = [float(p + rng.uniform(-0.003, 0.003))
                                     for p in m.plant.obstacle.position]


def members(name: str, K: int, mode: str = "study") -> list:
    """K members of the scenario in ``mode``: member 0 as shipped, member
    k with its numbers drawn from a generator seeded by k."""
    base = base_scenario(name, mode)
    out = [base]
    for k in range(1, K):
        m = copy.deepcopy(base)
        _vary(m, np.random.default_rng(k))
        out.append(m)
    return out


def _advance(diagram, initialize, final_time: float, simulator_config) -> tuple[float, int]:
    """CPU seconds of AdvanceTo(final_time) of a fresh simulator set up by
    ``simulator_config``, and the integrator's steps."""
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

    simulator = Simulator(diagram)
    ApplySimulatorConfig(simulator_config, simulator)
    initialize(simulator.get_mutable_context())
    simulator.Initialize()
    start = time.process_time()
    simulator.AdvanceTo(final_time)
    return time.process_time() - start, simulator.get_integrator().get_num_steps_taken()


def measure(kind: str, name: str, K: int, final_time: float, mode: str) -> dict:
    """One measurement in this process: ``reference``, ``single`` or
    ``ensemble`` (of K members)."""
    if kind == "reference":
        sys.path.insert(0, str(HERE))
        from run_benchmarks import _reference_run

        scenario = base_scenario(name, "default")
        scenario.final_time = final_time
        cpu = _reference_run(scenario, clock=time.process_time)["wall_time_s"]
        return {"cpu_s": cpu, "members": 1, "steps": None}
    if kind == "single":
        from drake_admittance.runs.run import build

        scenario = base_scenario(name, mode)
        handles = build(scenario)
        cpu, steps = _advance(handles.diagram, handles.initialize, final_time,
                              scenario.simulator)
        return {"cpu_s": cpu, "members": 1, "steps": steps}
    from drake_admittance.ensemble.diagram import build_ensemble

    scenarios = members(name, K, mode)
    handles = build_ensemble(scenarios)
    cpu, steps = _advance(handles.diagram, handles.initialize, final_time,
                          scenarios[0].simulator)
    return {"cpu_s": cpu, "members": K, "steps": steps}


def _one_command(kind: str, name: str, K: int, final_time: float, mode: str) -> list[str]:
    """This script measuring one row (``--one``) in a fresh process."""
    return [sys.executable, __file__, "--one", kind, "--scenario", name, "--final-time",
            repr(final_time), "--sizes", str(K), "--mode", mode]


def _in_fresh_process(kind: str, name: str, K: int, final_time: float, mode: str) -> dict:
    out = subprocess.run(_one_command(kind, name, K, final_time, mode),
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def run_table(name: str, sizes: list[int], final_time: float, repeats: int,
              mode: str = "study") -> dict:
    """Best CPU time of each row over ``repeats`` alternated rounds."""
    rows = [("reference", 1), ("single", 1)] + [("ensemble", K) for K in sizes]
    best: dict[tuple, float] = {}
    steps: dict[tuple, int | None] = {}
    times: dict[tuple, list[float]] = {row: [] for row in rows}
    for round_ in range(repeats):
        for kind, K in rows:
            one = _in_fresh_process(kind, name, K, final_time, mode)
            best[(kind, K)] = min(best.get((kind, K), np.inf), one["cpu_s"])
            times[(kind, K)].append(one["cpu_s"])
            steps[(kind, K)] = one["steps"]
            print(f"round {round_ + 1}: {kind} K={K}: {one['cpu_s']:.3f} s CPU", file=sys.stderr,
                  flush=True)
    reference_rtf = final_time / best[("reference", 1)]
    table = []
    for kind, K in rows:
        throughput = K * final_time / best[(kind, K)]
        # Each round's ratio to the reference of the same round, whose
        # drift is closest: their median.
        rounds = [K * t_ref / t
                  for t_ref, t in zip(times[("reference", 1)], times[(kind, K)], strict=True)]
        table.append({"row": kind, "K": K, "cpu_s": best[(kind, K)], "steps": steps[(kind, K)],
                      "throughput": throughput, "ratio_to_reference": throughput / reference_rtf,
                      "median_round_ratio": float(np.median(rounds))})
    k1 = next(r["throughput"] for r in table if r["row"] == "ensemble" and r["K"] == 1) \
        if 1 in sizes else None
    for r in table:
        r["ratio_to_K1"] = r["throughput"] / k1 if k1 else None
    return {"scenario": name, "mode": mode, "final_time": final_time, "repeats": repeats,
            "reference_rtf": reference_rtf, "rows": table}


def print_table(result: dict) -> None:
    print(f"{result['scenario']} in {result['mode']} mode, {result['final_time']:g} s "
          f"simulated, CPU time, best of {result['repeats']}; C++ reference RTF "
          f"{result['reference_rtf']:.2f}")
    print("| row | K | CPU [s] | steps | member-s per CPU-s | ÷ C++ reference | "
          "÷ C++ reference, median of rounds | ÷ ensemble K = 1 |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in result["rows"]:
        label = {"reference": "C++ reference", "single": f"single run ({result['mode']} mode)",
                 "ensemble": "ensemble"}[r["row"]]
        k1 = f"{r['ratio_to_K1']:.2f}" if r["ratio_to_K1"] is not None else "–"
        steps = "–" if r["steps"] is None else str(r["steps"])
        print(f"| {label} | {r['K']} | {r['cpu_s']:.3f} | {steps} | {r['throughput']:.2f} | "
              f"{r['ratio_to_reference']:.2f} | {r['median_round_ratio']:.2f} | {k1} |")


_COLLECT = ("--tool=callgrind", "--collect-atstart=no",
            "--toggle-collect=*Simulator<double>::AdvanceTo*")


def _instructions_in_fresh_process(valgrind: str, kind: str, name: str, K: int,
                                   final_time: float, mode: str) -> int:
    """Instructions inside Simulator::AdvanceTo of one measurement, counted
    by callgrind (the "Collected" line)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run(
            [valgrind, *_COLLECT, f"--callgrind-out-file={tmp}/callgrind.out",
             *_one_command(kind, name, K, final_time, mode)],
            check=True, capture_output=True, text=True)
    counted = re.findall(r"Collected\s*:\s*(\d+)", out.stderr)
    if not counted:
        raise RuntimeError(f"valgrind printed no instruction count for {kind} K={K}")
    return int(counted[-1])


def instruction_table(valgrind: str, name: str, sizes: list[int], final_time: float,
                      mode: str) -> dict:
    """Instructions of the C++ reference and of each ensemble size: the
    deterministic form of run_table's ratios."""
    rows = [("reference", 1)] + [("ensemble", K) for K in sizes]
    table = []
    for kind, K in rows:
        count = _instructions_in_fresh_process(valgrind, kind, name, K, final_time, mode)
        print(f"{kind} K={K}: {count:,} instructions", file=sys.stderr, flush=True)
        table.append({"row": kind, "K": K, "instructions": count, "per_member": count / K})
    reference = table[0]["instructions"]
    for r in table:
        r["ratio_to_reference"] = reference / r["per_member"]
    return {"scenario": name, "mode": mode, "final_time": final_time, "rows": table}


def print_instruction_table(result: dict) -> None:
    print(f"{result['scenario']} in {result['mode']} mode, {result['final_time']:g} s "
          f"simulated, instructions inside AdvanceTo (callgrind)")
    print("| row | K | instructions | per member | reference ÷ per member |")
    print("| --- | --- | --- | --- | --- |")
    for r in result["rows"]:
        label = "C++ reference" if r["row"] == "reference" else "ensemble"
        print(f"| {label} | {r['K']} | {r['instructions']:,} | {r['per_member']:,.0f} | "
              f"{r['ratio_to_reference']:.2f} |")


def _q_logs(handles, context, k: int | None = None) -> np.ndarray:
    x = handles.loggers["x"].FindLog(context).data().T
    if k is None:
        return x[:, :handles.n]
    return handles.member_state(x, k)[:, :handles.n]


def accuracy(name: str, K: int, final_time: float, mode: str) -> None:
    """Each member's largest |q − q_tight| [rad] in the ensemble and alone,
    against its run alone at integrator accuracy 1e-7."""
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

    from drake_admittance.ensemble.diagram import build_ensemble
    from drake_admittance.runs.run import build

    def run(handles, config):
        simulator = Simulator(handles.diagram)
        ApplySimulatorConfig(config, simulator)
        handles.initialize(simulator.get_mutable_context())
        simulator.Initialize()
        simulator.AdvanceTo(final_time)
        return simulator.get_context()

    scenarios = members(name, K, mode)
    ensemble = build_ensemble(scenarios)
    context = run(ensemble, scenarios[0].simulator)
    print(f"{name}, {mode} mode, K = {K}, {final_time:g} s: max |q − q_tight| [rad]")
    print("| member | in the ensemble | alone |")
    print("| --- | --- | --- |")
    for k, scenario in enumerate(scenarios):
        alone = build(copy.deepcopy(scenario))
        q_alone = _q_logs(alone, run(alone, scenario.simulator))
        tight_config = copy.deepcopy(scenario.simulator)
        tight_config.accuracy = 1e-7
        tight = build(copy.deepcopy(scenario))
        q_tight = _q_logs(tight, run(tight, tight_config))
        q_member = _q_logs(ensemble, context, k)
        print(f"| {k} | {np.abs(q_member - q_tight).max():.2e} | "
              f"{np.abs(q_alone - q_tight).max():.2e} |")


def profile(name: str, K: int, final_time: float, mode: str = "study", top: int = 25) -> None:
    """cProfile over AdvanceTo of a K-member ensemble: calls per control
    period and CPU time of the heaviest Python functions."""
    import cProfile
    import pstats

    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

    from drake_admittance.ensemble.diagram import build_ensemble

    scenarios = members(name, K, mode)
    handles = build_ensemble(scenarios)
    simulator = Simulator(handles.diagram)
    ApplySimulatorConfig(scenarios[0].simulator, simulator)
    handles.initialize(simulator.get_mutable_context())
    simulator.Initialize()
    profiler = cProfile.Profile(time.process_time)
    start = time.process_time()
    profiler.enable()
    simulator.AdvanceTo(final_time)
    profiler.disable()
    total = time.process_time() - start
    periods = final_time / handles.members[0].control_period
    stats = pstats.Stats(profiler)
    print(f"K = {K}, {final_time:g} s ({periods:.0f} periods), {total:.3f} s CPU under "
          f"cProfile, {1e6 * total / periods:.0f} µs per period")
    print("| function | calls per period | own CPU [µs per period] | cumulative [µs per period] |")
    print("| --- | --- | --- | --- |")
    entries = sorted(stats.stats.items(), key=lambda kv: kv[1][2], reverse=True)[:top]
    for (path, line, func), (_, calls, tottime, cumtime, _) in entries:
        where = f"{Path(path).name}:{line}({func})" if line else func
        print(f"| `{where}` | {calls / periods:.2f} | {1e6 * tottime / periods:.1f} | "
              f"{1e6 * cumtime / periods:.1f} |")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="baxter_admittance")
    parser.add_argument("--mode", choices=MODES, default="study")
    parser.add_argument("--accuracy", type=int, metavar="K")
    parser.add_argument("--final-time", type=float, default=2.0)
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 4, 16])
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--out", help="write the table as JSON here")
    parser.add_argument("--profile", type=int, metavar="K")
    parser.add_argument("--advance", type=int, metavar="K")
    parser.add_argument("--instructions", action="store_true",
                        help="count instructions with callgrind instead of timing")
    parser.add_argument("--one", choices=("reference", "single", "ensemble"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one:
        print(json.dumps(measure(args.one, args.scenario, args.sizes[0], args.final_time,
                                 args.mode)))
        return 0
    if args.accuracy:
        accuracy(args.scenario, args.accuracy, args.final_time, args.mode)
        return 0
    if args.profile:
        profile(args.scenario, args.profile, args.final_time, args.mode)
        return 0
    if args.advance:
        cpu = measure("ensemble", args.scenario, args.advance, args.final_time,
                      args.mode)["cpu_s"]
        print(f"K = {args.advance}: t = {args.final_time:g} s in {cpu:.3f} s CPU")
        return 0
    if args.instructions:
        valgrind = shutil.which("valgrind")
        if valgrind is None:
            parser.error("--instructions: needs valgrind on the PATH "
                         "(Debian: apt-get install valgrind)")
        result = instruction_table(valgrind, args.scenario, args.sizes, args.final_time,
                                   args.mode)
        print_instruction_table(result)
    else:
        result = run_table(args.scenario, args.sizes, args.final_time, args.repeats,
                           args.mode)
        print_table(result)
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
