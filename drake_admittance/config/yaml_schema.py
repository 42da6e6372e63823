"""Checks raw YAML against a config schema with errors that name the field.

Drake's typed loader (``pydrake.common.yaml.yaml_load_typed``) reads the
config dataclasses directly, but its errors name the offending key without
saying where it is ("The fields ['K_vv'] were unknown to the schema").
:func:`check_yaml` walks the raw YAML (as ``yaml_load_data`` returns it,
with ``_tag`` keys for tags) beside the schema first and raises
:class:`SchemaError` with the dotted path of the first problem
(``controller.K_vv``).

``check_yaml`` also guards a pitfall of Drake's convention for typed unions
when YAML is merged over an existing value: an *untagged* mapping selects the
union's first alternative, so ``{external_torque: {t_on: 1}}`` over a
``!ConstantTorque`` would silently replace it by a default
``LinearStateTorque``. With ``current`` given, such a switch is an error that
asks for the tag.
"""

import dataclasses
import re
import types
import typing
from pathlib import Path

import numpy as np

_PRIMITIVES = (bool, int, float, str)
# The largest magnitude of an integer in any YAML this package reads: a
# double holds every integer up to it exactly. A longer one (a typo, or 400
# digits that would overflow a float) is an error naming its field.
MAX_YAML_INT = 2**53
_INT_DIGITS = 20  # longer integer texts are out of range without parsing them


_SURROGATE = re.compile("[\ud800-\udfff]")
_INT_TAG = "tag:yaml.org,2002:int"


def scalar_problem(tag: str, text: str) -> str | None:
    """What is wrong with a YAML scalar (its resolved ``tag`` and its
    ``text``), or None: an integer (``-12``, ``0x1f``, ``1_000``) beyond
    :data:`MAX_YAML_INT` (a long text is refused without converting it), or
    a string holding a lone surrogate (``"\\ud800"``, not Unicode text)."""
    if _SURROGATE.search(text):
        return "not valid Unicode text (a lone surrogate escape such as \\ud800)"
    if tag != _INT_TAG:
        return None
    import yaml

    digits = text.replace("_", "").lstrip("+-")
    if len(digits) <= _INT_DIGITS:
        try:
            value = yaml.SafeLoader("").construct_yaml_int(yaml.ScalarNode(tag, text))
        except (ValueError, yaml.YAMLError):
            return f"not an integer: {text!r}"
        if abs(value) <= MAX_YAML_INT:
            return None
    shown = text if len(text) <= 24 else f"{text[:12]}... ({len(text)} characters)"
    return f"integer out of range: at most 2**53 in magnitude, got {shown}"


class SchemaError(ValueError):
    """A YAML value that does not fit the schema; ``path`` is the dotted field."""

    def __init__(self, path: str, what: str):
        super().__init__(f"{path}: {what}" if path else what)
        self.path = path
        self.what = what


def _is_union(tp) -> bool:
    return typing.get_origin(tp) in (typing.Union, types.UnionType)


def _schema_fields(schema) -> dict[str, typing.Any] | None:
    """Field name -> type of a dataclass or a Drake-bound struct, else None."""
    if isinstance(schema, type) and dataclasses.is_dataclass(schema):
        return {f.name: f.type for f in dataclasses.fields(schema)}
    fields = getattr(schema, "__fields__", None)
    if isinstance(schema, type) and fields is not None:
        return {f.name: f.type for f in fields}
    return None


def tag_name(tp) -> str:
    """The YAML tag Drake uses for a union alternative (its class name)."""
    return tp.__name__


def _join(path: str, name: str) -> str:
    return f"{path}.{name}" if path else name


def _describe(value) -> str:
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    if value is None:
        return "null"
    return f"{type(value).__name__} {value!r}"


