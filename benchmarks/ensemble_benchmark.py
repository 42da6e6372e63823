"""Throughput per core of ensembles (K members of one study-mode scenario
in one diagram, drake_admittance.ensemble) against the benchmark's C++
reference, measured in the same run.

    python benchmarks/ensemble_benchmark.py --final-time 2 --sizes 1 4 16 64 --repeats 3
    python benchmarks/ensemble_benchmark.py --profile 16 --final-time 1
    python benchmarks/ensemble_benchmark.py --advance 16 --final-time 0.3   # for callgrind

Throughput is members × simulated seconds / CPU seconds of
``Simulator.AdvanceTo`` (build and initialization left out), and each row
gives it as a ratio to the real-time factor of the C++ 1 kHz
``InverseDynamicsController`` reference (``run_benchmarks._reference_run``
on the scenario as shipped, its continuous plant) and to the ensemble of
K = 1. Every measurement is its own fresh process; the rounds alternate
reference, single run, K = 1, 4, 16, … and each keeps its best of
``--repeats`` (the machine's speed drifts, see benchmarks/README.md).
The ``single run`` row is the shipped study-mode diagram
(``experiment.run.build`` with ``preset: study``).

Member 0 is the scenario in study mode as shipped; member k > 0 differs
in its numbers (gains, Θ, K_p, admittance, payload, q0, the external
torque's coefficients), drawn from a generator seeded by k, so member k is
the same in every ensemble. ``--profile K`` runs cProfile over
``AdvanceTo`` and prints the calls per control period and the CPU time of
the Python functions that take the most. ``--advance K`` only builds and
advances (the unit for ``valgrind --tool=callgrind --collect-atstart=no
--toggle-collect='*Simulator<double>::AdvanceTo*'``).
"""

from __future__ import annotations

import argparse
import copy
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def _study_scenario(name: str):
    from drake_admittance.config.scenario_file import load_scenario, shipped_scenario_file

    _, scenario = load_scenario(shipped_scenario_file(name), name, "{preset: study}")
    return scenario


def members(name: str, K: int) -> list:
    """K study-mode members of the scenario: member 0 as shipped, member k
    with its numbers drawn from a generator seeded by k."""
    base = _study_scenario(name)
    out = [base]
    for k in range(1, K):
        rng = np.random.default_rng(k)
        m = copy.deepcopy(base)

        def scaled(values, spread, rng=rng):
            return [float(v * (1.0 + spread * rng.uniform(-1.0, 1.0))) for v in values]

        c = m.controller
        c.K_v, c.K_s = scaled(c.K_v, 0.2), scaled(c.K_s, 0.2)
        for net in (c.D, c.C, c.G):
            net.theta = scaled(net.theta, 0.5)
        m.observer.K_p = scaled(m.observer.K_p, 0.25)
        m.admittance.K_d = scaled(m.admittance.K_d, 0.25)
        m.admittance.C_d = scaled(m.admittance.C_d, 0.25)
        m.plant.payload_mass = float(rng.uniform(0.0, 0.5))
        q0 = list(m.q0)
        q0[0] += float(rng.uniform(-0.02, 0.02))
        m.q0 = q0
        if m.external_torque is not None:
            m.external_torque.a = scaled(m.external_torque.a, 0.3)
            m.external_torque.b = scaled(m.external_torque.b, 0.3)
        out.append(m)
    return out


def _advance(diagram, initialize, final_time: float) -> float:
    """CPU seconds of AdvanceTo(final_time) of a fresh simulator."""
    from pydrake.systems.analysis import Simulator

    simulator = Simulator(diagram)
    initialize(simulator.get_mutable_context())
    simulator.Initialize()
    start = time.process_time()
    simulator.AdvanceTo(final_time)
    return time.process_time() - start


def measure(kind: str, name: str, K: int, final_time: float) -> dict:
    """One measurement in this process: ``reference``, ``single`` or
    ``ensemble`` (of K members)."""
    if kind == "reference":
        sys.path.insert(0, str(HERE))
        from run_benchmarks import _reference_run

        from drake_admittance.config.scenario_file import load_scenario, shipped_scenario_file

        _, scenario = load_scenario(shipped_scenario_file(name), name)
        scenario.final_time = final_time
        cpu = _reference_run(scenario, clock=time.process_time)["wall_time_s"]
        return {"cpu_s": cpu, "members": 1}
    if kind == "single":
        from drake_admittance.runs.run import build

        handles = build(_study_scenario(name))
        return {"cpu_s": _advance(handles.diagram, handles.initialize, final_time),
                "members": 1}
    from drake_admittance.ensemble.diagram import build_ensemble

    handles = build_ensemble(members(name, K))
    return {"cpu_s": _advance(handles.diagram, handles.initialize, final_time), "members": K}


