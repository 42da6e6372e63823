"""Scenario files: the whole closed-loop configuration plus how to simulate
it (:class:`~.scenario.Scenario`), loaded from YAML with Drake's typed
loader.

A scenario file is a YAML mapping from scenario names to scenarios::

    _base: &base              # keys starting with "_" are templates, not scenarios
      description: ...
      plant: {robot: baxter}
      controller: !AdaptiveNNConfig {K_v: [5, 6, 5, 4, 1, 1, 1]}
    my_scenario:
      <<: *base               # YAML merge key: a shallow copy of the template
      final_time: 20.0
    comparisons:              # reserved key: named lists of scenarios
      my_comparison:
        description: ...
        scenarios: [my_scenario, ...]

Each scenario is a :class:`Scenario`: the fields of :class:`DiagramConfig`
(flattened, so YAML merge keys, which are shallow, can override any
subsystem directly, and with the same defaults) plus ``description``,
``final_time``, ``transient``, ``simulator``, ``figures`` and
``plot_joints``. Typed unions take a YAML tag naming the class
(``!AdaptiveImpedanceConfig``); an untagged mapping means the union's first
alternative. Unknown keys are errors, and so are duplicate keys and keys
that are not strings.

The file is read defensively, before any YAML is constructed: at most
:data:`MAX_FILE_BYTES`, UTF-8 text, and a document whose aliases (``*name``)
and merge keys would expand to at most :data:`MAX_YAML_NODES` nodes, so a
hostile file cannot make the loader hang or exhaust memory.

``--scenario-text`` YAML is merged over a loaded scenario the Drake way,
``yaml_load_typed(data=text, defaults=loaded)``: scalars and lists replace,
mappings merge key by key; an untagged mapping for a union field whose
current variant is not the first alternative is an error (write the tag).

The resolved scenario is written with ``yaml_dump_typed`` under its name, so
the written file is itself a scenario file that reproduces the run.
"""


import copy
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_data, yaml_load_typed

from drake_admittance.common.resources import scenarios_dir
from drake_admittance.common.validation import check_fields
from drake_admittance.config.arguments import scenario_arguments
from drake_admittance.config.scenario import (
    COMPARISONS_KEY,
    DEFAULT_SCENARIO_FILE,
    MAX_FILE_BYTES,
    MAX_YAML_NODES,
    OVERRIDE_SOURCE,
    Comparison,
    Scenario,
    ScenarioError,
    _ComparisonsSection,
    expand_preset,
    resolve_robot_paths,
)
from drake_admittance.config.yaml_schema import SchemaError, check_yaml, scalar_problem


def _field_and_what(error: Exception) -> tuple[str, str]:
    """Splits a "field: what" message of the package's ValueErrors."""
    if isinstance(error, SchemaError):
        return error.path, error.what
    text = str(error)
    head, sep, tail = text.partition(": ")
    if sep and " " not in head:
        return head, tail
    return "", text


def scenario_error(source, name: str, error: Exception) -> ScenarioError:
    """A ScenarioError for ``error`` raised while loading or building scenario
    ``name``, its field prefixed with the scenario name."""
    field_name, what = _field_and_what(error)
    if name and not field_name.startswith(name):
        field_name = f"{name}.{field_name}" if field_name else name
    return ScenarioError(source, field_name, what)


def _sets(raw, field_name: str) -> bool:
    """Whether the override mapping ``raw`` sets the dotted field
    ``field_name``, or a list or scalar that holds it."""
    node = raw
    parts = [part.split("[")[0] for part in field_name.split(".")]
    if not parts[0]:
        return False
    for part in parts:
        if not isinstance(node, dict) or part not in node:
            return False
        node = node[part]
        if not isinstance(node, dict):
            return True
    return True


