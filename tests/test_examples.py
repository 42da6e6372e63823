"""The examples run as a user runs them."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_swap_observer_example(tmp_path):
    out = tmp_path / "swap.png"
    result = subprocess.run(
        [sys.executable, str(EXAMPLES / "swap_observer.py"), "--out", str(out),
         "--final-time", "6"],
        capture_output=True, text=True, timeout=300, check=True,
    )
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    errors = [float(x) for x in re.findall(r"RMS observer error ([0-9.]+)", result.stdout)]
    # Both observers follow the 1 N·m pulse: RMS error well below the pulse.
    assert len(errors) == 2
    assert all(0.0 < e < 0.25 for e in errors), errors


def test_benchmark_script_reports_both_diagrams_and_the_accuracy(tmp_path):
    """The benchmark's own plumbing, on 0.2 s horizons (its figures are only
    meaningful at full length: benchmarks/README.md)."""

    script = Path(__file__).resolve().parents[1] / "benchmarks" / "run_benchmarks.py"
    out = tmp_path / "bench.json"
    subprocess.run(
        [sys.executable, str(script), "--only", "planar_no_saturation", "--only",
         "baxter_nn_tracking", "--final-time", "0.2", "--accuracy-check", "--out", str(out)],
        capture_output=True, text=True, timeout=300, check=True,
    )
    report = json.loads(out.read_text())
    assert sorted(r["scenario"] for r in report["rows"]) == [
        "baxter_nn_tracking", "planar_no_saturation"]
    for row in report["rows"]:
        for part in ("diagram", "cpp_reference"):
            figures = row[part]
            assert figures["wall_time_s"] > 0 and figures["real_time_factor"] > 0
            assert figures["steps_per_sim_s"] > 0 and figures["us_per_derivative"] > 0
        assert row["derivative_cost_ratio"] > 0
        # Tighter accuracy moves nothing by more than the 1e-3 rad.
        assert 0 <= row["max_q_deviation_rad"] < 1e-3
    # A sampled Baxter run takes one step per control period.
    baxter = next(r for r in report["rows"] if r["scenario"] == "baxter_nn_tracking")
    assert abs(baxter["diagram"]["steps_per_sim_s"] - 1000) < 50


def test_benchmark_script_without_references(tmp_path):

    script = Path(__file__).resolve().parents[1] / "benchmarks" / "run_benchmarks.py"
    out = tmp_path / "bench.json"
    result = subprocess.run(
        [sys.executable, str(script), "--only", "planar_no_saturation", "--final-time", "0.2",
         "--no-reference", "--repeats", "2", "--out", str(out)],
        capture_output=True, text=True, timeout=300, check=True,
    )
    row, = json.loads(out.read_text())["rows"]
    assert row["cpp_reference"] is None and row["derivative_cost_ratio"] is None
    assert row["diagram"]["steps_per_sim_s"] > 0
    # Two runs, of which the row keeps the faster.
    assert row["repeats"] == 2
    assert row["modes_wall_time_sum_s"] >= 2 * row["diagram"]["wall_time_s"]
    assert "no C++ references" in result.stdout


def test_advance_script_runs_a_shipped_scenario():
    script = Path(__file__).resolve().parents[1] / "benchmarks" / "advance.py"
    result = subprocess.run([sys.executable, str(script), "planar_no_saturation", "0.05"],
                            capture_output=True, text=True, timeout=120, check=True)
    assert "planar_no_saturation: t = 0.05 s" in result.stdout
    bad = subprocess.run([sys.executable, str(script), "no_such_scenario", "0.05"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "no shipped scenario named 'no_such_scenario'" in bad.stderr
    # With the Python work emptied the controller's torque is held at zero,
    # so the error-controlled steps differ from the shipped run's: the flag
    # took effect.
    def steps(*extra):
        out = subprocess.run(
            [sys.executable, str(script), "baxter_nn_tracking", "0.02", *extra],
            capture_output=True, text=True, timeout=120, check=True).stdout
        assert "baxter_nn_tracking: t = 0.02 s" in out
        return int(out.split(" steps")[0].rsplit(" ", 1)[1])

    assert steps("--no-python-work") != steps()
    both = subprocess.run(
        [sys.executable, str(script), "baxter_nn_tracking", "0.02", "--no-python-work",
         "--reference"], capture_output=True, text=True, timeout=120)
    assert both.returncode == 2 and "the C++ reference has no Python work" in both.stderr


def test_floor_script_stubs_the_python_work_and_keeps_the_steps():
    script = Path(__file__).resolve().parents[1] / "benchmarks" / "floor.py"

    def one(kind):
        out = subprocess.run(
            [sys.executable, str(script), "--one", kind, "baxter_nn_tracking", "0.05", ""],
            capture_output=True, text=True, timeout=120, check=True).stdout
        return json.loads(out.strip().splitlines()[-1])

    shipped, stubbed = one("shipped"), one("stubbed")
    # Sampled at 1 kHz: about one RK3 step per period either way (a few more
    # while the first steps grow), so the stubbed diagram's cost per step
    # compares with the shipped one's.
    assert shipped["state_sizes"] == stubbed["state_sizes"] == [14, 735]
    assert 50 <= stubbed["steps"] <= shipped["steps"] <= 60
    # Three evaluations per RK3 step, and at most two rejected steps (the
    # held command of the stubbed controller moves the arm differently).
    assert 3 * stubbed["steps"] <= stubbed["evaluations"] <= 3 * (stubbed["steps"] + 2)
    # The per_period rows: the weights leave the continuous state, the
    # continuous plant still steps about once per period.
    for row in (one("per_period"), one("per_period_stubbed")):
        assert row["state_sizes"] == [14]
        assert 50 <= row["steps"] <= 60
    result = subprocess.run(
        [sys.executable, str(script), "planar_no_saturation", "--final-time", "0.05",
         "--repeats", "1"], capture_output=True, text=True, timeout=300, check=True)
    for label in ("shipped", "no Python work", "C++ reference", "C++ integrator only",
                  "bound on the shipped run's real-time factor",
                  "real-time factor ÷ the C++ reference's: shipped"):
        assert label in result.stdout
    bad = subprocess.run([sys.executable, str(script), "no_such_scenario"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode != 0 and "no shipped scenario named 'no_such_scenario'" in bad.stderr


def test_callbacks_script_times_each_python_callback_of_a_sampled_period():
    script = Path(__file__).resolve().parents[1] / "benchmarks" / "callbacks.py"
    result = subprocess.run(
        [sys.executable, str(script), "baxter_admittance", "--scenario-text", "{preset: study}",
         "--at", "0.01", "--number", "3", "--repeats", "1"],
        capture_output=True, text=True, timeout=300, check=True)
    times = {}
    for line in result.stdout.splitlines()[1:]:
        label, value, unit = line.rsplit(maxsplit=2)
        assert unit == "µs"
        times[label] = float(value)
    assert set(times) == {"controller law", "controller sample", "observer sample",
                          "observer model terms", "external torque",
                          "one port evaluation (unit)", "one 7-entry numpy product (unit)"}
    assert all(t > 0 for t in times.values()), times
    # The model terms are part of the observer's sample.
    assert times["observer model terms"] < times["observer sample"]
    # --only keeps the named rows.
    only = subprocess.run(
        [sys.executable, str(script), "baxter_admittance", "--scenario-text", "{preset: study}",
         "--at", "0.01", "--number", "3", "--repeats", "1", "--only", "observer sample",
         "--only", "controller law"],
        capture_output=True, text=True, timeout=300, check=True)
    assert [line.rsplit(maxsplit=2)[0] for line in only.stdout.splitlines()[1:]] == [
        "controller law", "observer sample"]


def _table_rows(text: str) -> list[list[str]]:
    """The cells of a printed markdown table's body rows (after the | --- | line)."""
    lines = text.splitlines()
    body = lines[next(i for i, line in enumerate(lines) if line.startswith("| ---")) + 1:]
    return [[cell.strip() for cell in line.split("|")[1:-1]] for line in body]