def _in_fresh_process(kind: str, name: str, K: int, final_time: float) -> dict:
    out = subprocess.run(
        [sys.executable, __file__, "--one", kind, "--scenario", name, "--final-time",
         repr(final_time), "--sizes", str(K)],
        check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def run_table(name: str, sizes: list[int], final_time: float, repeats: int) -> dict:
    """Best CPU time of each row over ``repeats`` alternated rounds."""
    rows = [("reference", 1), ("single", 1)] + [("ensemble", K) for K in sizes]
    best: dict[tuple, float] = {}
    for round_ in range(repeats):
        for kind, K in rows:
            cpu = _in_fresh_process(kind, name, K, final_time)["cpu_s"]
            best[(kind, K)] = min(best.get((kind, K), np.inf), cpu)
            print(f"round {round_ + 1}: {kind} K={K}: {cpu:.3f} s CPU", file=sys.stderr,
                  flush=True)
    reference_rtf = final_time / best[("reference", 1)]
    table = []
    for kind, K in rows:
        throughput = K * final_time / best[(kind, K)]
        table.append({"row": kind, "K": K, "cpu_s": best[(kind, K)],
                      "throughput": throughput, "ratio_to_reference": throughput / reference_rtf})
    k1 = next(r["throughput"] for r in table if r["row"] == "ensemble" and r["K"] == 1) \
        if 1 in sizes else None
    for r in table:
        r["ratio_to_K1"] = r["throughput"] / k1 if k1 else None
    return {"scenario": name, "final_time": final_time, "repeats": repeats,
            "reference_rtf": reference_rtf, "rows": table}


def print_table(result: dict) -> None:
    print(f"{result['scenario']} in study mode, {result['final_time']:g} s simulated, CPU time, "
          f"best of {result['repeats']}; C++ reference RTF {result['reference_rtf']:.2f}")
    print("| row | K | CPU [s] | member-s per CPU-s | ÷ C++ reference | ÷ ensemble K = 1 |")
    print("| --- | --- | --- | --- | --- | --- |")
    for r in result["rows"]:
        label = {"reference": "C++ reference", "single": "single run (shipped study mode)",
                 "ensemble": "ensemble"}[r["row"]]
        k1 = f"{r['ratio_to_K1']:.2f}" if r["ratio_to_K1"] is not None else "–"
        print(f"| {label} | {r['K']} | {r['cpu_s']:.3f} | {r['throughput']:.2f} | "
              f"{r['ratio_to_reference']:.2f} | {k1} |")


def profile(name: str, K: int, final_time: float, top: int = 25) -> None:
    """cProfile over AdvanceTo of a K-member ensemble: calls per control
    period and CPU time of the heaviest Python functions."""
    import cProfile
    import pstats

    from pydrake.systems.analysis import Simulator

    from drake_admittance.ensemble.diagram import build_ensemble

    handles = build_ensemble(members(name, K))
    simulator = Simulator(handles.diagram)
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
    parser.add_argument("--final-time", type=float, default=2.0)
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 4, 16])
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--out", help="write the table as JSON here")
    parser.add_argument("--profile", type=int, metavar="K")
    parser.add_argument("--advance", type=int, metavar="K")
    parser.add_argument("--one", choices=("reference", "single", "ensemble"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one:
        print(json.dumps(measure(args.one, args.scenario, args.sizes[0], args.final_time)))
        return 0
    if args.profile:
        profile(args.scenario, args.profile, args.final_time)
        return 0
    if args.advance:
        cpu = measure("ensemble", args.scenario, args.advance, args.final_time)["cpu_s"]
        print(f"K = {args.advance}: t = {args.final_time:g} s in {cpu:.3f} s CPU")
        return 0
    result = run_table(args.scenario, args.sizes, args.final_time, args.repeats)
    print_table(result)
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
