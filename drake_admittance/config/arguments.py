"""The arguments of the public loaders checked: TypeError or ValueError
naming the argument, before anything is read."""

from __future__ import annotations

import os
from collections.abc import Mapping


def override_text(override, argument: str = "override") -> str:
    """An override as YAML text: text as given (``"{final_time: 0.5}"``), a
    mapping (``{"final_time": 0.5}``) dumped as YAML. A mapping of plain
    values only (numbers, strings, booleans, None, lists and mappings of
    them); selecting a union's alternative needs its tag, so text."""
    import yaml

    if override is None:
        return ""
    if isinstance(override, str):
        return override
    if isinstance(override, Mapping):
        try:
            return yaml.safe_dump(dict(override), default_flow_style=True)
        except yaml.YAMLError as e:
            raise TypeError(f"{argument}: a mapping of plain YAML values (numbers, strings, "
                            f"lists, mappings), got one holding {str(e)[:80]}") from None
    raise TypeError(f"{argument}: expected YAML text or a mapping, got "
                    f"{type(override).__name__}")


def scenario_arguments(path, name, override) -> tuple[str, str | None, str]:
    """``load_scenario``'s arguments checked: ``path`` a path or a shipped
    file's name, ``name`` a scenario name or None, ``override`` text or a
    mapping (see :func:`override_text`)."""
    if isinstance(path, bool) or not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path: expected a scenario file path or a shipped file's name, got "
                        f"{type(path).__name__}")
    path = os.fspath(path)
    if not isinstance(path, str) or not path:
        raise ValueError(f"path: must name a scenario file, got {path!r}")
    if name is not None and not isinstance(name, str):
        raise TypeError(f"name: expected a scenario name (str) or None, got "
                        f"{type(name).__name__}")
    return path, name, override_text(override)
