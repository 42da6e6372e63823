"""The formulas of a sweep spec: a parameter computed from the parameters
listed before it (numbers, + - * /, sqrt exp log abs min max pi).
"""

from __future__ import annotations

import math

from drake_admittance.config.scenario import ScenarioError

_FUNCTIONS = {"sqrt": math.sqrt, "exp": math.exp, "log": math.log, "abs": abs,
              "min": min, "max": max, "pi": math.pi}


def _check_formula(text: str):
    """Parses a formula: numbers, + - * /, parentheses, the functions of
    _FUNCTIONS and the other parameters by their dotted names."""
    import ast

    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as e:
        raise ValueError(f"not an expression: {e.msg}") from None
    allowed = (ast.Expression, ast.BinOp, ast.UnaryOp, ast.Add, ast.Sub, ast.Mult, ast.Div,
               ast.USub, ast.UAdd, ast.Constant, ast.Name, ast.Attribute, ast.Load, ast.Call)
    for node in ast.walk(tree):
        if not isinstance(node, allowed):
            raise ValueError(f"not allowed in a formula: {type(node).__name__} (use numbers, "
                             f"+ - * /, {', '.join(_FUNCTIONS)} and parameter names)")
        if isinstance(node, (ast.Attribute, ast.Name)) and \
                getattr(node, "attr", getattr(node, "id", "")).startswith("__"):
            raise ValueError("not a parameter name: a name starting with '__'")
        if isinstance(node, ast.Constant) and not isinstance(node.value, (int, float)):
            raise ValueError(f"not a number: {node.value!r}")
        if isinstance(node, ast.Call) and not (isinstance(node.func, ast.Name)
                                               and node.func.id in _FUNCTIONS):
            raise ValueError("only the functions " + ", ".join(_FUNCTIONS) + " can be called")
    return compile(tree, "<formula>", "eval")


def _evaluate(p, values: dict, source):
    """A formula's value from the values of the parameters before it; ``p``
    is the parameter (its ``path`` and ``formula``)."""
    from types import SimpleNamespace

    root: dict = {}
    for path, value in values.items():
        node = root
        parts = path.split(".")
        for name in parts[:-1]:
            node = node.setdefault(name, {})
        if isinstance(node, dict):
            v = value[0] if isinstance(value, list) and len(value) == 1 else value
            node[parts[-1]] = v

    def wrap(d):
        return SimpleNamespace(**{k: wrap(v) if isinstance(v, dict) else v
                                  for k, v in d.items()}) if isinstance(d, dict) else d

    names = {k: wrap(v) for k, v in root.items()}
    try:
        value = eval(_check_formula(p.formula), {"__builtins__": {}, **_FUNCTIONS}, names)
    except Exception as e:
        raise ScenarioError(
            source, f"parameters.{p.path}.formula",
            f"{type(e).__name__}: {e} (a formula uses parameters listed before it)") from None
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value):
        raise ScenarioError(source, f"parameters.{p.path}.formula",
                            f"not a finite number: {value!r}")
    return float(value)
