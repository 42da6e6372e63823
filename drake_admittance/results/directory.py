"""The results directory of one run: saving and loading.

Contract (N log samples, n joints)::

    scenario.yaml   the resolved scenario, a one-entry scenario file
                    (``name: {...}``) that reproduces the run
    log.npz         the signals of the registry ``diagram.signals.SIGNALS``
                    (name, unit, shape, which runs have it: see
                    ``signals_table()``), one array each, time first
    metrics.json    see metrics.compute_metrics; "status" is "ok", or "failed",
                    "timeout" or "interrupted" (then with "error",
                    "simulated_time_reached", log.npz up to then, or missing
                    if nothing was logged); "warnings": the violated
                    stability conditions
    *.png           figures
    manifest.json   the files the run wrote, with sizes and SHA-256
                    checksums (see store); it marks the directory as a
                    results directory that ``--overwrite`` may replace

:class:`Results` holds the signals as attributes; it knows nothing about
plotting.
"""

from __future__ import annotations

import json
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_admittance.config.scenario import Scenario, ScenarioError
from drake_admittance.config.scenario_file import dump_scenario, read_scenario_file
from drake_admittance.diagram.signals import NAMES as SIGNAL_NAMES
from drake_admittance.diagram.signals import SignalError
from drake_admittance.diagram.signals import check_signals as check_registry_signals
from drake_admittance.plant.robot_plant import robot_spec

SCENARIO_FILE = "scenario.yaml"
LOG_FILE = "log.npz"
METRICS_FILE = "metrics.json"



class ResultsError(ValueError):
    """A results directory that is missing files or holds inconsistent data."""


@dataclass
class Results:
    """One run's results; signal arrays as in the module docstring (None
    when the run has no such signal, or failed). The signal attributes are
    those of the registry (``diagram.signals.SIGNALS``)."""

    name: str
    scenario: Scenario
    metrics: dict
    path: Path | None = None
    t: np.ndarray | None = None
    q: np.ndarray | None = None
    v: np.ndarray | None = None
    q_d: np.ndarray | None = None
    q_r: np.ndarray | None = None
    tau_cmd: np.ndarray | None = None
    tau_applied: np.ndarray | None = None
    tau_ext: np.ndarray | None = None
    tau_ext_hat: np.ndarray | None = None
    xi: np.ndarray | None = None
    weights_norm: np.ndarray | None = None
    p_ee: np.ndarray | None = None
    p_ee_d: np.ndarray | None = None
    contact_force: np.ndarray | None = None
    x_r: np.ndarray | None = None
    x_d: np.ndarray | None = None
    f_hat: np.ndarray | None = None
    sigma_min: np.ndarray | None = None

    @property
    def status(self) -> str:
        return self.metrics.get("status", "unknown")

    @property
    def ok(self) -> bool:
        return self.status == "ok" and self.t is not None

    @property
    def joint_names(self) -> tuple[str, ...]:
        return robot_spec(self.scenario.plant.robot).joint_names

    @property
    def n(self) -> int:
        return len(self.joint_names)

    def signals(self) -> dict[str, np.ndarray]:
        """The signals that are present, by name."""
        return {k: getattr(self, k) for k in SIGNAL_NAMES if getattr(self, k) is not None}


def check_signals(signals: dict[str, np.ndarray], n: int) -> None:
    """Raises ResultsError unless the signals follow the registry's names
    and shapes (see ``diagram.signals.check_signals``)."""
    try:
        check_registry_signals(signals, n)
    except SignalError as e:
        raise ResultsError(str(e)) from None


def write_scenario(directory: Path, name: str, scenario: Scenario) -> Path:
    path = Path(directory) / SCENARIO_FILE
    path.write_text(dump_scenario(scenario, name), encoding="utf-8")
    return path


def write_log(directory: Path, signals: dict[str, np.ndarray], n: int) -> Path:
    check_signals(signals, n)
    path = Path(directory) / LOG_FILE
    np.savez_compressed(path, **{k: np.asarray(v, dtype=float) for k, v in signals.items()})
    return path


def write_metrics(directory: Path, metrics: dict) -> Path:
    path = Path(directory) / METRICS_FILE
    path.write_text(json.dumps(metrics, indent=2, allow_nan=False) + "\n", encoding="utf-8")
    return path


def is_results_dir(directory: str | Path) -> bool:
    """True if ``directory`` is a results directory written by this program:
    it has a manifest (see store) and a scenario.yaml and metrics.json."""
    from drake_admittance.results.store import read_manifest

    d = Path(directory)
    return (read_manifest(d) is not None and (d / SCENARIO_FILE).is_file()
            and (d / METRICS_FILE).is_file())


def _read_log(path: Path) -> dict[str, np.ndarray]:
    """The arrays of ``log.npz``; ResultsError naming it if it is damaged
    (truncated, not a zip, not numeric arrays)."""
    try:
        with np.load(path, allow_pickle=False) as data:
            if not isinstance(data, np.lib.npyio.NpzFile):
                raise ResultsError(f"{path}: not an .npz archive")
            signals = {k: data[k] for k in data.files}
    except ResultsError:
        raise
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile,
            zlib.error, UnicodeDecodeError) as e:
        raise ResultsError(f"{path}: unreadable: {type(e).__name__}: {e}") from None
    for k, v in signals.items():
        if not (np.issubdtype(v.dtype, np.floating) or np.issubdtype(v.dtype, np.integer)):
            raise ResultsError(f"{path}: {k}: not a numeric array (dtype {v.dtype})")
    return signals


def load_results(directory: str | Path) -> Results:
    """Loads a results directory. Raises ResultsError (naming the file) when
    it is not one or its contents are damaged or inconsistent."""
    d = Path(directory)
    if not d.is_dir():
        raise ResultsError(f"{d}: not a directory")
    for name in (SCENARIO_FILE, METRICS_FILE):
        if not (d / name).is_file():
            raise ResultsError(f"{d / name}: missing; not a results directory")
    try:
        (d / SCENARIO_FILE).read_bytes().decode("utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ResultsError(f"{d / SCENARIO_FILE}: unreadable: {e}") from None
    try:
        scenario_file = read_scenario_file(d / SCENARIO_FILE)
        if len(scenario_file.names) != 1:
            raise ResultsError(f"{d / SCENARIO_FILE}: must hold exactly one scenario")
        name = scenario_file.names[0]
        scenario = scenario_file.load(name)
    except ScenarioError as e:
        raise ResultsError(str(e)) from None
    try:
        metrics = json.loads((d / METRICS_FILE).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ResultsError(f"{d / METRICS_FILE}: unreadable: {e}") from None
    if not isinstance(metrics, dict):
        raise ResultsError(
            f"{d / METRICS_FILE}: must be a JSON object, got {type(metrics).__name__}")
    results = Results(name=name, scenario=scenario, metrics=metrics, path=d)
    log_path = d / LOG_FILE
    if log_path.is_file():
        signals = _read_log(log_path)
        try:
            check_signals(signals, scenario.num_joints)
        except ResultsError as e:
            raise ResultsError(f"{log_path}: {e}") from None
        for k, v in signals.items():
            setattr(results, k, v)
    elif metrics.get("status") == "ok":
        raise ResultsError(f"{log_path}: missing")
    return results
