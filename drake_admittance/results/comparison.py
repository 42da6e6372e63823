"""A comparison directory: ``comparison.json`` naming its members, each a
results directory beside it."""

from __future__ import annotations

import json
from pathlib import Path

from drake_admittance.config.scenario import FIGURE_KINDS, validate_joints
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
        if not isinstance(value, list) or not all(
                isinstance(v, kind) and not isinstance(v, bool) for v in value):
            raise ResultsError(f"{path}: {key}: must be a list of {kind.__name__}")
    for i, kind in enumerate(summary.get("figures") or []):
        if kind not in FIGURE_KINDS:
            raise ResultsError(f"{path}: figures[{i}]: unknown figure {kind[:40]!r}; valid: "
                               f"{', '.join(FIGURE_KINDS)}")
    return summary


def _check_joints(path: Path, summary: dict, members: list[Results]) -> None:
    """The summary's plot_joints index a joint of every member."""
    n = min(m.scenario.num_joints for m in members)
    try:
        validate_joints(summary.get("plot_joints") or [], n, "plot_joints")
    except ValueError as e:
        raise ResultsError(f"{path}: {e}") from None


def load_comparison(directory: str | Path) -> tuple[dict, list[Results]]:
    """The comparison summary and each member's Results (ResultsError naming
    the file that is missing or damaged)."""
    d = Path(directory)
    summary = read_summary(d)
    members = [load_results(d / name) for name in summary["scenarios"]]
    _check_joints(d / COMPARISON_FILE, summary, members)
    return summary, members
