"""A sweep's results table, ``results.csv``: one row per run, written
atomically; :func:`load_sweep` reads it back as a :class:`SweepTable`.
"""

from __future__ import annotations

import csv
import errno
import io
import json
import math
import re
from pathlib import Path

import numpy as np

from drake_admittance.common.messages import capped
from drake_admittance.config.scenario import (
    ScenarioError,
)
from drake_admittance.studies.executor import NOT_RUN
from drake_admittance.studies.expand import _get
from drake_admittance.studies.spec import (
    SPEC_FILE,
    TABLE_FILE,
    Run,
    SweepSpec,
)
from drake_admittance.studies.sweep_dir import write_text_atomic

# ------------------------------------------------------------------- table


def metric_value(metrics: dict, name: str):
    """A metric of ``metrics.json`` by dotted name, ``name[j]`` for entry j;
    None when absent."""
    index = None
    m = re.match(r"^(.*)\[(\d+)\]$", name)
    if m:
        name, index = m.group(1), int(m.group(2))
    value = _get(metrics, name.split("."))
    if index is not None:
        if not isinstance(value, list) or index >= len(value):
            return None
        return value[index]
    return value


def metric_columns(spec: SweepSpec, results: dict[str, dict]) -> list[str]:
    """The table's metric columns: a scalar metric is one column, a list
    metric one column per entry (``name[j]``)."""
    columns = []
    for name in spec.metrics:
        width = 0
        for r in results.values():
            value = metric_value(r.get("metrics") or {}, name)
            if isinstance(value, list):
                width = max(width, len(value))
        columns += [f"{name}[{j}]" for j in range(width)] if width else [name]
    return columns


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return str(value)


def _write_row(writer, buffer: io.StringIO, row: list) -> None:
    """One row; a cell holding a carriage return (a label may) quoted as
    well, which the csv module's writer does not do for a "\\n" line end,
    so that a reader does not split the row there."""
    cells = [str(c) for c in row]
    if not any("\r" in c for c in cells):
        writer.writerow(cells)
        return
    buffer.write(",".join('"' + c.replace('"', '""') + '"' if any(
        x in c for x in ',"\r\n') else c for c in cells) + "\n")


def write_table(directory: Path, spec: SweepSpec, runs: list[Run],
                results: dict[str, dict]) -> Path:
    """Writes results.csv atomically (a temporary file renamed over it)."""
    columns = metric_columns(spec, results)
    header = ["id", "status", *[p.path for p in spec.parameters], *columns, "wall_time",
              "error"]
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for run in runs:
        r = results.get(run.id, {"status": NOT_RUN})
        metrics = r.get("metrics") or {}
        row = [run.id, r["status"], *[p.label(run.values[p.path]) for p in spec.parameters]]
        row += [_cell(metric_value(metrics, c)) for c in columns]
        row += [_cell(r.get("wall_time")), capped(r.get("error") or "")]
        _write_row(writer, buffer, row)
    try:
        return write_text_atomic(Path(directory), TABLE_FILE, buffer.getvalue())
    except OSError as e:  # the stamped temporary is removed by write_text_atomic
        raise _table_error(Path(directory) / TABLE_FILE, e) from None


def _table_error(target: Path, e: OSError):
    """A failed write of the table: the disk's fault (ResultsWriteError,
    exit 1), else the directory's (OutputDirError, exit 2)."""
    from drake_admittance.results.store import OutputDirError, ResultsWriteError

    why = f"{target}: cannot write the sweep table: {e.strerror or e}"
    if e.errno in (errno.ENOSPC, errno.EDQUOT, errno.EIO):
        return ResultsWriteError(why)
    return OutputDirError(why)


class SweepTable:
    """The rows of results.csv: ``columns``, ``rows`` (dicts of strings),
    :meth:`column` as a numpy array (floats where every cell is a number or
    empty), :meth:`to_pandas` when pandas is installed."""

    def __init__(self, columns: list[str], rows: list[dict]):
        self.columns = columns
        self.rows = rows

    def __len__(self) -> int:
        return len(self.rows)

    def column(self, name: str) -> np.ndarray:
        if name not in self.columns:
            raise KeyError(f"{name}: no such column; columns: {', '.join(self.columns)}")
        cells = [row[name] for row in self.rows]
        try:
            return np.array([float(c) if c != "" else np.nan for c in cells])
        except ValueError:
            return np.array(cells, dtype=object)

    def cells(self, name: str) -> np.ndarray:
        """The column's cells as written (strings)."""
        if name not in self.columns:
            raise KeyError(f"{name}: no such column; columns: {', '.join(self.columns)}")
        return np.array([row[name] for row in self.rows], dtype=object)

    def where(self, **equal) -> SweepTable:
        """The rows whose columns equal the given strings (``status="ok"``)."""
        rows = [r for r in self.rows if all(r[k] == v for k, v in equal.items())]
        return SweepTable(self.columns, rows)

    def to_pandas(self):
        """A pandas DataFrame, numeric columns as floats (needs pandas)."""
        import pandas as pd

        return pd.DataFrame({c: self.cells(c) if c in ("id", "status", "error")
                             else self.column(c) for c in self.columns})


def load_sweep(directory: str | Path) -> SweepTable:
    """The table of a sweep directory (its results.csv)."""
    path = Path(directory) / TABLE_FILE
    try:
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.DictReader(f)
            rows = list(reader)
            columns = list(reader.fieldnames or [])
    except OSError as e:
        raise ScenarioError(str(path), "", f"cannot read sweep table: {e.strerror}") from None
    return SweepTable(columns, rows)


def is_sweep_dir(directory: str | Path) -> bool:
    return (Path(directory) / SPEC_FILE).is_file()