def _blame(source, name: str, raw_override, error: Exception) -> ScenarioError:
    """A ScenarioError for ``error`` of scenario ``name`` of file ``source``
    with the parsed override ``raw_override`` (or None) merged over it:
    blamed on ``--scenario-text`` when the override sets the field, else on
    the file."""
    if raw_override:
        field_name, what = _field_and_what(error)
        if _sets(raw_override, field_name):
            return ScenarioError(OVERRIDE_SOURCE, field_name, what)
    return scenario_error(source, name, error)


def build_error(source, name: str, override: str, error: Exception) -> ScenarioError:
    """A ScenarioError for ``error`` raised while building scenario ``name``
    of file ``source`` with ``override`` (``--scenario-text``, already
    loaded once) merged over it; see :func:`_blame`."""
    raw = None
    if override and override.strip():
        raw = _load_raw(read_text(override, OVERRIDE_SOURCE), OVERRIDE_SOURCE)
    return _blame(source, name, raw if isinstance(raw, dict) else None, error)


@dataclass
class ScenarioFile:
    """A parsed scenario file: its scenario names (in file order) and
    comparisons. :meth:`load` types one scenario."""

    path: Path
    text: str
    names: list[str]
    descriptions: dict[str, str]
    comparisons: dict[str, Comparison]
    _raw: dict = field(repr=False, default_factory=dict)

    @property
    def source(self) -> str:
        return str(self.path)

    def default_name(self) -> str:
        """The scenario named like the file (stem), else the first one."""
        return self.path.stem if self.path.stem in self.names else self.names[0]

    def require_name(self, name: str, option: str = "--scenario-name") -> None:
        if name not in self.names:
            raise ScenarioError(
                self.source, option,
                f"unknown scenario '{name}'; valid: {', '.join(self.names)}",
            )

    def require_comparison(self, name: str, option: str = "--comparison") -> Comparison:
        if name not in self.comparisons:
            valid = ", ".join(self.comparisons) or "(none in this file)"
            raise ScenarioError(
                self.source, option, f"unknown comparison '{name}'; valid: {valid}"
            )
        return self.comparisons[name]

    def load(self, name: str | None = None, override: str = "") -> Scenario:
        """Returns scenario ``name`` (default: :meth:`default_name`) with the
        YAML mapping ``override`` (``--scenario-text``) merged over it (see
        :func:`apply_override`), validated once. An error names the file, or
        ``--scenario-text`` when the override sets the field."""
        name = self.default_name() if name is None else name
        self.require_name(name)
        try:
            check_yaml(self._raw[name], Scenario, name)
            scenario = yaml_load_typed(schema=Scenario, data=self.text, child_name=name)
            expand_preset(scenario)
            resolve_robot_paths(scenario, self.path.parent)
        except (SchemaError, ValueError, RuntimeError) as e:
            raise scenario_error(self.source, name, e) from None
        if not (override and override.strip()):
            try:
                scenario.validate()
            except ValueError as e:
                raise scenario_error(self.source, name, e) from None
            return scenario
        merged, raw_override = _merge(scenario, override, OVERRIDE_SOURCE)
        try:
            merged.validate()
        except ValueError as e:
            # A field the override does not set, broken by one it does (the
            # file's transient past the override's final_time), is the
            # override's error too: blame the file only if it is bad alone.
            error = _blame(self.source, name, raw_override, e)
            if error.source == self.source:
                try:
                    scenario.validate()
                except ValueError:
                    raise error from None
                error = ScenarioError(OVERRIDE_SOURCE, *_field_and_what(e))
            raise error from None
        return merged


# libyaml's composer where PyYAML has it (the same nodes, ~10 times faster).
_COMPOSER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_MERGE_TAG = "tag:yaml.org,2002:merge"
_STR_TAG = "tag:yaml.org,2002:str"


