"""Scenarios: the whole closed-loop configuration plus how to simulate it,
loaded from YAML with Drake's typed loader.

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
import dataclasses
import re
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_data, yaml_load_typed
from pydrake.systems.analysis import GetIntegrationSchemes, SimulatorConfig

from drake_admittance.common.resources import scenarios_dir
from drake_admittance.common.validation import check_fields, choices, register_choices
from drake_admittance.diagram.build import DiagramConfig
from drake_admittance.diagram.simulate import default_simulator_config
from drake_admittance.experiment.yaml_schema import SchemaError, check_yaml
from drake_admittance.plant.robot_model import resolve_description
from drake_admittance.plant.robot_plant import robot_spec

# The figures a scenario can ask for (see plotting.FIGURES for what each is).
FIGURE_KINDS = (
    "joint_tracking",
    "ee_tracking",
    "tracking_error",
    "control_input",
    "reference",
    "observer",
    "contact_torque",
    "contact_force",
    "hand_path",
)
DEFAULT_SCENARIO_FILE = "baxter_admittance.yaml"
COMPARISONS_KEY = "comparisons"
# Named sets of fields a scenario's ``preset`` sets (see expand_preset).
PRESETS = ("study",)
OVERRIDE_SOURCE = "--scenario-text"
# A scenario file (or --scenario-text) longer than this is refused unread.
MAX_FILE_BYTES = 1 << 20
# Most YAML nodes a document may hold once its aliases and merge keys are
# expanded (the shipped files hold fewer than a thousand).
MAX_YAML_NODES = 20_000
# Longest simulated duration and latest start time [s]: far beyond any
# experiment, and small enough for the simulator's time (a double) to
# resolve its steps.
MAX_FINAL_TIME = 1.0e6
# Most log samples per signal, (final_time − start_time) / log_period: the
# logs of a Baxter run then take about 0.5 GB.
MAX_LOG_SAMPLES = 1_000_000

register_choices(SimulatorConfig, integration_scheme=GetIntegrationSchemes())


@choices(figures=FIGURE_KINDS)
@dataclass
class Scenario(DiagramConfig):
    """One closed-loop run: the DiagramConfig fields, with DiagramConfig's
    defaults, plus the run settings."""

    # One line saying what the scenario shows.
    description: str = ""
    # Simulated until this time [s] (after simulator.start_time).
    final_time: float = 10.0
    # Metrics skip t < transient [s].
    transient: float = 0.0
    # Integrator settings (default: error-controlled runge_kutta3, accuracy
    # 1e-4, max step 0.01 s).
    simulator: SimulatorConfig = field(default_factory=default_simulator_config)
    # Figures written with the results (FIGURE_KINDS); empty: a default set
    # chosen from the configuration (see plotting.default_figures).
    figures: list[str] = field(default_factory=list)
    # Joints shown in per-joint figures (0-based); empty: all joints.
    plot_joints: list[int] = field(default_factory=list)
    # "" or a name in PRESETS: fields the loader sets, then records expanded
    # (see expand_preset); "study" is the opt-in fast mode for studies.
    preset: str = ""

    def diagram_config(self) -> DiagramConfig:
        """A DiagramConfig with (deep copies of) this scenario's fields."""
        return DiagramConfig(
            **{
                f.name: copy.deepcopy(getattr(self, f.name))
                for f in dataclasses.fields(DiagramConfig)
            }
        )

    @property
    def num_joints(self) -> int:
        return robot_spec(self.plant.robot).num_joints

    def check(self, n: int, where: str) -> None:
        """The run settings (DiagramConfig.validate calls it after the
        subsystem-independent checks; see ``common.validation``)."""
        start = self.simulator.start_time
        if not 0 <= start <= MAX_FINAL_TIME:
            raise ValueError(
                f"simulator.start_time: must be in [0, {MAX_FINAL_TIME:g}] s, got {start}")
        if not start < self.final_time <= start + MAX_FINAL_TIME:
            raise ValueError(
                f"final_time: must be > simulator.start_time ({start}) and at most "
                f"{MAX_FINAL_TIME:g} s after it, got {self.final_time}")
        duration = self.final_time - start
        if not start <= self.transient < self.final_time:
            raise ValueError(
                f"transient: must be in [simulator.start_time, final_time) = "
                f"[{start}, {self.final_time}), got {self.transient}")
        if not 0 < self.log_period <= duration / 2:
            raise ValueError(
                f"log_period: must be > 0 and at most half the simulated duration "
                f"({duration:g} s), so that the logs hold 3 samples or more, "
                f"got {self.log_period}")
        if duration / self.log_period > MAX_LOG_SAMPLES:
            raise ValueError(
                f"log_period: gives more than {MAX_LOG_SAMPLES:g} log samples over "
                f"{duration:g} s, got {self.log_period}")
        if self.control_period > duration / 2:
            raise ValueError(
                f"control_period: must be at most half the simulated duration "
                f"({duration:g} s), got {self.control_period}")
        for name in ("accuracy", "max_step_size"):
            value = getattr(self.simulator, name)
            if not value > 0:
                raise ValueError(f"simulator.{name}: must be > 0, got {value}")
        if not self.simulator.target_realtime_rate >= 0:
            raise ValueError(
                f"simulator.target_realtime_rate: must be >= 0, got "
                f"{self.simulator.target_realtime_rate}")
        validate_joints(self.plot_joints, n, "plot_joints")


