"""A sweep spec expanded into its runs: each run's values drawn from its own
generator, its override merged over the base scenario through the
scenario loader.
"""

from __future__ import annotations

import copy
import itertools
import math

import numpy as np

from drake_admittance.config.scenario import Scenario, ScenarioError
from drake_admittance.config.scenario_file import (
    apply_override,
    read_scenario_file,
    resolve_scenario_path,
)
from drake_admittance.studies.formula import _evaluate
from drake_admittance.studies.spec import MAX_RUNS, Parameter, Run, SweepSpec, _err

# ----------------------------------------------------------------- expansion


def _get(obj, path: list[str]):
    for name in path:
        if obj is None:
            return None
        obj = obj.get(name) if isinstance(obj, dict) else getattr(obj, name, None)
    return obj


def _set(tree: dict, path: list[str], value) -> None:
    for name in path[:-1]:
        tree = tree.setdefault(name, {})
        if not isinstance(tree, dict):
            raise ValueError("a parameter is set both as a whole and by one of its fields")
    tree[path[-1]] = value


def base_scenario(spec: SweepSpec) -> tuple[str, Scenario]:
    """The base scenario's name and the scenario, base overrides applied."""
    import yaml

    try:
        scenario_file = read_scenario_file(resolve_scenario_path(spec.base_file))
    except ScenarioError as e:
        raise _err(spec.source, "base.file", str(e)) from None
    name = spec.base_scenario or scenario_file.default_name()
    try:
        scenario_file.require_name(name, "base.scenario")
    except ScenarioError as e:
        raise _err(spec.source, "base.scenario", e.what) from None
    scenario = scenario_file.load(name)
    if spec.base_overrides:
        text = yaml.safe_dump(spec.base_overrides, default_flow_style=True)
        try:
            scenario = apply_override(scenario, text, name, source=spec.source)
        except ScenarioError as e:
            raise _err(spec.source, f"base.overrides.{e.field}".rstrip("."), e.what) from None
    if any(p.path.split(".")[0] == "nominal_plant" for p in spec.parameters) \
            and scenario.nominal_plant is None:
        scenario.nominal_plant = copy.deepcopy(scenario.plant)
        scenario.nominal_plant.obstacle = None
    return name, scenario


def _field_value(param: Parameter, value, base: Scenario):
    """The value written into the scenario for ``param``'s drawn or listed
    ``value``: a scalar given for a list field becomes a one-entry list (one
    value for every joint); with ``scale`` it multiplies the base value."""
    current = _get(base, param.path.split("."))
    if param.scale:
        numbers = current if isinstance(current, list) else [current]
        if not numbers or not all(isinstance(c, (int, float)) and not isinstance(c, bool)
                                  for c in numbers):
            raise ValueError(f"scale: the base value is not a number or a list of numbers "
                             f"(got {current!r})")
        return _scale(current, value, param.path)
    if isinstance(current, list) and isinstance(value, (int, float)) \
            and not isinstance(value, bool):
        return [value]
    return value


def _scale(current, value, path: str):
    """``current`` (a number or a list) times ``value`` (a number, or a list
    of the same length as a list ``current``, or of any length over a
    one-entry ``current``)."""
    factors = value if isinstance(value, list) else [value]
    base = current if isinstance(current, list) else [current]
    if len(base) == 1:
        base = base * len(factors)
    if len(factors) == 1:
        factors = factors * len(base)
    if len(base) != len(factors):
        raise ValueError(f"scale: {len(factors)} factors for {len(base)} entries")
    out = [float(b) * float(f) for b, f in zip(base, factors, strict=True)]
    return out if isinstance(current, list) else out[0]