def _check_nodes(root: yaml.Node, source: str) -> None:
    """Checks the composed (not yet constructed) document: its expanded size
    (aliases and merge keys count each time they are used, computed once per
    distinct node), duplicate keys and keys that are not strings. Raises
    ScenarioError naming the dotted field and the line."""

    def too_big(path: str) -> ScenarioError:
        return ScenarioError(
            source, path, f"the YAML expands to more than {MAX_YAML_NODES} nodes "
            "(aliases and merge keys included); refusing to load it")

    sizes: dict[int, int] = {}
    active: set[int] = set()
    # An explicit stack, not recursion: a document may nest deeply.
    stack: list[tuple[yaml.Node, str, list | None]] = [(root, "", None)]
    while stack:
        node, path, children = stack.pop()
        key = id(node)
        if children is not None:  # every child is sized
            active.discard(key)
            sizes[key] = 1 + sum(sizes[id(child)] for child, _ in children)
            if sizes[key] > MAX_YAML_NODES:
                raise too_big(path)
            continue
        if key in sizes:
            continue
        if key in active:
            raise ScenarioError(source, path, "a YAML alias refers to a node that contains it")
        active.add(key)
        if len(active) + len(sizes) > MAX_YAML_NODES:
            raise too_big(path)
        if isinstance(node, yaml.MappingNode):
            _check_keys(node, path, source)
        elif isinstance(node, yaml.ScalarNode) and (why := scalar_problem(node.tag, node.value)):
            raise ScenarioError(source, path, why)
        children = _node_children(node, path)
        stack.append((node, path, children))
        for child, child_path in reversed(children):
            if id(child) not in sizes:
                stack.append((child, child_path, None))


def _node_children(node: yaml.Node, path: str) -> list[tuple[yaml.Node, str]]:
    if isinstance(node, yaml.SequenceNode):
        return [(child, f"{path}[{i}]") for i, child in enumerate(node.value)]
    if isinstance(node, yaml.MappingNode):
        children = []
        for key_node, value_node in node.value:
            name = key_node.value if isinstance(key_node, yaml.ScalarNode) else "?"
            children.append((key_node, path))
            children.append((value_node, f"{path}.{name}" if path else str(name)))
        return children
    return []


def _check_keys(node: yaml.MappingNode, path: str, source: str) -> None:
    seen: dict[str, str] = {}
    for key_node, _ in node.value:
        mark = key_node.start_mark
        line = mark.line + 1
        where = f"line {line}, column {mark.column + 1}"
        if key_node.tag == _MERGE_TAG:
            name = "<<"
        elif isinstance(key_node, yaml.ScalarNode) and key_node.tag == _STR_TAG:
            name = key_node.value
        else:
            kind = {"tag:yaml.org,2002:int": "an integer", "tag:yaml.org,2002:null": "null",
                    "tag:yaml.org,2002:float": "a number", "tag:yaml.org,2002:bool": "a boolean",
                    }.get(key_node.tag, "not a plain string")
            text = key_node.value if isinstance(key_node, yaml.ScalarNode) else "..."
            raise ScenarioError(
                source, path, f"key {text!r} ({where}) is {kind}; scenario names and "
                "field names must be strings")
        if name in seen:
            raise ScenarioError(
                source, f"{path}.{name}" if path else name,
                f"duplicate key '{name}' ({seen[name]} and {where})")
        seen[name] = where


def read_text(data: bytes | str, source: str) -> str:
    """``data`` (a file's bytes, or an option's text) as checked text:
    at most MAX_FILE_BYTES of UTF-8 without NUL characters."""
    if isinstance(data, str):
        try:
            data = data.encode("utf-8")
        except UnicodeEncodeError:
            raise ScenarioError(source, "", "is not valid UTF-8 text") from None
    if len(data) > MAX_FILE_BYTES:
        raise ScenarioError(
            source, "", f"is larger than {MAX_FILE_BYTES} bytes; refusing to load it")
    if b"\0" in data:
        raise ScenarioError(source, "", "is not a text file (it holds NUL bytes)")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ScenarioError(
            source, "", f"is not UTF-8 text (byte 0x{data[e.start]:02x} at offset {e.start})"
        ) from None


