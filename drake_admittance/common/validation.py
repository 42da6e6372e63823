"""The one validation path of the package's configs.

:func:`validate_config` checks a config tree (a dataclass, or a Drake-bound
struct such as ``SimulatorConfig``) in two passes and raises ValueError
whose message starts with the dotted field (``plant.obstacle.size[1]:
...``):

1. :func:`check_fields`, a generic walk over every field, list entry and
   nested config: each number must be finite (NaN never is; ±inf only in
   the fields registered with :func:`allow_inf`), each string with
   registered choices (:func:`choices`) must be one of them, and a value
   must have the kind its annotation says (number, string, bool, list,
   config).
2. Then, top-down, the ``check(n, where)`` method of every config in the
   tree that has one: the range, length and cross-field checks, which can
   rely on finite numbers and valid choices. ``n`` is the robot's number of
   joints.

The systems built from a validated config trust it: they convert their
per-joint fields with :func:`per_joint` and check nothing more.
"""

import dataclasses
import math
import numbers
import types
import typing
from collections.abc import Sequence
from pathlib import Path

import numpy as np

# (class, field name) -> the allowed strings.
CHOICES: dict[tuple[type, str], tuple[str, ...]] = {}
# (class, field name) of the numeric fields where ±inf is meaningful.
INF_ALLOWED: set[tuple[type, str]] = set()


def choices(**fields: Sequence[str]):
    """Class decorator registering the allowed values of string fields:
    ``@choices(form=("MCK", "CK", "K"))``."""

    def register(cls):
        for name, values in fields.items():
            CHOICES[(cls, name)] = tuple(values)
        return cls

    return register


def register_choices(cls: type, **fields: Sequence[str]) -> None:
    """:func:`choices` for a class the package does not define."""
    choices(**fields)(cls)


def allow_inf(*names: str):
    """Class decorator marking numeric fields in which ±inf is a meaningful
    value (e.g. a saturation limit, or a time window that never closes)."""

    def register(cls):
        for name in names:
            INF_ALLOWED.add((cls, name))
        return cls

    return register


def _join(path: str, name: str) -> str:
    return f"{path}.{name}" if path else name


