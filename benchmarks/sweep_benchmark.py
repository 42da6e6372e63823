"""The sweep engine's parallel speed-up, its overhead per run, and the local
cluster's start time.

    .venv/bin/python benchmarks/sweep_benchmark.py [--final-time 20.0] [--out DIR]

One 8-run planar sweep (planar_saturation_uncompensated, 8 actuator limits,
``--final-time`` s each, no figures) is run three ways, each as its own
``drake-admittance`` process, timed from start to exit:

1. ``drake-admittance run`` once per run, one after the other (the baseline);
2. ``drake-admittance sweep --workers 1``;
3. ``drake-admittance sweep --workers 2``.

Every run's results directory travels back to the driver through Dask
(the workers write only into their own temporary directories). It prints
the speed-up (2) / (3), the engine's overhead per run ((2) − (1)) / 8 and
relative to (1), the bytes moved per run, and the time to start a 1- and a
2-worker local cluster and connect (``Executor.start``, the workers'
first import of Drake excluded: it happens with their first task).

The machine's speed drifts by tens of per cent within minutes here, so
the whole comparison is repeated ``--repeats`` times, alternating the
three ways, and the best of each is kept. It also prints the time each
way spends outside the simulations themselves (the process's total minus
the runs' own simulation wall time from their ``metrics.json``), which
drift affects far less. Not a test: the figures depend on the machine and
on what else runs on it.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

LIMITS = [0.5, 0.8, 1.1, 1.4, 1.65, 2.0, 2.5, 3.0]
SCENARIO = ("planar_saturation_comparison", "planar_saturation_uncompensated")


def spec_text(final_time: float) -> str:
    values = ", ".join(repr(x) for x in LIMITS)
    return (f"base: {{file: {SCENARIO[0]}, scenario: {SCENARIO[1]}, "
            f"overrides: {{final_time: {final_time}}}}}\n"
            "method: grid\n"
            "parameters:\n"
            f"  saturation.tau_max: {{values: [{values}]}}\n"
            "  saturation.tau_min: {formula: '-saturation.tau_max'}\n"
            "metrics: [tracking_error.rms]\n")


def timed(cmd: list[str]) -> float:
    start = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    if proc.returncode != 0:
        sys.exit(f"failed ({proc.returncode}): {' '.join(cmd)}\n{proc.stderr}")
    return elapsed


def simulation_time(directories) -> float:
    """The runs' own simulation wall time, summed (metrics.json run.wall_time)."""
    return sum(json.loads((d / "metrics.json").read_text())["run"]["wall_time"]
               for d in directories)


def bytes_moved(directories) -> float:
    """The mean bytes a run's results package carries through the engine:
    its files and its manifest."""
    sizes = [sum(p.stat().st_size for p in d.rglob("*") if p.is_file()) for d in directories]
    return sum(sizes) / len(sizes)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--final-time", type=float, default=20.0)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--out", type=Path, default=None,
                        help="work directory (default: a temporary one, removed)")
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error(f"--repeats: must be >= 1, got {args.repeats}")
    exe = str(Path(sys.executable).with_name("drake-admittance"))
    work = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="sweep_bench."))
    work.mkdir(parents=True, exist_ok=True)
    try:
        spec = work / "bench.yaml"
        spec.write_text(spec_text(args.final_time))
        best = {"run": (float("inf"), 0.0), "sweep1": (float("inf"), 0.0),
                "sweep2": (float("inf"), 0.0)}
        for repeat in range(args.repeats):
            t_run, dirs = 0.0, []
            for i, limit in enumerate(LIMITS):
                override = (f"{{final_time: {args.final_time}, saturation: "
                            f"{{tau_max: [{limit}], tau_min: [{-limit}]}}}}")
                out = work / f"run{repeat}_{i}"
                t_run += timed([exe, "run", SCENARIO[0], "--scenario-name", SCENARIO[1],
                                "--scenario-text", override, "--no-figures", "--out", str(out)])
                dirs.append(out)
            ways = {"run": (t_run, simulation_time(dirs))}
            for workers in (1, 2):
                out = work / f"sweep{workers}_{repeat}"
                total = timed([exe, "sweep", str(spec), "--workers", str(workers),
                               "--no-figures", "--out", str(out)])
                runs = sorted((out / "runs").iterdir())
                ways[f"sweep{workers}"] = (total, simulation_time(runs))
                moved = bytes_moved(runs)
            for way, (total, sim) in ways.items():
                if total < best[way][0]:
                    best[way] = (total, sim)
        (t_run, sim_run), (t1, sim1), (t2, _) = best["run"], best["sweep1"], best["sweep2"]
        from drake_admittance.studies.executor import Executor

        starts = {}
        for n in (1, 2):
            with Executor(n) as ex:
                starts[n] = ex.start_time
        n = len(LIMITS)
        print(f"8 planar runs of {args.final_time:g} s simulated each")
        print(f"drake-admittance run x{n}, one after the other: {t_run:7.2f} s")
        print(f"drake-admittance sweep --workers 1:          {t1:7.2f} s")
        print(f"drake-admittance sweep --workers 2:          {t2:7.2f} s")
        print(f"speed-up 1 -> 2 workers: {t1 / t2:.2f}x")
        print(f"engine overhead per run vs run: {(t1 - t_run) / n:+.2f} s "
              f"({100 * (t1 - t_run) / t_run:+.1f} %)")
        print(f"outside the simulations, per run: run {(t_run - sim_run) / n:.2f} s, "
              f"sweep --workers 1 {(t1 - sim1) / n:.2f} s; the simulations: "
              f"{sim_run:.2f} s and {sim1:.2f} s (best of {args.repeats})")
        print(f"bytes moved through the engine per run: {moved / 1e3:.0f} kB")
        print(f"local cluster start: {starts[1]:.2f} s (1 worker), {starts[2]:.2f} s (2 workers)")
    finally:
        if args.out is None:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