def check_document(text: str, source: str) -> None:
    """The guards of every YAML text this package reads (scenario files,
    ``--scenario-text``, sweep specs), before anything is constructed:
    :func:`_check_nodes` on the composed document. Raises ScenarioError,
    also for YAML syntax errors and nesting too deep to compose."""
    try:
        try:
            root = yaml.compose(text, Loader=_COMPOSER)
        except yaml.YAMLError:
            # PyYAML's own parser, which yaml_load_data uses, words and places
            # syntax errors better (libyaml reports many at the end of input).
            root = yaml.compose(text, Loader=yaml.SafeLoader)
    except RecursionError:
        raise ScenarioError(source, "", "the YAML is nested too deeply") from None
    except yaml.YAMLError as e:
        raise _syntax_error(source, e) from None
    if root is not None:
        _check_nodes(root, source)


def _syntax_error(source: str, e: yaml.YAMLError) -> ScenarioError:
    mark = getattr(e, "problem_mark", None)
    where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    problem = getattr(e, "problem", None) or str(e).splitlines()[0]
    return ScenarioError(source, where, f"YAML syntax error: {problem}")


def _load_raw(text: str, source: str):
    """The untyped YAML of ``text`` (``yaml_load_data``), once the document
    has passed :func:`check_document`."""
    check_document(text, source)
    try:
        return yaml_load_data(text)
    except RecursionError:
        raise ScenarioError(source, "", "the YAML is nested too deeply") from None
    except yaml.YAMLError as e:
        raise _syntax_error(source, e) from None