def config_fields(obj) -> list[tuple[str, typing.Any]] | None:
    """(name, annotation) of the fields of a config dataclass or a
    Drake-bound struct instance, else None."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return [(f.name, f.type) for f in dataclasses.fields(obj)]
    fields = getattr(type(obj), "__fields__", None)
    if fields is not None and not isinstance(obj, type):
        return [(f.name, f.type) for f in fields]
    return None


def _alternatives(annotation) -> tuple:
    """The non-None alternatives of a union annotation, else (annotation,)."""
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        return tuple(a for a in typing.get_args(annotation) if a is not type(None))
    return (annotation,)


def _describe(value) -> str:
    if value is None:
        return "null"
    return f"{type(value).__name__} {value!r}"


def _check_number(value, path: str, inf_ok: bool) -> None:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{path}: expected a number, got {_describe(value)}")
    value = float(value)
    if math.isnan(value):
        raise ValueError(f"{path}: must be a number, got nan")
    if math.isinf(value) and not inf_ok:
        raise ValueError(f"{path}: must be finite, got {value}")


def _check_value(value, annotation, path: str, inf_ok: bool, allowed) -> None:
    kinds = _alternatives(annotation)
    if value is None:
        if type(None) in typing.get_args(annotation):
            return
        raise ValueError(f"{path}: null is not allowed here")
    if isinstance(value, (str, Path)) and len(kinds) > 1 and str in kinds:
        # A union of a name and configs (plant.robot): the name alternative.
        kinds = (str,)
    kind = kinds[0] if len(kinds) == 1 else None
    if kind is bool:
        if not isinstance(value, (bool, np.bool_)):
            raise ValueError(f"{path}: expected true or false, got {_describe(value)}")
        return
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise ValueError(f"{path}: expected an integer, got {_describe(value)}")
        return
    if kind is float:
        _check_number(value, path, inf_ok)
        return
    if kind is str or kind is Path:
        if not isinstance(value, (str, Path)):
            raise ValueError(f"{path}: expected a string, got {_describe(value)}")
        if allowed is not None and value not in allowed:
            raise ValueError(
                f"{path}: must be one of {', '.join(allowed)}, got '{value}'")
        return
    origin = typing.get_origin(kind)
    if origin is list or kind is np.ndarray:
        (item,) = typing.get_args(kind) or (float,)
        if isinstance(value, numbers.Number) and not isinstance(value, bool):
            # A script may give one number for a per-joint list (see per_joint).
            _check_value(value, item, path, inf_ok, allowed)
            return
        if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
            raise ValueError(f"{path}: expected a list, got {_describe(value)}")
        for i, entry in enumerate(value):
            _check_value(entry, item, f"{path}[{i}]", inf_ok, allowed)
        return
    if origin is dict:
        if not isinstance(value, dict):
            raise ValueError(f"{path}: expected a mapping, got {_describe(value)}")
        item = typing.get_args(kind)[1]
        for key, entry in value.items():
            _check_value(entry, item, _join(path, str(key)), inf_ok, allowed)
        return
    # A config, or a union of configs.
    if config_fields(value) is None or (
        all(isinstance(k, type) for k in kinds) and not isinstance(value, kinds)
    ):
        names = " or ".join(getattr(k, "__name__", str(k)) for k in kinds)
        raise ValueError(f"{path}: expected {names}, got {_describe(value)}")
    check_fields(value, path)


def check_fields(config, where: str = "") -> None:
    """Pass 1 (see the module docstring): finiteness of every number,
    registered string choices and the kind of every value, recursively.
    Raises ValueError naming the first bad field."""
    fields = config_fields(config)
    if fields is None:
        raise ValueError(f"{where or 'config'}: expected a config, got {_describe(config)}")
    classes = type(config).__mro__
    for name, annotation in fields:
        if isinstance(annotation, str):
            raise TypeError(
                f"{type(config).__name__}.{name}: the annotation is the string {annotation!r}; "
                "a config module must not postpone annotations (from __future__ import "
                "annotations), which Drake's YAML loader and this check read")
        inf_ok = any((cls, name) in INF_ALLOWED for cls in classes)
        allowed = next((CHOICES[(cls, name)] for cls in classes if (cls, name) in CHOICES), None)
        _check_value(getattr(config, name), annotation, _join(where, name), inf_ok, allowed)


def _children(config, where: str):
    """(field name, value, path) of the configs nested in ``config``, in
    field order."""
    for name, _ in config_fields(config) or ():
        value = getattr(config, name)
        path = _join(where, name)
        if config_fields(value) is not None:
            yield name, value, path
        elif isinstance(value, (list, tuple)):
            for i, entry in enumerate(value):
                if config_fields(entry) is not None:
                    yield name, entry, f"{path}[{i}]"
        elif isinstance(value, dict):
            for key, entry in value.items():
                if config_fields(entry) is not None:
                    yield name, entry, _join(path, str(key))


def check_tree(config, n: int, where: str = "") -> None:
    """Pass 2: ``check(n, where)`` of ``config`` and then of every nested
    config, top-down. A config whose nested fields are not per joint names
    their size in a class attribute ``SIZES`` (e.g. ``{"position_trajectory":
    3}``: per world axis)."""
    check = getattr(config, "check", None)
    if callable(check):
        check(n, where)
    sizes = getattr(config, "SIZES", {})
    for name, child, path in _children(config, where):
        check_tree(child, sizes.get(name, n), path)


def validate_config(config, n: int, where: str = "") -> None:
    """Both passes over ``config`` (see the module docstring): ValueError
    naming the dotted field of the first problem."""
    check_fields(config, where)
    check_tree(config, n, where)


def per_joint(values: Sequence[float] | float, n: int, name: str = "") -> np.ndarray:
    """Returns ``values`` as a length-n float array; a single value applies
    to every joint.

    In a ``check`` method, any other length than 1 or n is an error naming
    ``name``; the systems call it on validated configs."""
    array = np.atleast_1d(np.asarray(values, dtype=float)).reshape(-1)
    if array.size == 1:
        array = np.full(n, array[0])
    if array.size != n:
        raise ValueError(
            f"{name or 'value'}: needs 1 or {n} entries (one per joint), got {array.size}")
    return array


def require_count(values: Sequence, count: int, name: str) -> None:
    """Raises ValueError naming ``name`` unless ``values`` has ``count`` entries."""
    if len(values) != count:
        raise ValueError(f"{name}: needs {count} entries, got {len(values)}")


def require_positive(values, name: str) -> None:
    """Raises ValueError naming ``name`` unless every entry is > 0."""
    array = np.asarray(values, dtype=float)
    if np.any(~(array > 0)):
        raise ValueError(f"{name}: must be > 0, got {_plain(array)}")


def require_nonnegative(values, name: str) -> None:
    """Raises ValueError naming ``name`` unless every entry is >= 0."""
    array = np.asarray(values, dtype=float)
    if np.any(~(array >= 0)):
        raise ValueError(f"{name}: must be >= 0, got {_plain(array)}")


def _plain(array: np.ndarray):
    return array.tolist() if array.ndim else float(array)