def expand(spec: SweepSpec, base: Scenario) -> list[Run]:
    """The runs of ``spec``, each with its values and override, validated by
    the scenario loader (ScenarioError naming the parameter). A run whose
    scenario has ``sensors`` gets a noise seed of its own from its generator
    (in its override), unless the spec sets ``sensors.seed``."""
    import yaml

    axes = [p for p in spec.parameters if p.is_axis]
    drawn = [p for p in spec.parameters if not p.is_axis and not p.formula]
    count = {"grid": math.prod(len(p.values) for p in axes),
             "list": len(axes[0].values) if axes else 1,
             "random": spec.num_samples}[spec.method] * spec.replicas
    if count > MAX_RUNS:
        raise _err(spec.source, "parameters", f"the sweep would have {count} runs; "
                   f"at most {MAX_RUNS}")
    if spec.method == "grid":
        points = [dict(zip([p.path for p in axes], combo, strict=True))
                  for combo in itertools.product(*[p.values for p in axes])]
    elif spec.method == "list":
        length = len(axes[0].values) if axes else 1
        points = [{p.path: p.values[i] for p in axes} for i in range(length)]
    else:
        points = [{} for _ in range(spec.num_samples)]
        drawn = [p for p in spec.parameters if not p.formula]
    points = [pt for pt in points for _ in range(spec.replicas)]
    seeds = np.random.SeedSequence(spec.seed).spawn(len(points))
    width = max(4, len(str(len(points) - 1)))
    runs = []
    for i, (point, seed) in enumerate(zip(points, seeds, strict=True)):
        rng = np.random.default_rng(seed)
        values = dict(point)
        for p in drawn:
            values[p.path] = p.draw(rng)
        ordered = {}
        for p in spec.parameters:  # spec order; a formula sees the parameters before it
            ordered[p.path] = _evaluate(p, ordered, spec.source) if p.formula else values[p.path]
        values = ordered
        override: dict = {}
        for p in spec.parameters:
            if not p.is_field:
                continue
            where = f"parameters.{p.path}"
            try:
                _set(override, p.path.split("."), _field_value(p, values[p.path], base))
            except ValueError as e:
                raise _err(spec.source, where, str(e)) from None
        run_id = f"r{i:0{width}d}"
        text = yaml.safe_dump(override, default_flow_style=True)
        try:
            scenario = apply_override(base, text, run_id, source=spec.source)
        except ScenarioError as e:
            raise _err(spec.source, _parameter_field(spec, e.field),
                       f"{e.what} (run {run_id}: {_describe(spec, values)})") from None
        if scenario.sensors is not None and not _spec_sets_noise_seed(spec):
            # Each run's own noise: a seed from the run's generator.
            _set(override, ["sensors", "seed"], int(rng.integers(0, 2**31 - 1)))
            text = yaml.safe_dump(override, default_flow_style=True)
            scenario = apply_override(base, text, run_id, source=spec.source)
        runs.append(Run(id=run_id, values=values, override=override, scenario=scenario))
    if not runs:
        raise _err(spec.source, "parameters", "the sweep has no run")
    return runs


def _spec_sets_noise_seed(spec: SweepSpec) -> bool:
    """Whether the spec fixes ``sensors.seed`` itself: a parameter of it, a
    ``sensors`` value that holds one, or the base's overrides."""
    for p in spec.parameters:
        if p.path == "sensors.seed":
            return True
        if p.path == "sensors" and any(isinstance(v, dict) and "seed" in v
                                       for v in (p.values or [])):
            return True
    sensors = (spec.base_overrides or {}).get("sensors")
    return isinstance(sensors, dict) and "seed" in sensors


def _parameter_field(spec: SweepSpec, field_name: str) -> str:
    """The spec field to blame for an error at scenario field ``field_name``:
    ``parameters.<field>`` when a parameter sets it or a field inside it."""
    for p in sorted(spec.parameters, key=lambda p: -len(p.path)):
        if field_name == p.path or field_name.startswith((p.path + ".", p.path + "[")):
            return f"parameters.{field_name}"
        if p.path.startswith(field_name + "."):
            return f"parameters.{p.path}"
    return f"parameters.{field_name}" if field_name else "parameters"


def _describe(spec: SweepSpec, values: dict) -> str:
    return ", ".join(f"{p.path} = {p.label(values[p.path])}" for p in spec.parameters)
