"""The sweep spec: its strict YAML mapping, parsed into a :class:`SweepSpec` of
:class:`Parameter` axes and distributions.


A sweep spec is a strict YAML mapping (unknown keys are errors naming the
dotted field)::

    description: "..."
    base: {file: planar_saturation_comparison,       # path or shipped file name
           scenario: planar_saturation_uncompensated, # default: the file's default
           overrides: {final_time: 10.0}}             # merged over it first
    method: grid        # grid: Cartesian product of the `values` axes;
                        # random: num_samples draws of every parameter;
                        # list: the `values` axes zipped by index
    seed: 7
    num_samples: 1      # random only
    replicas: 1         # each point run this many times (fresh draws)
    wall_time_limit: 600
    run_figures: false  # each run's own figures
    batch: 1            # runs per ensemble task (docs/sweeps.md, "Ensembles")
    parameters:         # dotted scenario field -> axis or distribution
      saturation.tau_max: {values: [0.5, 1.0, 1.65]}    # scalar: one entry per joint list
      compensator: {values: [null, {law: paper}], labels: [none, paper]}
      plant.payload_mass: {distribution: uniform, low: 0.0, high: 1.0}
      nominal_plant.link_mass_scale: {distribution: uniform, low: 0.8, high: 1.2, size: 7}
      admittance.K_d: {values: [0.5, 2.0], scale: true} # multiplies the base value
      _zeta: {values: [0.5, 1.0]}                       # "_": no field, feeds formulas
      admittance.C_d: {formula: "2 * _zeta * sqrt(5.0 * admittance.K_d)"}
    # (distributions: uniform low high; normal mean std; loguniform low high;
    # choice values. A formula uses numbers, + - * /, sqrt exp log abs min
    # max pi and the parameters listed before it, by name; a one-entry list
    # is its entry.)
    metrics: [tracking_error.rms, saturation.fraction_whole_run[0]]
    heatmap: {x: saturation.tau_max, y: trajectory.terms, facet: compensator,
              baseline: none}                           # optional summary figure

The spec is checked whole before anything runs: the file's size before it
is read (at most 1 MiB), every number (an integer at most 2**53 in
magnitude, the field's bounds), every parameter path (none inside one that
another parameter replaces), formulas (at most 1000 characters, 500 terms,
nesting 50 deep; computed in floats), the heatmap's keys and the metric
names against the metrics a run can produce (``studies/checks.py``).

Every run's values are drawn in the driver from the run's own generator,
``numpy.random.SeedSequence(seed).spawn(number_of_runs)[i]``, parameters in
spec order, so the same spec gives the same runs anywhere. Each run's
override goes through the scenario loader (:func:`apply_override`), so a
value that does not fit the schema is a spec error naming the parameter.
``nominal_plant.*`` over a scenario whose ``nominal_plant`` is null starts
from the simulated plant without the obstacle (what null means).
"""

from __future__ import annotations

import copy
import json
import math
import os
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drake_admittance.config.scenario import MAX_FILE_BYTES, Scenario, ScenarioError
from drake_admittance.config.scenario_file import check_document, read_text
from drake_admittance.studies.executor import CRASHED, NOT_RUN
from drake_admittance.studies.formula import _check_formula

SPEC_FILE = "sweep.yaml"
TABLE_FILE = "results.csv"
RUNS_DIR = "runs"
METHODS = ("grid", "random", "list")
DISTRIBUTIONS = {
    "uniform": ("low", "high"),
    "normal": ("mean", "std"),
    "loguniform": ("low", "high"),
    "choice": ("values",),
}
MAX_RUNS = 100_000
ROW_STATUSES = ("ok", "failed", "timeout", CRASHED, NOT_RUN)
_TOP_KEYS = ("description", "base", "method", "seed", "num_samples", "replicas",
             "wall_time_limit", "run_figures", "batch", "parameters", "metrics", "heatmap")
_BASE_KEYS = ("file", "scenario", "overrides")
_PARAM_KEYS = ("values", "labels", "distribution", "low", "high", "mean", "std", "size",
               "scale", "formula")