@choices(figures=FIGURE_KINDS)
@dataclass
class Comparison:
    """A named set of scenarios of one file, run side by side by ``compare``."""

    # One line saying what the comparison shows.
    description: str = ""
    # Names of scenarios in the same file (at least one, each once).
    scenarios: list[str] = field(default_factory=list)
    # Overlaid figures (FIGURE_KINDS); empty: a default set.
    figures: list[str] = field(default_factory=list)
    # Joints shown in the overlaid figures (0-based); empty: all joints.
    plot_joints: list[int] = field(default_factory=list)


@dataclass
class _ComparisonsSection:
    comparisons: dict[str, Comparison] = field(default_factory=dict)


def expand_preset(scenario: Scenario) -> Scenario:
    """Sets the fields of ``scenario.preset`` in place and clears it, so the
    scenario (and the scenario.yaml written with a run) holds them
    explicitly. Returns the scenario.

    ``study`` (docs/study_mode.md): the sampled controller's networks
    updated per period exactly (``controller.weight_update: per_period``, for
    the NN controllers), a discrete-time plant at the control period
    (``plant.time_step = control_period``, Drake's SAP solver) and the
    momentum observer's Ḋ q̇ from successive samples
    (``observer.coriolis_transpose: sample_difference``), and with the
    task-space admittance the differential IK's QP optimum in closed form
    where no limit is active (``admittance.ik_solver: interior_closed_form``).
    It needs ``control_period`` > 0. A preset overrides those fields' values
    in the same scenario."""
    if not scenario.preset:
        return scenario
    if scenario.preset not in PRESETS:
        raise ValueError(
            f"preset: unknown preset '{scenario.preset}'; valid: {', '.join(PRESETS)}")
    if not scenario.control_period > 0:
        raise ValueError(
            f"preset: study needs a sampled controller (control_period > 0), got "
            f"control_period = {scenario.control_period:g}")
    controller = getattr(scenario.controller, "nn", scenario.controller)
    if hasattr(controller, "weight_update"):
        controller.weight_update = "per_period"
    scenario.plant.time_step = scenario.control_period
    if hasattr(scenario.observer, "coriolis_transpose"):
        scenario.observer.coriolis_transpose = "sample_difference"
    if hasattr(scenario.admittance, "ik_solver"):
        scenario.admittance.ik_solver = "interior_closed_form"
    scenario.preset = ""
    return scenario


def resolve_robot_paths(scenario: DiagramConfig, base_dir: str | Path | None) -> None:
    """Makes the relative model file and package folders of
    ``plant.robot`` and ``nominal_plant.robot`` (a RobotDescription)
    absolute against ``base_dir`` (None: the current directory), in place:
    a scenario file's paths are relative to the file."""
    for plant in (scenario.plant, scenario.nominal_plant):
        if plant is not None and not isinstance(plant.robot, str):
            plant.robot = resolve_description(plant.robot, base_dir)


def validate_joints(joints: list[int], n: int, where: str) -> None:
    for i, j in enumerate(joints):
        if not 0 <= j < n:
            raise ValueError(f"{where}[{i}]: joint index must be in [0, {n}), got {j}")


class ScenarioError(ValueError):
    """Bad scenario input: ``source`` (a file or --scenario-text), the dotted
    ``field`` (may be empty) and what is wrong."""

    def __init__(self, source: str, field: str, what: str):
        self.source = str(source)
        self.field = field
        self.what = what
        parts = [self.source] + ([field] if field else []) + [what]
        super().__init__(": ".join(parts))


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
                  override: str = "") -> tuple[str, Scenario]:
    """Loads scenario ``name`` of file ``path`` (a path, or a shipped file's
    name such as ``"baxter_admittance"``) and merges ``override`` over it.
    Returns (name, scenario)."""
    scenario_file = read_scenario_file(resolve_scenario_path(str(path)))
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
