"""Scenarios: the whole closed-loop configuration plus how to simulate it
(:class:`Scenario`), its presets and the error type of bad scenario input.
Reading and writing scenario files: :mod:`.scenario_file`."""


import copy
import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from pydrake.systems.analysis import GetIntegrationSchemes, SimulatorConfig

from drake_admittance.common.validation import choices, register_choices
from drake_admittance.diagram.build import DiagramConfig
from drake_admittance.diagram.simulate import default_simulator_config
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
