"""Digest of every shipped scenario's logs on a short horizon: a fingerprint
that shows a change of code left every number unchanged.

    python benchmarks/log_digest.py --final-time 1.0 > digests.json
    python benchmarks/log_digest.py --final-time 1.0 --check digests.json

Each scenario of every shipped file is simulated for ``--final-time`` seconds
(``transient`` clipped to it) and its logged signals are hashed array by
array (SHA-256 of the raw bytes, dtype and shape included). ``--check``
compares against an earlier output and exits 1 on any difference.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
import tempfile


def digest(signals: dict) -> dict[str, str]:
    out = {}
    for key in sorted(signals):
        array = signals[key]
        h = hashlib.sha256()
        h.update(f"{array.dtype.str}{array.shape}".encode())
        h.update(array.tobytes())
        out[key] = h.hexdigest()[:16]
    return out


def scenario_digests(final_time: float, only: list[str] | None = None) -> dict[str, dict]:
    import numpy as np

    from drake_admittance.config.scenario_file import (
        apply_override,
        read_scenario_file,
        shipped_scenario_files,
    )
    from drake_admittance.runs.run import run_scenario

    result = {}
    for path in shipped_scenario_files():
        scenario_file = read_scenario_file(path)
        for name in scenario_file.names:
            if only and name not in only:
                continue
            scenario = scenario_file.load(name)
            transient = min(scenario.transient, final_time / 2)
            scenario = apply_override(
                scenario, f"{{final_time: {final_time!r}, transient: {transient!r}}}", name)
            with tempfile.TemporaryDirectory() as tmp:
                outcome = run_scenario(scenario, f"{tmp}/out", name=name, figures=False,
                                       warn=lambda message: None)
                with np.load(outcome.path / "log.npz") as log:
                    signals = {key: log[key] for key in log.files}
                result[name] = {"status": outcome.status, "signals": digest(signals)}
            print(f"{name}: {outcome.status}", file=sys.stderr)
    return result


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--final-time", type=float, default=1.0)
    parser.add_argument("--only", action="append", help="a scenario name (repeatable)")
    parser.add_argument("--check", help="a JSON file written by an earlier run")
    args = parser.parse_args(argv)
    if not (math.isfinite(args.final_time) and args.final_time > 0):
        parser.error(f"--final-time: must be a finite time > 0, got {args.final_time:g}")
    digests = scenario_digests(args.final_time, args.only)
    if args.check is None:
        json.dump(digests, sys.stdout, indent=1, sort_keys=True)
        print()
        return 0
    with open(args.check, encoding="utf-8") as f:
        expected = json.load(f)
    differ = [name for name in sorted(set(expected) | set(digests))
              if expected.get(name) != digests.get(name)]
    for name in differ:
        print(f"differs: {name}", file=sys.stderr)
    print(f"{len(digests) - len(differ)} of {len(digests)} scenarios bit-identical")
    return 1 if differ else 0


if __name__ == "__main__":
    raise SystemExit(main())
