"""Figures redrawn from a results or comparison directory's files, without
simulating."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from drake_admittance.results.comparison import is_comparison_dir, load_comparison
from drake_admittance.results.directory import (
    LOG_FILE,
    load_results,
)
from drake_admittance.results.store import (
    OutputDirError,
    record_files,
)


def save_comparison_figures(directory: str | Path, kinds: Sequence[str] | None = None
                            ) -> list[Path]:
    """(Re)draws the overlaid figures of a comparison directory."""
    from drake_admittance.figures.plotting import save_figures

    summary, members = load_comparison(directory)
    kinds = list(kinds or summary.get("figures") or [])
    return save_figures(members, directory, kinds or None, summary.get("plot_joints") or None)


def remake_figures(directory: str | Path, kinds: Sequence[str] | None = None) -> list[Path]:
    """Redraws the figures of a results or comparison directory from its
    files, without simulating (and records them in its manifest)."""
    from drake_admittance.figures.plotting import save_figures
    from drake_admittance.results.store import MANIFEST_FILE

    d = Path(os.path.realpath(directory))  # the directory named, where a link points
    if is_comparison_dir(d):
        summary, _ = load_comparison(d)
        for name in summary["scenarios"]:
            if (d / name).is_symlink():
                raise OutputDirError(f"{d / name}: a member of the comparison is a symlink; "
                                     "refusing to write figures through it")
        paths = []
        for name in summary["scenarios"]:
            paths += remake_figures(d / name, kinds)
        paths += save_comparison_figures(d, kinds)
        manifests = [d / name / MANIFEST_FILE for name in summary["scenarios"]]
        record_files(d, paths + [m for m in manifests if m.is_file()])
        return paths
    results = load_results(d)
    if not results.ok:
        raise OutputDirError(f"{d}: the run has status '{results.status}'; nothing to plot")
    if not (d / LOG_FILE).is_file():
        raise OutputDirError(f"{d / LOG_FILE}: missing")
    paths = save_figures(results, d, kinds)
    record_files(d, paths)
    return paths
