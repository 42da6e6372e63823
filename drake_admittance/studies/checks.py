"""Checks of a sweep before anything runs, and guarded readers of a sweep
directory's files.

- :func:`check_spec`: what the spec's parse cannot know alone: the metric
  names against the metrics a run of the base scenario can produce
  (:func:`known_metrics`, computed by the package's own metric code on
  synthetic signals, so the list follows the code).
- :func:`check_out`: the sweep directory can be written (the probe of
  ``run``'s ``--out`` check).
- :func:`read_record`, :func:`read_table_rows`, :func:`read_run_metrics`,
  :func:`check_runs_dir`: the files a ``--resume`` reads (``sweep.yaml``,
  ``results.csv``, a run's ``metrics.json``, ``runs/``), bounded in size
  and checked in shape; a damaged or tampered file is one ScenarioError
  naming it, never a traceback (a damaged run's metrics are None: rerun it).
"""

from __future__ import annotations

import csv
import io
import json
import os
import re
from pathlib import Path

import numpy as np

from drake_admittance.config.scenario import MAX_FILE_BYTES, Scenario, ScenarioError
from drake_admittance.studies.spec import (
    MAX_RUNS,
    ROW_STATUSES,
    RUNS_DIR,
    SPEC_FILE,
    TABLE_FILE,
    SweepSpec,
)

# The most a sweep's own files may hold: its table and its record of runs
# grow with the runs (MAX_RUNS rows); a run's metrics.json is small.
MAX_SWEEP_FILE_BYTES = 256 << 20
MAX_METRICS_BYTES = MAX_FILE_BYTES
# The most YAML nodes a sweep record may expand to (aliases included): its
# runs' ids, values and overrides, for up to MAX_RUNS runs.
MAX_RECORD_NODES = 200 * MAX_RUNS
_INDEX = re.compile(r"^(.*)\[(\d+)\]$")


# ------------------------------------------------------------------ metrics


def _synthetic_signals(scenario: Scenario) -> dict[str, np.ndarray]:
    """Every signal of the registry, four samples of zeros (ones for t's
    steps), shaped for ``scenario``'s robot."""
    from drake_admittance.diagram.signals import SIGNALS

    n = scenario.num_joints
    t = np.linspace(scenario.simulator.start_time, scenario.final_time, 4)
    out = {}
    for signal in SIGNALS:
        widths = signal.widths(n)
        out[signal.name] = t.copy() if not widths else np.zeros((len(t), max(widths)))
    return out


def _merge(a: dict, b: dict) -> dict:
    out = dict(a)
    for key, value in b.items():
        out[key] = _merge(out[key], value) if isinstance(value, dict) and \
            isinstance(out.get(key), dict) else out.get(key, value)
    return out


def known_metrics(base: Scenario) -> dict:
    """The tree of metrics a run's ``metrics.json`` can hold: the metrics of
    a run of ``base`` (``runs.run.run_metrics``) merged with every optional
    section of :func:`~drake_admittance.results.metrics.compute_metrics`
    (a contact force, a wall, a compensator, ...) and the fields of a run
    that ended early (its error, warnings, ...), on synthetic signals."""
    from types import SimpleNamespace

    from drake_admittance.results.metrics import compute_metrics
    from drake_admittance.runs.run import early_end_metrics, run_metrics

    signals = _synthetic_signals(base)
    log = SimpleNamespace(wall_time=1.0, final_time=base.final_time, num_steps=1,
                          num_derivative_evaluations=1)
    tau_min, tau_max = base.saturation.limits(base.num_joints)
    with np.errstate(all="ignore"):
        tree = run_metrics(base, "base", signals, log, 1.0)
        optional = dict(signals)  # an external torque acts: its pulse section
        optional["tau_ext"] = np.ones_like(signals["tau_ext"])
        every = compute_metrics(optional, transient=base.transient, tau_min=tau_min,
                                tau_max=tau_max, saturation_enabled=True,
                                wall_normal=np.array([1.0, 0.0, 0.0]), contact_stiffness=1.0)
    ended = early_end_metrics(base, "base", SimpleNamespace(status="failed", error="",
                                                             log=log), [])
    return _merge(_merge(tree, every), ended)


