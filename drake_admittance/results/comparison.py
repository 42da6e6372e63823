"""A comparison directory: ``comparison.json`` naming its members, each a
results directory beside it."""

from __future__ import annotations

import json
from pathlib import Path

from drake_admittance.results.directory import (
    Results,
    ResultsError,
    load_results,
)

COMPARISON_FILE = "comparison.json"


def is_comparison_dir(directory: str | Path) -> bool:
    return (Path(directory) / COMPARISON_FILE).is_file()

def read_summary(d: Path) -> dict:
    """The comparison.json of ``d``, checked; ResultsError naming it."""
    path = d / COMPARISON_FILE
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ResultsError(f"{path}: unreadable: {e}") from None
    if not isinstance(summary, dict):
        raise ResultsError(f"{path}: must be a JSON object, got {type(summary).__name__}")
    names = summary.get("scenarios")
    if (not isinstance(names, list) or not names
            or not all(isinstance(n, str) and n and Path(n).name == n and n not in (".", "..")
                       for n in names)):
        raise ResultsError(f"{path}: scenarios: must be a non-empty list of member names")
    for key, kind in (("figures", str), ("plot_joints", int)):
        value = summary.get(key) or []
        if not isinstance(value, list) or not all(isinstance(v, kind) for v in value):
            raise ResultsError(f"{path}: {key}: must be a list of {kind.__name__}")
    return summary


def load_comparison(directory: str | Path) -> tuple[dict, list[Results]]:
    """The comparison summary and each member's Results (ResultsError naming
    the file that is missing or damaged)."""
    d = Path(directory)
    summary = read_summary(d)
    return summary, [load_results(d / name) for name in summary["scenarios"]]
