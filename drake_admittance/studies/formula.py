"""The formulas of a sweep spec: a parameter computed from the parameters
listed before it (numbers, + - * /, sqrt exp log abs min max pi).

A formula is bounded before it is parsed (:data:`MAX_FORMULA_CHARS`) and
before it is compiled (:data:`MAX_FORMULA_NODES` nodes, nesting at most
:data:`MAX_FORMULA_DEPTH`); it computes with floats only (a parameter whose
value is not a number cannot take part), so no formula can build a huge
value, and every error is one short message.
"""

from __future__ import annotations

import math

from drake_admittance.config.scenario import ScenarioError

_FUNCTIONS = {"sqrt": math.sqrt, "exp": math.exp, "log": math.log, "abs": abs,
              "min": min, "max": max, "pi": math.pi}
MAX_FORMULA_CHARS = 1000
MAX_FORMULA_NODES = 500
MAX_FORMULA_DEPTH = 50
# The longest part of a value or an error quoted in a message.
_QUOTE = 80


def _short(text: str, limit: int = _QUOTE) -> str:
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _check_tree(tree) -> None:
    """The nodes of a parsed formula: few, not deep, and of the allowed kinds."""
    import ast

    allowed = (ast.Expression, ast.BinOp, ast.UnaryOp, ast.Add, ast.Sub, ast.Mult, ast.Div,
               ast.USub, ast.UAdd, ast.Constant, ast.Name, ast.Attribute, ast.Load, ast.Call)
    stack, count = [(tree, 1)], 0
    while stack:  # not recursive: the depth is what is being checked
        node, depth = stack.pop()
        count += 1
        if count > MAX_FORMULA_NODES or depth > MAX_FORMULA_DEPTH:
            raise ValueError(f"too complex: at most {MAX_FORMULA_NODES} terms nested at most "
                             f"{MAX_FORMULA_DEPTH} deep")
        if not isinstance(node, allowed):
            raise ValueError(f"not allowed in a formula: {type(node).__name__} (use numbers, "
                             f"+ - * /, {', '.join(_FUNCTIONS)} and parameter names)")
        if isinstance(node, (ast.Attribute, ast.Name)) and \
                getattr(node, "attr", getattr(node, "id", "")).startswith("__"):
            raise ValueError("not a parameter name: a name starting with '__'")
        if isinstance(node, ast.Constant) and (isinstance(node.value, bool)
                                               or not isinstance(node.value, (int, float))):
            raise ValueError(f"not a number: {_short(repr(node.value))}")
        if isinstance(node, ast.Call) and not (isinstance(node.func, ast.Name)
                                               and node.func.id in _FUNCTIONS):
            raise ValueError("only the functions " + ", ".join(_FUNCTIONS) + " can be called")
        stack.extend((child, depth + 1) for child in ast.iter_child_nodes(node))


def _check_formula(text: str):
    """Parses a formula: numbers, + - * /, parentheses, the functions of
    _FUNCTIONS and the other parameters by their dotted names; ValueError
    (a short message) otherwise."""
    import ast

    if len(text) > MAX_FORMULA_CHARS:
        raise ValueError(f"longer than {MAX_FORMULA_CHARS} characters ({len(text)})")
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as e:
        raise ValueError(f"not an expression: {_short(str(e.msg))}") from None
    except (RecursionError, MemoryError):
        raise ValueError("not an expression: nested too deeply") from None
    _check_tree(tree)
    try:
        return compile(tree, "<formula>", "eval")
    except (RecursionError, MemoryError, ValueError, SyntaxError) as e:
        raise ValueError(f"not an expression: {_short(str(e))}") from None


class _NotANumber:
    """A parameter's value that is not a number, as a formula sees it: any
    arithmetic with it is a TypeError naming the parameter."""

    def __init__(self, path: str, value):
        self._what = f"parameter {path} is not a number ({_short(repr(value), 40)})"

    def _refuse(self, *args):
        raise TypeError(self._what)

    __add__ = __radd__ = __sub__ = __rsub__ = __mul__ = __rmul__ = _refuse
    __truediv__ = __rtruediv__ = __neg__ = __pos__ = __abs__ = __float__ = _refuse
    __lt__ = __le__ = __gt__ = __ge__ = __index__ = __int__ = _refuse


def _number(path: str, value):
    """A value as a formula uses it: a float, or :class:`_NotANumber`."""
    if isinstance(value, list) and len(value) == 1:
        value = value[0]
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        try:
            return float(value)
        except OverflowError:
            pass
    return _NotANumber(path, value)


def _namespace(values: dict) -> dict:
    """The names a formula sees: each parameter by its dotted path."""
    from types import SimpleNamespace

    root: dict = {}
    for path, value in values.items():
        node = root
        parts = path.split(".")
        for name in parts[:-1]:
            node = node.setdefault(name, {})
        if isinstance(node, dict):
            node[parts[-1]] = _number(path, value)

    def wrap(d):
        return SimpleNamespace(**{k: wrap(v) if isinstance(v, dict) else v
                                  for k, v in d.items()}) if isinstance(d, dict) else d

    return {k: wrap(v) for k, v in root.items()}


def _evaluate(p, values: dict, source):
    """A formula's value from the values of the parameters before it; ``p``
    is the parameter (its ``path`` and ``formula``)."""
    where = f"parameters.{p.path}.formula"
    try:
        code = _check_formula(p.formula)
        value = eval(code, {"__builtins__": {}, **_FUNCTIONS}, _namespace(values))
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise TypeError(f"the result is {_short(repr(value), 40)}, not a number")
        value = float(value)
    except Exception as e:  # noqa: BLE001 - any failure of the user's formula
        raise ScenarioError(
            source, where, f"{type(e).__name__}: {_short(str(e))} (a formula uses numbers and "
            "the parameters listed before it)") from None
    if not math.isfinite(value):
        raise ScenarioError(source, where, f"not a finite number: {value!r}")
    return value