def _metric_problem(name: str, tree: dict, joints_vary: bool) -> str | None:
    match = _INDEX.match(name)
    path, index = (match.group(1), int(match.group(2))) if match else (name, None)
    node = tree
    for i, part in enumerate(path.split(".")):
        if not isinstance(node, dict) or part not in node:
            where = ".".join(path.split(".")[:i]) or "metrics.json"
            keys = ", ".join(node) if isinstance(node, dict) else "none: not a mapping"
            return f"no metric '{name}' in a run's metrics.json ({where} has {keys})"
        node = node[part]
    if index is None:
        return None
    if not isinstance(node, list):
        return f"'{path}' is not a list; drop the [{index}]"
    if not joints_vary and index >= len(node):
        return f"'{path}' has {len(node)} entries; [{index}] is past its end"
    return None


def check_spec(spec: SweepSpec, base: Scenario) -> None:
    """What the spec's parse cannot check alone, before any run: every
    metric name (``metrics``, and so ``heatmap.metrics``) names a metric a
    run can produce. ScenarioError naming the field."""
    tree = known_metrics(base)
    joints_vary = any(p.path == "plant" or p.path.startswith("plant.robot")
                      for p in spec.parameters)
    for i, name in enumerate(spec.metrics):
        why = _metric_problem(name, tree, joints_vary)
        if why:
            raise ScenarioError(spec.source, f"metrics[{i}]", why)


# ------------------------------------------------------------------ --out


def check_out(out: str | Path) -> Path:
    """The sweep directory ``out`` resolved and probed as ``run`` probes its
    ``--out`` (a directory and a file created and removed where the sweep
    writes: in ``out`` itself when it exists). OutputDirError otherwise."""
    from drake_admittance.results.store import OutputDirError, _probe, resolve_target

    target = resolve_target(out)
    if os.path.lexists(target) and not target.is_dir():
        raise OutputDirError(f"{target}: --out: exists and is not a directory")
    # Inside an existing directory (a resumed sweep writes there), else where
    # it will be created.
    _probe(target / RUNS_DIR if target.is_dir() else target)
    return target


# ------------------------------------------------------- a sweep's files


def _read(path: Path, limit: int, what: str) -> str:
    """The UTF-8 text of ``path``, at most ``limit`` bytes (its size checked
    before reading); ScenarioError naming it otherwise."""
    try:
        with path.open("rb") as f:
            if os.fstat(f.fileno()).st_size > limit:
                raise ScenarioError(str(path), "", f"is larger than {limit} bytes; "
                                    f"not a {what} this package wrote")
            data = f.read(limit + 1)
    except OSError as e:
        raise ScenarioError(str(path), "", f"cannot read the {what}: "
                            f"{e.strerror or e}") from None
    if len(data) > limit:
        raise ScenarioError(str(path), "", f"is larger than {limit} bytes")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise ScenarioError(str(path), "", f"is not UTF-8 text; not a {what}") from None


def _expanded_size(root) -> int:
    """The nodes of a composed YAML document with every alias expanded
    (each distinct node sized once; a node inside itself counts as huge)."""
    import yaml

    if root is None:
        return 0
    sizes: dict[int, int] = {}
    stack = [(root, False)]
    while stack:
        node, children_done = stack.pop()
        if id(node) in sizes and not children_done:
            continue
        children = [c for pair in node.value for c in pair] if isinstance(
            node, yaml.MappingNode) else node.value if isinstance(node, yaml.SequenceNode) else []
        if children_done:
            sizes[id(node)] = 1 + sum(sizes.get(id(c), MAX_RECORD_NODES + 1) for c in children)
            continue
        sizes[id(node)] = MAX_RECORD_NODES + 1  # until sized: a cycle is too big
        stack.append((node, True))
        stack.extend((c, False) for c in children if id(c) not in sizes)
    return sizes[id(root)]