def read_scenario_file(path: str | Path) -> ScenarioFile:
    """Parses a scenario file (untyped) and its comparisons.

    Raises ScenarioError for a missing file, YAML errors, a root that is not
    a mapping, an entry that is not a mapping, and bad comparisons."""
    path = Path(path)
    source = str(path)
    try:
        with path.open("rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise ScenarioError(source, "", f"cannot read scenario file: {e.strerror}") from None
    text = read_text(data, source)
    raw = _load_raw(text, source)
    if not isinstance(raw, dict):
        raise ScenarioError(source, "", "a scenario file must be a mapping of names to scenarios")
    names = [k for k in raw if k != COMPARISONS_KEY]
    for name in names:
        if not isinstance(raw[name], dict):
            raise ScenarioError(source, str(name), "a scenario must be a mapping")
    if not names:
        raise ScenarioError(source, "", "the file holds no scenario")
    comparisons: dict[str, Comparison] = {}
    if COMPARISONS_KEY in raw:
        section = {COMPARISONS_KEY: raw[COMPARISONS_KEY]}
        try:
            check_yaml(section, _ComparisonsSection)
            comparisons = yaml_load_typed(
                schema=_ComparisonsSection, data=text, allow_yaml_with_no_schema=True
            ).comparisons
        except (SchemaError, RuntimeError) as e:
            raise scenario_error(source, "", e) from None
        for cname, comparison in comparisons.items():
            where = f"{COMPARISONS_KEY}.{cname}"
            if not comparison.scenarios:
                raise ScenarioError(source, f"{where}.scenarios", "lists no scenario")
            for i, member in enumerate(comparison.scenarios):
                if member not in names:
                    raise ScenarioError(
                        source, f"{where}.scenarios[{i}]",
                        f"unknown scenario '{member}'; valid: {', '.join(names)}",
                    )
            if len(set(comparison.scenarios)) != len(comparison.scenarios):
                raise ScenarioError(source, f"{where}.scenarios", "lists a scenario twice")
            try:
                check_fields(comparison, where)
            except ValueError as e:
                raise scenario_error(source, "", e) from None
    descriptions = {
        name: str(raw[name].get("description", "")) for name in names
    }
    return ScenarioFile(
        path=path, text=text, names=names, descriptions=descriptions,
        comparisons=comparisons, _raw=raw,
    )


def apply_override(scenario: Scenario, text: str, name: str = "",
                   source: str = OVERRIDE_SOURCE) -> Scenario:
    """Returns ``scenario`` with the YAML mapping ``text`` merged over it
    (Drake's ``defaults=`` convention), validated; ``scenario`` is unchanged.
    Empty text returns a copy."""
    if not text or not text.strip():
        return copy.deepcopy(scenario)
    merged, _ = _merge(scenario, text, source)
    try:
        merged.validate()
    except ValueError as e:
        field_name, what = _field_and_what(e)
        raise ScenarioError(source, field_name, what) from None
    return merged


def _merge(scenario: Scenario, text: str, source: str) -> tuple[Scenario, dict]:
    """``scenario`` with the YAML mapping ``text`` merged over it, not yet
    validated, and the parsed mapping."""
    text = read_text(text, source)
    raw = _load_raw(text, source)
    if not isinstance(raw, dict):
        raise ScenarioError(source, "", "must be a YAML mapping, e.g. '{final_time: 0.5}'")
    try:
        check_yaml(raw, Scenario, "", current=scenario)
        merged = yaml_load_typed(schema=Scenario, data=text, defaults=scenario)
        expand_preset(merged)
        resolve_robot_paths(merged, None)
    except (SchemaError, ValueError, RuntimeError) as e:
        field_name, what = _field_and_what(e)
        raise ScenarioError(source, field_name, what) from None
    return merged, raw


def _dump(scenario: Scenario, name: str) -> str:
    text = yaml_dump_typed(scenario, schema=Scenario, child_name=name)
    # A shipped robot's name is the str alternative of plant.robot's union,
    # which Drake writes with an explicit tag; a plain name loads the same.
    return re.sub(r"^(\s*robot: )!!str '([A-Za-z0-9_]+)'$", r"\1\2", text, flags=re.M)


def dump_scenario(scenario: Scenario, name: str) -> str:
    """The scenario as a one-entry scenario file (``name: {...}``).

    Raises RuntimeError if reloading the text would not give the same
    scenario (it would then not reproduce the run)."""
    text = _dump(scenario, name)
    reloaded = yaml_load_typed(schema=Scenario, data=text, child_name=name)
    again = _dump(reloaded, name)
    if again != text:
        raise RuntimeError(f"scenario '{name}' does not round-trip through YAML")
    return text


def load_scenario(path: str | Path, name: str | None = None,
                  override: str | Mapping = "") -> tuple[str, Scenario]:
    """Loads scenario ``name`` of file ``path`` (a path, or a shipped file's
    name such as ``"baxter_admittance"``) and merges ``override`` over it:
    YAML text (``"{final_time: 0.5}"``) or a mapping of plain values
    (``{"final_time": 0.5}``; a union's alternative needs its tag, so text).
    Returns (name, scenario). TypeError or ValueError names a bad argument,
    ScenarioError a bad field."""
    path, name, override = scenario_arguments(path, name, override)
    scenario_file = read_scenario_file(resolve_scenario_path(path))
    name = scenario_file.default_name() if name is None else name
    return name, scenario_file.load(name, override)


def shipped_scenario_files() -> list[Path]:
    """The shipped scenario files, sorted by name."""
    return sorted(scenarios_dir().glob("*.yaml"))


def shipped_scenario_file(name: str) -> Path | None:
    """The shipped scenario file that defines scenario ``name``, or None."""
    for path in shipped_scenario_files():
        if name in read_scenario_file(path).names:
            return path
    return None


def resolve_scenario_path(arg: str | None) -> Path:
    """An existing file path, else a shipped file named ``arg`` (with or
    without ``.yaml``); None gives the default shipped file.

    Raises ScenarioError naming the argument when neither exists."""
    if arg is None:
        return scenarios_dir() / DEFAULT_SCENARIO_FILE
    path = Path(arg)
    if path.is_file():
        return path
    shipped = scenarios_dir() / (arg if arg.endswith(".yaml") else f"{arg}.yaml")
    if path.parent == Path(".") and shipped.is_file():
        return shipped
    names = ", ".join(p.name for p in shipped_scenario_files())
    raise ScenarioError(arg, "", f"no such file, nor a shipped scenario file ({names})")