def check_yaml(raw, schema, path: str = "", current=None) -> None:
    """Raises SchemaError naming the field if ``raw`` does not fit ``schema``.

    ``raw`` is untyped YAML data from ``yaml_load_data`` (tags as ``_tag``).
    ``current``, when given, is the value the data will be merged over; it
    enables the union-switch guard (see the module docstring).
    """
    if schema in _PRIMITIVES:
        _check_primitive(raw, schema, path)
        return
    if schema in (Path,):
        if not isinstance(raw, str):
            raise SchemaError(path, f"expected a path string, got {_describe(raw)}")
        return
    if schema is np.ndarray:
        if not isinstance(raw, list):
            raise SchemaError(path, f"expected a list of numbers, got {_describe(raw)}")
        return
    origin = typing.get_origin(schema)
    args = typing.get_args(schema)
    if origin is list:
        if not isinstance(raw, list):
            raise SchemaError(path, f"expected a list, got {_describe(raw)}")
        for i, item in enumerate(raw):
            check_yaml(item, args[0], f"{path}[{i}]")
        return
    if origin is dict:
        if not isinstance(raw, dict):
            raise SchemaError(path, f"expected a mapping, got {_describe(raw)}")
        for key, item in raw.items():
            old = current.get(key) if isinstance(current, dict) else None
            check_yaml(item, args[1], _join(path, str(key)), old)
        return
    if _is_union(schema):
        _check_union(raw, args, path, current)
        return
    fields = _schema_fields(schema)
    if fields is None:
        raise SchemaError(path, f"unsupported schema type {schema!r}")
    if not isinstance(raw, dict):
        raise SchemaError(
            path, f"expected a mapping for {schema.__name__}, got {_describe(raw)}"
        )
    if "_tag" in raw:
        raise SchemaError(path, f"unexpected tag {raw['_tag']}; this field is not a union")
    for key, item in raw.items():
        if key not in fields:
            raise SchemaError(
                _join(path, str(key)),
                f"unknown key; valid keys of {schema.__name__}: {', '.join(fields)}",
            )
        old = getattr(current, key, None) if current is not None else None
        check_yaml(item, fields[key], _join(path, key), old)


def _check_primitive(raw, schema, path: str) -> None:
    if isinstance(raw, (dict, list)) or raw is None:
        kind = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}
        raise SchemaError(path, f"expected {kind[schema]}, got {_describe(raw)}")
    if schema is str:
        if not isinstance(raw, str):
            raise SchemaError(path, f"expected a string, got {_describe(raw)}")
        return
    if schema is bool:
        if isinstance(raw, bool) or raw in ("true", "false"):
            return
        raise SchemaError(path, f"expected true or false, got {_describe(raw)}")
    if isinstance(raw, bool):
        raise SchemaError(path, f"expected a number, got {_describe(raw)}")
    if schema is float:
        if isinstance(raw, (int, float)):
            return
        try:
            float(raw)
            return
        except (TypeError, ValueError):
            pass
        raise SchemaError(path, f"expected a number, got {_describe(raw)}")
    # int
    if isinstance(raw, int) or (isinstance(raw, float) and raw.is_integer()):
        if abs(raw) > MAX_YAML_INT:
            raise SchemaError(path, f"integer out of range (at most 2**53 in magnitude), "
                              f"got {raw:g}")
        return
    raise SchemaError(path, f"expected an integer, got {_describe(raw)}")


def _check_union(raw, args, path: str, current) -> None:
    alternatives = [a for a in args if a is not type(None)]
    nullable = len(alternatives) < len(args)
    if raw is None:
        if nullable:
            return
        raise SchemaError(path, "null is not allowed here")
    if len(alternatives) == 1:
        check_yaml(raw, alternatives[0], path, current)
        return
    primitives = [a for a in alternatives if a in _PRIMITIVES]
    if primitives and not isinstance(raw, dict):
        # A union of a scalar and configs (plant.robot: a name or a mapping).
        _check_primitive(raw, primitives[0], path)
        return
    alternatives = [a for a in alternatives if a not in _PRIMITIVES]
    if len(alternatives) == 1 and primitives:
        if isinstance(raw, dict) and "_tag" in raw:
            raise SchemaError(path, f"unexpected tag {raw['_tag']}; write a plain mapping")
        old = current if type(current) is alternatives[0] else None
        check_yaml(raw, alternatives[0], path, old)
        return
    names = [tag_name(a) for a in alternatives]
    if not isinstance(raw, dict):
        raise SchemaError(
            path, f"expected a mapping tagged one of !{', !'.join(names)}, got {_describe(raw)}"
        )
    body = {k: v for k, v in raw.items() if k != "_tag"}
    if "_tag" in raw:
        tag = raw["_tag"].lstrip("!")
        if tag not in names:
            raise SchemaError(path, f"unknown tag !{tag}; valid: !{', !'.join(names)}")
        chosen = alternatives[names.index(tag)]
    else:
        chosen = alternatives[0]
        if current is not None and type(current) is not chosen:
            raise SchemaError(
                path,
                f"an untagged mapping selects !{tag_name(chosen)} and would replace the "
                f"current !{type(current).__name__}; write the tag "
                f"(e.g. !{type(current).__name__} {{...}})",
            )
    old = current if type(current) is chosen else None
    check_yaml(body, chosen, path, old)