def read_record(directory: str | Path) -> dict:
    """A sweep directory's ``sweep.yaml`` (the spec and its runs), checked:
    a mapping whose ``runs`` is a list of mappings with an ``id``."""
    import yaml

    path = Path(directory) / SPEC_FILE
    text = _read(path, MAX_SWEEP_FILE_BYTES, "sweep record")
    try:
        root = yaml.compose(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
        if _expanded_size(root) > MAX_RECORD_NODES:
            raise ScenarioError(str(path), "", f"expands to more than {MAX_RECORD_NODES} YAML "
                                "nodes (aliases included); not a record this package wrote")
        record = yaml.safe_load(text)
    except (yaml.YAMLError, RecursionError, ValueError) as e:
        if isinstance(e, ScenarioError):
            raise
        raise ScenarioError(str(path), "", f"not readable YAML: {type(e).__name__}") from None
    if not isinstance(record, dict):
        raise ScenarioError(str(path), "", "must be a mapping (spec, base_scenario, runs)")
    runs = record.get("runs")
    if not isinstance(runs, list) or not all(isinstance(r, dict) and isinstance(
            r.get("id"), str) for r in runs):
        raise ScenarioError(str(path), "runs", "must be a list of runs, each with an id")
    if not isinstance(record.get("spec"), dict):
        raise ScenarioError(str(path), "spec", "must be the sweep spec (a mapping)")
    return record


def read_table_rows(directory: str | Path) -> list[dict]:
    """The rows of a sweep directory's ``results.csv``, checked: a header
    with ``id`` and ``status``, every row as wide as it, a known status and
    no id twice."""
    path = Path(directory) / TABLE_FILE
    text = _read(path, MAX_SWEEP_FILE_BYTES, "sweep table")
    try:
        reader = csv.reader(io.StringIO(text, newline=""))
        header = next(reader, None)
        rows = [dict(zip(header, cells, strict=True)) for cells in reader]
    except (csv.Error, ValueError, TypeError) as e:
        why = "a row's width differs from the header's" if isinstance(e, ValueError) else \
            f"not CSV ({type(e).__name__})"
        raise ScenarioError(str(path), "", why) from None
    if not header or "id" not in header or "status" not in header:
        raise ScenarioError(str(path), "", "has no header with the columns id and status")
    from drake_admittance.runs.run import STATUSES

    seen = set()
    for i, row in enumerate(rows, start=2):
        if row["status"] not in (*ROW_STATUSES, *STATUSES):
            raise ScenarioError(str(path), f"line {i}", f"unknown status {row['status'][:40]!r}")
        if row["id"] in seen:
            raise ScenarioError(str(path), f"line {i}", f"run {row['id'][:40]!r} twice")
        seen.add(row["id"])
    return rows


def check_runs_dir(directory: str | Path) -> Path:
    """A sweep directory's ``runs``: missing, or a directory (not a file,
    nor a symlink out of the sweep)."""
    runs = Path(directory) / RUNS_DIR
    if runs.is_symlink() or (os.path.lexists(runs) and not runs.is_dir()):
        kind = "a symlink" if runs.is_symlink() else "not a directory"
        raise ScenarioError(str(runs), "", f"is {kind}; a sweep's runs/ must be its own "
                            "directory")
    return runs


def read_run_metrics(run_dir: str | Path) -> dict | None:
    """A run directory's ``metrics.json`` when it is a run's (a JSON object
    with a known status, its ``run`` statistics a mapping, its ``error`` a
    string), else None: a damaged run is one to run again."""
    path = Path(run_dir) / "metrics.json"
    try:
        metrics = json.loads(_read(path, MAX_METRICS_BYTES, "metrics file"))
    except (ScenarioError, ValueError, RecursionError):
        return None
    from drake_admittance.runs.run import STATUSES

    if not isinstance(metrics, dict) or metrics.get("status") not in (*ROW_STATUSES, *STATUSES) \
            or not isinstance(metrics.get("run", {}), dict) \
            or not isinstance(metrics.get("error", ""), str):
        return None
    return metrics
