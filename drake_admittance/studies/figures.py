"""Summary figures of a sweep directory, drawn from sweep.yaml and results.csv:

- ``status_counts.png``: how many runs ended ok, failed, timeout, crashed,
  not run;
- ``metric_<column>.png``: the metric against each parameter, every ok run
  a dot, with the mean and the min–max spread over the runs at each value
  of an axis (for a drawn parameter: the mean over equal-count bins);
- ``distribution_<metric>.png`` (method random): box plots of the metric's
  columns (one per joint for a per-joint metric) over the runs;
- ``heatmap_<column>.png`` (a ``heatmap`` section in the spec): the mean of
  the metric over two axes, one panel per value of ``facet``; with
  ``baseline``, each panel shows the relative improvement over the baseline
  facet, (m_baseline − m) / m_baseline (positive: better than the baseline).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from drake_admittance.figures.safe_save import save_figure
from drake_admittance.studies.checks import read_record
from drake_admittance.studies.spec import ROW_STATUSES, SPEC_FILE, spec_from_data
from drake_admittance.studies.table import SweepTable, load_sweep


def _drawable(label: str) -> str:
    """A label as matplotlib can draw it: no mathtext (``$`` escaped), and a
    character its fonts may lack (outside the Basic Multilingual Plane, e.g.
    an emoji) or a control character as its code point; the table keeps the
    label as given."""
    text = str(label).replace("$", r"\$")
    return "".join(c if c.isprintable() and ord(c) <= 0xFFFF else f"U+{ord(c):04X}"
                   for c in text)


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_")


def _numeric(values: np.ndarray) -> np.ndarray | None:
    try:
        return np.array([float(v) for v in values])
    except (TypeError, ValueError):
        return None


def save_sweep_figures(directory: str | Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = Path(directory)
    # The recorded spec as data: a text round trip could change a label
    # (JSON's \\u escapes of a character outside the Basic Multilingual
    # Plane are surrogates to YAML).
    spec = spec_from_data(read_record(d)["spec"], str(d / SPEC_FILE))
    table = load_sweep(d)
    params = [p.path for p in spec.parameters]
    fixed = {"id", "status", "wall_time", "error", *params}
    # Plotted against: the axes, and drawn or formula parameters with one number a run.
    params = [p.path for p in spec.parameters
              if p.is_axis or _numeric(table.cells(p.path)) is not None]
    metric_cols = [c for c in table.columns if c not in fixed]
    ok = table.where(status="ok")
    paths = []

    counts = [sum(1 for r in table.rows if r["status"] == s) for s in ROW_STATUSES]
    fig, ax = plt.subplots(figsize=(5, 3))
    colors = ["tab:green", "tab:red", "tab:orange", "tab:purple", "tab:gray"]
    ax.bar(ROW_STATUSES, counts, color=colors)
    for i, c in enumerate(counts):
        ax.text(i, c, str(c), ha="center", va="bottom")
    ax.set_ylabel("runs")
    ax.set_title(f"{len(table)} runs")
    fig.tight_layout()
    paths.append(d / "status_counts.png")
    save_figure(fig, paths[-1], dpi=100)
    plt.close(fig)
    if not len(ok):
        return paths

    for col in metric_cols:
        y = ok.column(col).astype(float)
        if not np.isfinite(y).any():
            continue
        if params:
            paths.append(_against_parameters(d, spec, ok, col, y, params, plt))
    if spec.method == "random":
        for metric in spec.metrics:
            cols = [c for c in metric_cols if c == metric or c.startswith(metric + "[")]
            path = _distribution(d, ok, metric, cols, plt)
            if path is not None:
                paths.append(path)
    if spec.heatmap:
        paths += _heatmaps(d, spec, ok, plt)
    return paths


def _against_parameters(d, spec, ok, col, y, params, plt) -> Path:
    fig, axes = plt.subplots(1, len(params), figsize=(4 * len(params), 3.2), squeeze=False)
    for ax, param in zip(axes[0], params, strict=True):
        spec_p = next(p for p in spec.parameters if p.path == param)
        raw = ok.cells(param)
        x = _numeric(raw)
        if spec_p.is_axis or x is None:
            labels = [spec_p.label(v) for v in spec_p.values] if spec_p.values else \
                sorted(set(raw))
            # Once each (two values may share a label), in the spec's order.
            labels = [lab for lab in dict.fromkeys(labels) if lab in set(raw)]
            pos = {lab: i for i, lab in enumerate(labels)}
            xi = np.array([pos[v] for v in raw], dtype=float)
            ax.plot(xi, y, ".", color="tab:blue", alpha=0.5)
            means = [np.nanmean(y[xi == i]) for i in range(len(labels))]
            lo = [np.nanmin(y[xi == i]) for i in range(len(labels))]
            hi = [np.nanmax(y[xi == i]) for i in range(len(labels))]
            ax.fill_between(range(len(labels)), lo, hi, color="tab:blue", alpha=0.15,
                            label="min–max")
            ax.plot(range(len(labels)), means, "-o", color="tab:blue", label="mean")
            ax.set_xticks(range(len(labels)), [_drawable(lab) for lab in labels], rotation=30,
                          fontsize=8)
        else:
            ax.plot(x, y, ".", color="tab:blue", alpha=0.5)
            if len(x) >= 10:
                bins = np.quantile(x, np.linspace(0, 1, 6))
                idx = np.clip(np.searchsorted(bins, x, side="right") - 1, 0, 4)
                centers = [np.mean(x[idx == b]) for b in range(5) if (idx == b).any()]
                means = [np.nanmean(y[idx == b]) for b in range(5) if (idx == b).any()]
                ax.plot(centers, means, "-o", color="tab:red", label="binned mean")
        ax.set_xlabel(param)
        ax.set_ylabel(col)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.suptitle(f"{col} ({len(ok)} ok runs)", fontsize=10)
    fig.tight_layout()
    path = d / f"metric_{_safe(col)}.png"
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return path


def _distribution(d: Path, ok: SweepTable, metric: str, cols: list[str], plt) -> Path | None:
    """Box plots of a metric's columns (e.g. one per joint) over the runs,
    every run a dot."""
    data = [ok.column(c).astype(float) for c in cols]
    data = [x[np.isfinite(x)] for x in data]
    if not any(len(x) for x in data):
        return None
    fig, ax = plt.subplots(figsize=(max(4.0, 0.8 * len(cols) + 2), 3.4))
    ax.boxplot(data, whis=(0, 100))
    rng = np.random.default_rng(0)
    for i, x in enumerate(data, start=1):
        ax.plot(i + rng.uniform(-0.15, 0.15, len(x)), x, ".", color="tab:blue", alpha=0.4,
                ms=3)
    labels = [c[len(metric):] or metric for c in cols]
    ax.set_xticks(range(1, len(cols) + 1), labels, fontsize=8)
    ax.set_ylabel(metric)
    ax.grid(alpha=0.3)
    ax.set_title(f"{metric}: {len(ok)} runs (box: quartiles, whiskers: min-max)",
                 fontsize=9)
    fig.tight_layout()
    path = d / f"distribution_{_safe(metric)}.png"
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return path


def _heatmaps(d: Path, spec, ok: SweepTable, plt) -> list[Path]:
    h = spec.heatmap
    by_path = {p.path: p for p in spec.parameters}
    px, py = by_path[h["x"]], by_path[h["y"]]
    xs = list(dict.fromkeys(px.label(v) for v in px.values))  # a shared label once
    ys = list(dict.fromkeys(py.label(v) for v in py.values))
    facets = list(dict.fromkeys(by_path[h["facet"]].label(v) for v in
                                by_path[h["facet"]].values)) if h["facet"] else [None]
    baseline = h["baseline"]
    shown = [f for f in facets if f != baseline] if baseline else facets
    metric_cols = [c for c in ok.columns
                   if any(c == m or c.startswith(m + "[") for m in h["metrics"])]
    paths = []
    for col in metric_cols:
        y_all = ok.column(col).astype(float)

        def grid(facet, y_all=y_all):
            g = np.full((len(ys), len(xs)), np.nan)
            for i, yv in enumerate(ys):
                for j, xv in enumerate(xs):
                    mask = (ok.cells(h["x"]) == xv) & (ok.cells(h["y"]) == yv)
                    if facet is not None:
                        mask &= ok.cells(h["facet"]) == facet
                    if mask.any():
                        g[i, j] = np.nanmean(y_all[mask])
            return g

        base = grid(baseline) if baseline else None
        fig, axes = plt.subplots(1, len(shown), figsize=(4.2 * len(shown), 3.6),
                                 squeeze=False)
        grids = []
        for facet in shown:
            g = grid(facet)
            if base is not None:
                with np.errstate(invalid="ignore", divide="ignore"):
                    g = (base - g) / base
            grids.append(g)
        finite = np.concatenate([g[np.isfinite(g)] for g in grids])
        # One colour scale for every panel, so the panels compare.
        if base is not None:
            vmax = float(np.max(np.abs(finite))) if finite.size and np.any(finite) else 1.0
            vmin = -vmax
        else:
            vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0, 1)
        for ax, facet, g in zip(axes[0], shown, grids, strict=True):
            if base is not None:
                im = ax.imshow(g, origin="lower", cmap="RdBu", vmin=vmin, vmax=vmax,
                               aspect="auto")
                title = _drawable(f"{facet}: improvement over {baseline}")
            else:
                im = ax.imshow(g, origin="lower", cmap="viridis", vmin=vmin, vmax=vmax,
                               aspect="auto")
                title = _drawable(f"{h['facet']} = {facet}") if facet is not None else col
            for i in range(len(ys)):
                for j in range(len(xs)):
                    if np.isfinite(g[i, j]):
                        text = f"{100 * g[i, j]:+.0f}%" if base is not None else f"{g[i, j]:.3g}"
                        ax.text(j, i, text, ha="center", va="center", fontsize=7)
            ax.set_xticks(range(len(xs)), [_drawable(x) for x in xs], rotation=30, fontsize=8)
            ax.set_yticks(range(len(ys)), [_drawable(y) for y in ys], fontsize=8)
            ax.set_xlabel(h["x"])
            ax.set_ylabel(h["y"])
            ax.set_title(title, fontsize=9)
            fig.colorbar(im, ax=ax, shrink=0.8)
        fig.suptitle(col + (" (relative)" if base is not None else ""), fontsize=10)
        fig.tight_layout()
        paths.append(d / f"heatmap_{_safe(col)}.png")
        save_figure(fig, paths[-1], dpi=100)
        plt.close(fig)
    return paths