def test_state_arithmetic_prints_a_row_per_width():
    """benchmarks/state_arithmetic.py at a small size: one row per width
    and the nested case, each a positive time per state per step."""
    script = Path(__file__).resolve().parents[1] / "benchmarks" / "state_arithmetic.py"
    result = subprocess.run(
        [sys.executable, str(script), "--states", "50", "--widths", "2", "6", "--repeats", "1"],
        capture_output=True, text=True, timeout=120, check=True)
    rows = _table_rows(result.stdout)
    assert [row[0] for row in rows] == ["2", "6", "3 (4 pass-throughs nested)"]
    assert all(float(row[1]) > 0 for row in rows)
    assert float(rows[0][2]) == 1.0


def test_ensemble_benchmark_table_has_both_ratios():
    """The timed table at a tiny horizon: every row, each with the best
    ratio and the median of the rounds' ratios (the reference's both 1)."""
    script = Path(__file__).resolve().parents[1] / "benchmarks" / "ensemble_benchmark.py"
    result = subprocess.run([sys.executable, str(script), "--final-time", "0.01", "--sizes",
                             "1", "2", "--repeats", "2"],
                            capture_output=True, text=True, timeout=300, check=True)
    assert "÷ C++ reference, median of rounds" in result.stdout.splitlines()[1]
    rows = _table_rows(result.stdout)
    assert [(row[0], row[1]) for row in rows] == [
        ("C++ reference", "1"), ("single run (study mode)", "1"), ("ensemble", "1"),
        ("ensemble", "2")]
    assert rows[0][5] == rows[0][6] == "1.00"
    assert all(float(row[5]) > 0 and float(row[6]) > 0 for row in rows)