_HEATMAP_KEYS = ("x", "y", "facet", "baseline", "metrics")
_METRIC_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*(\[\d+\])?$")



# ------------------------------------------------------------------ the spec


@dataclass
class Parameter:
    path: str
    values: list | None = None
    labels: list[str] | None = None
    distribution: str | None = None
    low: float | None = None
    high: float | None = None
    mean: float | None = None
    std: float | None = None
    scale: bool = False
    formula: str | None = None
    # A distribution's number of independent draws: None one value, else a
    # list of that many (e.g. one per link).
    size: int | None = None

    @property
    def is_axis(self) -> bool:
        """An axis of a grid or list (given values, not a distribution)."""
        return self.distribution is None and self.formula is None

    @property
    def is_field(self) -> bool:
        """Sets a scenario field (a name starting with "_" only feeds formulas)."""
        return not self.path.startswith("_")

    def label(self, value) -> str:
        if self.labels is not None and self.values is not None:
            for v, label in zip(self.values, self.labels, strict=True):
                if v == value:
                    return label
        return format_value(value)

    def draw(self, rng: np.random.Generator):
        if self.size is not None and self.distribution != "choice":
            return [self._draw_one(rng) for _ in range(self.size)]
        return self._draw_one(rng)

    def _draw_one(self, rng: np.random.Generator):
        d = self.distribution
        if d == "uniform":
            return float(rng.uniform(self.low, self.high))
        if d == "normal":
            return float(rng.normal(self.mean, self.std))
        if d == "loguniform":
            return float(math.exp(rng.uniform(math.log(self.low), math.log(self.high))))
        # choice, or a values axis drawn by the random method
        return copy.deepcopy(self.values[int(rng.integers(len(self.values)))])


@dataclass
class SweepSpec:
    source: str
    base_file: str
    base_scenario: str | None
    base_overrides: dict
    method: str = "grid"
    seed: int = 0
    num_samples: int = 1
    replicas: int = 1
    wall_time_limit: float | None = None
    run_figures: bool = False
    # Runs per ensemble task (see studies/batches.py); 1: every run alone.
    batch: int = 1
    parameters: list[Parameter] = field(default_factory=list)
    metrics: list[str] = field(default_factory=lambda: ["tracking_error.rms"])
    heatmap: dict | None = None
    description: str = ""
    raw: dict = field(default_factory=dict, repr=False)


@dataclass
class Run:
    id: str
    values: dict  # parameter path -> value (the drawn or listed value)
    override: dict  # the mapping merged over the base scenario
    scenario: Scenario = field(repr=False, default=None)


def _err(source, where: str, what: str) -> ScenarioError:
    return ScenarioError(source, where, what)


def _check_keys(raw, allowed, source, where):
    if not isinstance(raw, dict):
        raise _err(source, where, "must be a mapping")
    for key in raw:
        if key not in allowed:
            path = f"{where}.{key}" if where else str(key)
            raise _err(source, path, f"unknown key; valid keys: {', '.join(allowed)}")


MAX_BATCH = 256


def check_batch(raw, source: str, where: str) -> int:
    """A batch size: an integer 1 … MAX_BATCH (ScenarioError naming ``where``)."""
    value = _number(raw, source, where, integer=True, positive=True)
    if value > MAX_BATCH:
        raise _err(source, where, f"must be <= {MAX_BATCH}, got {value}")
    return int(value)


def _number(raw, source, where, *, integer=False, positive=False, minimum=None):
    value = raw
    ok = isinstance(value, int) if integer else isinstance(value, (int, float))
    if isinstance(value, bool) or not ok or not math.isfinite(value):
        raise _err(source, where, f"must be {'an integer' if integer else 'a number'}, "
                   f"got {value!r}")
    if positive and not value > 0:
        raise _err(source, where, f"must be > 0, got {value}")
    if minimum is not None and value < minimum:
        raise _err(source, where, f"must be >= {minimum}, got {value}")
    return value