def test_ensemble_benchmark_counts_instructions_with_callgrind(tmp_path):
    """``--instructions`` runs the reference and each size under valgrind and
    divides the counts: here a stand-in valgrind that prints callgrind's
    "Collected" line (200 for the reference, 100 K + 50 for K members)."""
    script = Path(__file__).resolve().parents[1] / "benchmarks" / "ensemble_benchmark.py"
    fake = tmp_path / "bin" / "valgrind"
    fake.parent.mkdir()
    fake.write_text('#!/bin/sh\ncase "$*" in *"--one reference"*) n=200 ;;\n'
                    '*"--sizes 4"*) n=450 ;; *) n=150 ;; esac\n'
                    'echo "==1== Collected : $n" >&2\n')
    fake.chmod(0o755)
    env = {**os.environ, "PATH": f"{fake.parent}:{os.environ.get('PATH', '')}"}
    result = subprocess.run([sys.executable, str(script), "--instructions", "--sizes", "1", "4",
                             "--final-time", "0.01"],
                            capture_output=True, text=True, timeout=120, env=env, check=True)
    assert _table_rows(result.stdout) == [
        ["C++ reference", "1", "200", "200", "1.00"],
        ["ensemble", "1", "150", "150", "1.33"],
        ["ensemble", "4", "450", "112", "1.78"],
    ]
    missing = subprocess.run([sys.executable, str(script), "--instructions"],
                             capture_output=True, text=True, timeout=120,
                             env={**os.environ, "PATH": str(tmp_path)})
    assert missing.returncode == 2
    assert "--instructions: needs valgrind" in missing.stderr.strip().splitlines()[-1]


def test_benchmark_scripts_refuse_bad_arguments_in_one_line():
    benchmarks = Path(__file__).resolve().parents[1] / "benchmarks"
    cases = [
        (["advance.py", "planar_no_saturation", "-1"], "final_time: must be a finite time > 0"),
        (["floor.py", "planar_no_saturation", "--repeats", "0"], "--repeats: must be at least 1"),
        (["floor.py", "planar_no_saturation", "--final-time", "nan"],
         "--final-time: must be a finite time > 0"),
        (["run_benchmarks.py", "--jobs", "0"], "--jobs: must be at least 1"),
        (["run_benchmarks.py", "--repeats", "0"], "--repeats: must be at least 1"),
        (["callbacks.py", "planar_no_saturation"], "not a sampled scenario"),
        (["callbacks.py", "baxter_admittance", "--at", "99"],
         "--at: must be at most the scenario's final_time"),
        (["callbacks.py", "baxter_admittance", "--at", "0.01", "--only", "nope"],
         "--only: no row 'nope' for this scenario"),
        (["run_benchmarks.py", "--only", "nope"], "--only: no shipped scenario named 'nope'"),
        (["state_arithmetic.py", "--widths", "1", "4"], "--widths: must be at least 2"),
    ]
    for args, message in cases:
        result = subprocess.run([sys.executable, str(benchmarks / args[0]), *args[1:]],
                                capture_output=True, text=True, timeout=120)
        assert result.returncode == 2, (args, result.stderr)
        assert message in result.stderr.strip().splitlines()[-1], (args, result.stderr)
        assert "Traceback" not in result.stderr


def test_the_readme_script_example_runs(tmp_path, monkeypatch):
    """The README's 'Using it from a script' block, with short horizons and a
    results directory made for it, runs as printed and logs the signals its
    comment names."""

    from drake_admittance import load_scenario, run_scenario

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    code = re.search(r"```python\n(from drake_admittance import \(.*?)```", readme, re.S).group(1)
    code = code.replace("final_time=2.0", "final_time=0.05")
    code = code.replace("final_time=scenario.final_time", "final_time=0.05")
    assert code.count("final_time=0.05") == 2, "the README example's horizons changed"
    monkeypatch.chdir(tmp_path)
    _, scenario = load_scenario("baxter_admittance", override="{final_time: 0.1, transient: 0.0}")
    assert run_scenario(scenario, "results/baxter_admittance", name="baxter_admittance",
                        figures=False, warn=lambda message: None).ok
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)
    for key in ("t", "q", "v", "q_d", "q_r", "tau_cmd"):
        assert key in namespace["log"]
    assert namespace["r"].ok
    ensemble = namespace["run"]
    assert not ensemble.error and not any(namespace["failed"]) and len(ensemble.logs) == 3
    assert all(log.signals["q"].shape == (len(log.signals["t"]), 7) for log in ensemble.logs)