def _yaml_loader():
    """PyYAML's safe loader, reading 1e4 and 1.0e4 as numbers (YAML 1.2, as
    Drake's loader does; PyYAML's YAML 1.1 needs 1.0e+4)."""
    import yaml

    class Loader(yaml.SafeLoader):
        pass

    Loader.add_implicit_resolver(
        "tag:yaml.org,2002:float",
        re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)$|"
                   r"^[-+]?\.[0-9]+(?:[eE][-+]?[0-9]+)?$|"
                   r"^[-+]?[0-9][0-9_]*\.[0-9_]*$|^[-+]?\.(?:inf|Inf|INF)$|"
                   r"^\.(?:nan|NaN|NAN)$"),
        list("-+0123456789."))
    return Loader


def parse_spec(text: str | bytes, source: str = "<sweep>") -> SweepSpec:
    """Parses and checks a sweep spec (the keys; the parameter paths and
    values are checked against the scenario by :func:`expand`). ``text``
    passes the scenario loader's guards first (:func:`read_text`,
    :func:`check_document`)."""
    import yaml

    text = read_text(text, source)
    check_document(text, source)
    try:
        raw = yaml.load(text, Loader=_yaml_loader())  # noqa: S506 - a SafeLoader
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise _err(source, where, f"YAML syntax error: {getattr(e, 'problem', e)}") from None
    return spec_from_data(raw, source)


def spec_from_data(raw, source: str = "<sweep>") -> SweepSpec:
    """A sweep spec from its parsed YAML (what :func:`parse_spec` reads, or
    the ``spec`` a sweep directory's record holds), checked as
    :func:`parse_spec` checks it after the text's own guards."""
    if not isinstance(raw, dict):
        raise _err(source, "", "a sweep spec must be a mapping")
    _check_keys(raw, _TOP_KEYS, source, "")
    if "base" not in raw:
        raise _err(source, "base", "missing; give {file: ..., scenario: ...}")
    base = raw["base"]
    _check_keys(base, _BASE_KEYS, source, "base")
    if not isinstance(base.get("file"), str) or not base["file"]:
        raise _err(source, "base.file", "missing; a scenario file or shipped file name")
    scenario = base.get("scenario")
    if scenario is not None and not isinstance(scenario, str):
        raise _err(source, "base.scenario", f"must be a scenario name, got {scenario!r}")
    overrides = base.get("overrides") or {}
    if not isinstance(overrides, dict):
        raise _err(source, "base.overrides", "must be a mapping")
    spec = SweepSpec(source=source, base_file=base["file"], base_scenario=scenario,
                     base_overrides=overrides, raw=raw)
    spec.description = str(raw.get("description", ""))
    spec.method = raw.get("method", "grid")
    if spec.method not in METHODS:
        raise _err(source, "method", f"unknown method '{spec.method}'; valid: "
                   f"{', '.join(METHODS)}")
    spec.seed = _number(raw.get("seed", 0), source, "seed", integer=True, minimum=0)
    spec.num_samples = _number(raw.get("num_samples", 1), source, "num_samples",
                               integer=True, positive=True)
    if "num_samples" in raw and spec.method != "random":
        raise _err(source, "num_samples", "applies to method random only")
    spec.replicas = _number(raw.get("replicas", 1), source, "replicas", integer=True,
                            positive=True)
    if raw.get("wall_time_limit") is not None:
        spec.wall_time_limit = float(_number(raw["wall_time_limit"], source,
                                             "wall_time_limit", positive=True))
    spec.batch = check_batch(raw.get("batch", 1), source, "batch")
    spec.run_figures = raw.get("run_figures", False)
    if not isinstance(spec.run_figures, bool):
        raise _err(source, "run_figures", "must be true or false")
    params = raw.get("parameters")
    if not isinstance(params, dict) or not params:
        raise _err(source, "parameters", "empty; give at least one parameter")
    for path, p in params.items():
        spec.parameters.append(_parse_parameter(str(path), p, source))
    _check_nesting(spec.parameters, source)
    axes = [p for p in spec.parameters if p.is_axis]
    if spec.method == "list" and len({len(p.values) for p in axes}) > 1:
        lengths = ", ".join(f"{p.path}: {len(p.values)}" for p in axes)
        raise _err(source, "parameters", f"method list needs axes of equal length ({lengths})")
    metrics = raw.get("metrics", spec.metrics)
    if not isinstance(metrics, list) or not metrics:
        raise _err(source, "metrics", "must be a non-empty list of metric names")
    for i, m in enumerate(metrics):
        if not isinstance(m, str) or not _METRIC_RE.match(m):
            raise _err(source, f"metrics[{i}]", f"not a metric name: {m!r} (e.g. "
                       "tracking_error.rms or saturation.fraction[0])")
    spec.metrics = list(metrics)
    if raw.get("heatmap") is not None:
        spec.heatmap = _parse_heatmap(raw["heatmap"], spec, source)
    return spec


def _parse_parameter(path: str, raw, source) -> Parameter:
    where = f"parameters.{path}"
    if not re.match(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$", path) \
            or (path.startswith("_") and "." in path):
        raise _err(source, where, "not a dotted field name")
    _check_keys(raw, _PARAM_KEYS, source, where)
    p = Parameter(path=path)
    p.distribution = raw.get("distribution")
    if "values" in raw:
        if not isinstance(raw["values"], list):
            raise _err(source, f"{where}.values", "must be a list")
        if not raw["values"]:
            raise _err(source, f"{where}.values", "empty; give at least one value")
        p.values = raw["values"]
    if "labels" in raw:
        labels = raw["labels"]
        if p.values is None or not isinstance(labels, list) or len(labels) != len(p.values):
            raise _err(source, f"{where}.labels", "needs one label per entry of values")
        p.labels = [str(x) for x in labels]
    p.scale = raw.get("scale", False)
    if not isinstance(p.scale, bool):
        raise _err(source, f"{where}.scale", "must be true or false")
    if "formula" in raw:
        others = [k for k in raw if k not in ("formula", "scale")]
        if others:
            raise _err(source, f"{where}.{others[0]}", "a formula parameter takes no other key")
        p.formula = str(raw["formula"])
        try:
            _check_formula(p.formula)
        except ValueError as e:
            raise _err(source, f"{where}.formula", str(e)) from None
        return p
    if p.distribution is None:
        if p.values is None:
            raise _err(source, where, "give values: [...] or a distribution")
        for key in ("low", "high", "mean", "std", "size"):
            if key in raw:
                raise _err(source, f"{where}.{key}", "applies to a distribution only")
        return p
    if p.distribution not in DISTRIBUTIONS:
        raise _err(source, f"{where}.distribution", f"unknown distribution "
                   f"'{p.distribution}'; valid: {', '.join(DISTRIBUTIONS)}")
    needed = DISTRIBUTIONS[p.distribution]
    if "size" in raw:
        if p.distribution == "choice":
            raise _err(source, f"{where}.size", "not a parameter of choice")
        p.size = _number(raw["size"], source, f"{where}.size", integer=True, positive=True)
        if p.size > 1000:
            raise _err(source, f"{where}.size", f"at most 1000, got {p.size}")
    for key in ("values", "low", "high", "mean", "std"):
        if key in raw and key not in needed:
            raise _err(source, f"{where}.{key}", f"not a parameter of {p.distribution} "
                       f"(it takes {', '.join(needed)})")
    for key in needed:
        if key not in raw:
            raise _err(source, f"{where}.{key}", f"missing; {p.distribution} takes "
                       f"{', '.join(needed)}")
        if key != "values":
            setattr(p, key, float(_number(raw[key], source, f"{where}.{key}")))
    if p.distribution in ("uniform", "loguniform") and not p.low < p.high:
        raise _err(source, f"{where}.high", f"must be > low ({p.low}), got {p.high}")
    if p.distribution == "uniform" and not math.isfinite(p.high - p.low):
        raise _err(source, f"{where}.high", f"high - low must be a finite number (at most "
                   f"{sys.float_info.max:.3g}), got {p.high} - {p.low}")
    if p.distribution == "loguniform" and not p.low > 0:
        raise _err(source, f"{where}.low", f"must be > 0 for loguniform, got {p.low}")
    if p.distribution == "normal" and not p.std >= 0:
        raise _err(source, f"{where}.std", f"must be >= 0, got {p.std}")
    return p


def _check_nesting(parameters: list[Parameter], source) -> None:
    """No parameter sets a field inside one another parameter replaces as a
    whole (``compensator`` and ``compensator.K_v``): the error names both."""
    paths = sorted(p.path for p in parameters)
    for parent, child in zip(paths, paths[1:], strict=False):
        if child.startswith(parent + "."):
            raise _err(source, f"parameters.{child}", f"is inside parameters.{parent}, which "
                       "sets the whole field; give one of the two")


def _parse_heatmap(raw, spec: SweepSpec, source) -> dict:
    _check_keys(raw, _HEATMAP_KEYS, source, "heatmap")
    paths = [p.path for p in spec.parameters]
    out = {"metrics": raw.get("metrics") or list(spec.metrics)}
    if not isinstance(out["metrics"], list) or not all(
            isinstance(m, str) and m in spec.metrics for m in out["metrics"]):
        raise _err(source, "heatmap.metrics", f"must be a list of the spec's metrics "
                   f"({', '.join(spec.metrics)}), got {out['metrics']!r}")
    for key in ("x", "y", "facet"):
        value = raw.get(key)
        if value is None and key == "facet":
            out[key] = None
            continue
        if value not in paths:
            raise _err(source, f"heatmap.{key}", f"must be a parameter ({', '.join(paths)}), "
                       f"got {value!r}")
        param = next(p for p in spec.parameters if p.path == value)
        if not param.is_axis:
            raise _err(source, f"heatmap.{key}", f"'{value}' is not an axis with values")
        out[key] = value
    out["baseline"] = raw.get("baseline")
    if out["baseline"] is not None:
        if out["facet"] is None:
            raise _err(source, "heatmap.baseline", "needs a facet")
        facet = next(p for p in spec.parameters if p.path == out["facet"])
        labels = [facet.label(v) for v in facet.values]
        if str(out["baseline"]) not in labels:
            raise _err(source, "heatmap.baseline", f"not a value of {facet.path} "
                       f"({', '.join(labels)})")
        if all(label == str(out["baseline"]) for label in labels):
            raise _err(source, "heatmap.baseline", f"{facet.path} has no value but the "
                       "baseline to compare with it")
        out["baseline"] = str(out["baseline"])
    return out


def load_spec(path: str | Path) -> SweepSpec:
    path = Path(path)
    too_big = _err(str(path), "", f"is larger than {MAX_FILE_BYTES} bytes; refusing to load it")
    try:  # the size first, and never more than the limit read
        with path.open("rb") as f:
            if os.fstat(f.fileno()).st_size > MAX_FILE_BYTES:
                raise too_big
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise _err(str(path), "", f"cannot read sweep spec: {e.strerror}") from None
    if len(data) > MAX_FILE_BYTES:
        raise too_big
    return parse_spec(data, str(path))


def shipped_studies() -> list[Path]:
    """The shipped sweep specs (``scenarios/studies/*.yaml``), sorted."""
    from drake_admittance.common.resources import scenarios_dir

    return sorted((scenarios_dir() / "studies").glob("*.yaml"))


def resolve_spec_path(arg: str) -> Path:
    """A file path, else a shipped study (``scenarios/studies/<arg>.yaml``)."""
    from drake_admittance.common.resources import scenarios_dir

    path = Path(arg)
    if path.is_file():
        return path
    studies = scenarios_dir() / "studies"
    shipped = studies / (arg if arg.endswith(".yaml") else f"{arg}.yaml")
    if path.parent == Path(".") and shipped.is_file():
        return shipped
    names = ", ".join(p.stem for p in shipped_studies())
    raise _err(arg, "", f"no such file, nor a shipped study ({names})")


def format_value(value) -> str:
    if value is None:
        return "none"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, dict)):
        return json.dumps(value, separators=(",", ":"))
    return str(value)
