"""Wires the whole scheme into one closed-loop Drake diagram.

    trajectory ─q_d,v_d,a_d─▶ admittance ─q_r,v_r,a_r─▶ controller ─τ─▶ saturation
        ─Sat(τ)─▶ [gravity compensation] ─τ_a─▶ plant
    plant state ─▶ observer ◀─ τ_a;  observer ─τ̂_ext─▶ admittance, controller
    controller e_v, saturation Δτ ─▶ compensator ─ξ─▶ controller

Every slot is chosen through :class:`DiagramConfig`, or replaced by a
LeafSystem a script passes in ``custom``. The port names are the contract:

=============  ==========================================  ===================
slot           inputs                                      outputs
=============  ==========================================  ===================
observer       ``x`` [2n], ``tau_applied`` [n]             ``tau_ext_hat`` [n]
admittance     ``q_d``, ``v_d``, ``a_d``, ``tau_ext_hat``  ``q_r``, ``v_r``,
               (the task-space form also ``x``)            ``a_r`` (task space
                                                           also ``f_hat``,
                                                           ``x_r``, ``x_d``,
                                                           ``sigma_min``)
controller     ``q_r``, ``v_r``, ``a_r``, ``x``,           ``tau``, ``e_v``
               ``tau_ext_hat``, ``xi``
compensator    ``e_v``, ``delta_tau``                      ``xi``
=============  ==========================================  ===================

Units: rad, rad/s, rad/s², N·m; x = [q, q̇]. A custom system may declare
only the inputs it needs among those listed.

With ``control_period`` h > 0 (the sampled-data model of Baxter's 1 kHz
loop) the controller, the momentum observer, the robot-side gravity
compensation and the task-space wrench estimate sample at t_k = k h and hold
between samples (see ``controller_base``), and the joint admittance, whose
τ̂_ext is then held, is solved in closed form per period; a custom controller
that is not a ControllerBase gets a zero-order hold on its ``tau`` instead.

:func:`build_diagram` runs one step per slot, each adding its systems and
naming the output ports later steps connect ("wires"); the loggers record
the wires the signal registry (``signals``) lists.
"""

import copy
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import (
    Context,
    Diagram,
    DiagramBuilder,
    LeafSystem,
    OutputPort,
    System,
)
from pydrake.systems.primitives import ConstantVectorSource, VectorLogSink, ZeroOrderHold

from drake_admittance.common.validation import choices, per_joint
from drake_admittance.controllers.adaptive_impedance import (
    AdaptiveImpedanceConfig,
    AdaptiveImpedanceController,
)
from drake_admittance.controllers.adaptive_nn import AdaptiveNNConfig, AdaptiveNNController
from drake_admittance.controllers.base import ControllerBase
from drake_admittance.controllers.computed_torque import (
    ComputedTorqueConfig,
    ComputedTorqueController,
)
from drake_admittance.controllers.pd_gravity import PdGravityConfig, PdGravityController
from drake_admittance.diagram.config_checks import check_build_arguments, validate_diagram_config
from drake_admittance.diagram.signals import logged_wires
from drake_admittance.plant.contact_force import RobotContactForce
from drake_admittance.plant.nominal_model import NominalModel
from drake_admittance.plant.robot_plant import (
    PlantConfig,
    PlantHandles,
    add_robot_plant,
    check_obstacle_clearance,
    joint_position_limits,
    make_nominal_plant,
)
from drake_admittance.systems.admittance import AdmittanceConfig, JointAdmittance
from drake_admittance.systems.external_torque import ExternalTorqueConfig, ExternalTorqueSource
from drake_admittance.systems.gravity_compensation import GravityCompensation
from drake_admittance.systems.momentum_observer import MomentumObserver, MomentumObserverConfig
from drake_admittance.systems.saturation import SaturationConfig, add_saturation
from drake_admittance.systems.saturation_compensator import (
    SaturationCompensator,
    SaturationCompensatorConfig,
)
from drake_admittance.systems.trajectory import SinusoidTrajectory, TrajectoryConfig
from drake_admittance.task_space.admittance import TaskSpaceAdmittanceConfig
from drake_admittance.task_space.chain import make_task_space_admittance


@dataclass
class GroundTruthObserver:
    """Use the true external torque (contact + applied) as τ̂_ext."""


@dataclass
class ZeroObserver:
    """τ̂_ext = 0: no external-torque information."""


ObserverConfig = MomentumObserverConfig | GroundTruthObserver | ZeroObserver
ControllerConfig = (
    AdaptiveNNConfig | AdaptiveImpedanceConfig | PdGravityConfig | ComputedTorqueConfig
)


@choices(observer_torque=("applied", "commanded"))
@dataclass
class DiagramConfig:
    """Everything the closed-loop diagram is built from."""

    # The simulated robot and its environment.
    plant: PlantConfig = field(default_factory=PlantConfig)
    # The controller's and observer's model; None: the simulated robot's
    # model without the obstacle (and with the same payload).
    nominal_plant: PlantConfig | None = None
    # The desired joint trajectory q_d(t).
    trajectory: TrajectoryConfig = field(default_factory=TrajectoryConfig)
    # The tracking controller.
    controller: ControllerConfig = field(default_factory=AdaptiveNNConfig)
    # The source of the external-torque estimate τ̂_ext.
    observer: ObserverConfig = field(default_factory=MomentumObserverConfig)
    # Which torque the observer is fed: "applied" (what the actuators
    # deliver, correct) or "commanded" (the controller's τ, to show why the
    # wiring matters).
    observer_torque: str = "applied"
    # None (the default): admittance off, q_r = q_d. AdmittanceConfig: joint
    # space; TaskSpaceAdmittanceConfig: Cartesian, at the end frame. (None,
    # because Drake's YAML dump leaves out an Optional field that is None, so
    # any other default could not round-trip through a written scenario.)
    admittance: AdmittanceConfig | TaskSpaceAdmittanceConfig | None = None
    # Actuator limits on the controller's command.
    saturation: SaturationConfig = field(default_factory=SaturationConfig)
    # None: compensator off, ξ = 0.
    compensator: SaturationCompensatorConfig | None = None
    # Robot-side gravity compensation: τ_a = Sat(τ) + G_nom(q).
    gravity_compensation: bool = True
    # None: no applied external torque (contact only).
    external_torque: ExternalTorqueConfig | None = None
    # Initial joint positions [rad] (empty: the robot's default q0) and
    # velocities [rad/s] (empty: zero).
    q0: list[float] = field(default_factory=list)
    # Initial joint velocities [rad/s]; empty: zero.
    v0: list[float] = field(default_factory=list)
    # Period of the signal logs [s].
    log_period: float = 0.005
    # Sampled-data controller [s] (Baxter's torque loop runs at 1 kHz:
    # 0.001). Every period the controller samples the plant state and
    # computes its command, held until the next sample; the momentum
    # observer holds its model terms and its estimate likewise (see
    # ControllerBase and MomentumObserver). A custom
    # controller that is not a ControllerBase gets a zero-order hold on its
    # τ. Zero: the controller acts in continuous time. The networks' weights
    # and every other controller state stay continuous states either way.
    control_period: float = 0.0

    def validate(self) -> None:
        """Checks every field of the configuration once (finiteness, choices,
        ranges, lengths per joint); raises ValueError naming the dotted field.
        The systems built from a validated config trust it."""
        validate_diagram_config(self)


@dataclass
class DiagramHandles:
    """The built diagram with a handle to every subsystem and log."""

    diagram: Diagram
    config: DiagramConfig
    plant: PlantHandles
    nominal: NominalModel
    # Every named subsystem: LeafSystems, and Diagrams of Drake primitives
    # (trajectory, gravity_compensation, the joint and task-space admittances).
    systems: dict[str, System]
    # One VectorLogSink per logged wire of the signal registry, by wire name
    # (``x``, ``q_d``, …; see ``signals.logged_wires``).
    loggers: dict[str, VectorLogSink]
    x0: np.ndarray

    @property
    def n(self) -> int:
        return self.plant.spec.num_joints

    def initialize(self, context: Context) -> None:
        """Sets the plant state to x0 and the momentum observer to p̂(0) = p(0)."""
        plant = self.plant.plant
        plant.SetPositionsAndVelocities(
            plant.GetMyMutableContextFromRoot(context), self.x0
        )
        observer = self.systems.get("observer")
        if isinstance(observer, MomentumObserver):
            observer.set_initial_momentum(observer.GetMyMutableContextFromRoot(context), self.x0)
        gravity = self.systems.get("gravity_compensation")
        if gravity is not None:
            gravity.initialize_sample(gravity.GetMyMutableContextFromRoot(context))
        controller = self.systems.get("controller")
        if isinstance(controller, ControllerBase):
            controller.initialize_sample(controller.GetMyMutableContextFromRoot(context))


SLOTS = ("observer", "admittance", "controller", "compensator")


@dataclass
class _Builder:
    """The diagram under construction: Drake's builder, the robot, the
    nominal model, the named subsystems so far and the named output ports
    ("wires") that later steps connect and the loggers record (see
    ``signals``)."""

    config: DiagramConfig
    custom: dict[str, LeafSystem]
    builder: DiagramBuilder
    plant: PlantHandles
    nominal: NominalModel
    limits: tuple[np.ndarray, np.ndarray]
    systems: dict[str, System] = field(default_factory=dict)
    wires: dict[str, OutputPort] = field(default_factory=dict)

    @property
    def n(self) -> int:
        return self.plant.spec.num_joints

    @property
    def direct(self) -> bool:
        """A discrete plant stepping with the sampled loop: it reads the
        controller's command at t_k as the controller computes it then
        (direct output; see controllers.base), not the one held from
        t_{k-1}."""
        period = self.config.control_period
        return period > 0 and self.config.plant.time_step == period

    def add(self, name: str, system: System) -> System:
        system.set_name(name)
        self.builder.AddSystem(system)
        self.systems[name] = system
        return system

    def add_slot(self, name: str, make) -> System | None:
        """The custom system of slot ``name`` if a script passed one, else
        ``make()`` (None: the slot stays empty)."""
        system = self.custom[name] if name in self.custom else make()
        return self.add(name, system) if system is not None else None

    def zeros(self, name: str) -> OutputPort:
        """The output of a constant zero source [n] named ``name``."""
        source = self.builder.AddNamedSystem(name, ConstantVectorSource(np.zeros(self.n)))
        return source.get_output_port()

    def connect_optional(self, wire: str, system: System, port: str | None = None) -> None:
        """Connects the wire to the system's input ``port`` (default: the
        wire's name), if the system declares that input."""
        port = port or wire
        if system.HasInputPort(port):
            self.builder.Connect(self.wires[wire], system.GetInputPort(port))


def build_diagram(config: DiagramConfig, custom: dict[str, LeafSystem] | None = None
                  ) -> DiagramHandles:
    """Builds the closed-loop diagram described by ``config``.

    ``custom`` may map "observer", "admittance", "controller" or
    "compensator" to a LeafSystem that takes that slot instead of the
    configured one (see the module docstring for the port contract). The
    config is never mutated; the handles keep a copy.
    """
    check_build_arguments(config, custom, DiagramConfig, SLOTS)
    config = copy.deepcopy(config)
    custom = dict(custom or {})
    config.validate()
    b = _start(config, custom)
    x0 = _initial_state(config, b)
    _add_trajectory(b)
    _add_external_torque(b)
    controller = _add_controller(b)
    _add_actuation(b)
    estimate_is_held = _add_observer(b)
    _add_admittance(b, controller, estimate_is_held)
    _add_compensator(b, controller)
    _add_contact_force(b)
    loggers = _add_loggers(b)
    diagram = b.builder.Build()
    diagram.set_name("admittance_control")
    _check_clearance(b, diagram, x0)
    return DiagramHandles(diagram=diagram, config=config, plant=b.plant, nominal=b.nominal,
                          systems=b.systems, loggers=loggers, x0=x0)


def _start(config: DiagramConfig, custom: dict[str, LeafSystem]) -> _Builder:
    """The robot plant in a new builder, and the nominal model (the
    controller's and observer's) with its joint position limits. Wires:
    ``x`` (the plant state) and ``tau_ext`` (the true external torque)."""
    builder = DiagramBuilder()
    plant = add_robot_plant(builder, config.plant)
    nominal_config = config.nominal_plant if config.nominal_plant is not None else config.plant
    nominal = NominalModel(make_nominal_plant(nominal_config), plant.spec)
    b = _Builder(config, custom, builder, plant, nominal,
                 joint_position_limits(nominal.plant, plant.spec))
    b.wires["x"] = plant.plant.get_state_output_port(plant.model_instance)
    b.wires["tau_ext"] = plant.tau_ext_output
    return b


def _initial_state(config: DiagramConfig, b: _Builder) -> np.ndarray:
    """x0 = [q0, v0]: the config's (q0 within the joint limits) or the
    robot's default posture at rest."""
    spec, n = b.plant.spec, b.n
    q0 = per_joint(config.q0, n, "q0") if config.q0 else np.array(spec.q0)
    lower, upper = b.limits
    for i, name in enumerate(spec.joint_names):
        if not lower[i] <= q0[i] <= upper[i]:
            raise ValueError(
                f"q0: joint {name} (q0[{i}]) = {q0[i]:g} rad is outside its limits "
                f"[{lower[i]:g}, {upper[i]:g}]"
            )
    v0 = per_joint(config.v0, n, "v0") if config.v0 else np.zeros(n)
    return np.concatenate([q0, v0])


def _add_trajectory(b: _Builder) -> None:
    """The desired trajectory. Wires: ``q_d``, ``v_d``, ``a_d``."""
    trajectory = b.add("trajectory", SinusoidTrajectory(b.n, b.config.trajectory))
    for name in ("q_d", "v_d", "a_d"):
        b.wires[name] = trajectory.GetOutputPort(name)


def _add_external_torque(b: _Builder) -> None:
    """The torque applied to the robot besides contact (zeros without one)."""
    if b.config.external_torque is not None:
        source = b.add("external_torque", ExternalTorqueSource(b.n, b.config.external_torque))
        b.builder.Connect(b.wires["x"], source.get_input_port())
        torque = source.get_output_port()
    else:
        torque = b.zeros("no_external_torque")
    b.builder.Connect(torque, b.plant.applied_torque_input)


def _add_controller(b: _Builder) -> System:
    """The controller slot; its inputs are connected by the later steps.
    Wires: ``tau_cmd`` (a custom controller's ``tau`` through a zero-order
    hold in the sampled-data variant; a ControllerBase holds its own),
    ``e_v`` and, if the controller has it, ``weights_norm``."""
    config = b.config
    controller = b.add_slot("controller", lambda: _make_controller(
        b.n, config.controller, b.nominal, b.limits, config.control_period, b.direct))
    tau_cmd = controller.GetOutputPort("tau")
    if config.control_period > 0 and not isinstance(controller, ControllerBase):
        hold = b.builder.AddNamedSystem(
            "control_hold", ZeroOrderHold(config.control_period, b.n))
        b.builder.Connect(tau_cmd, hold.get_input_port())
        tau_cmd = hold.get_output_port()
    b.wires["tau_cmd"] = tau_cmd
    b.wires["e_v"] = controller.GetOutputPort("e_v")
    if controller.HasOutputPort("weights_norm"):
        b.wires["weights_norm"] = controller.GetOutputPort("weights_norm")
    return controller


def _add_actuation(b: _Builder) -> None:
    """Saturation, then the robot-side gravity compensation (if on), into
    the plant's actuation. Wires: ``delta_tau``, ``tau_applied``."""
    saturation = add_saturation(b.builder, b.n, b.config.saturation)
    b.builder.Connect(b.wires["tau_cmd"], saturation.tau_input)
    b.wires["delta_tau"] = saturation.delta_tau_output
    tau_applied = saturation.tau_sat_output
    if b.config.gravity_compensation:
        # Direct: G(q_k) from the discrete plant's state at its step, unheld.
        gravity = b.add("gravity_compensation", GravityCompensation(
            b.nominal, sample_period=0.0 if b.direct else b.config.control_period))
        b.builder.Connect(tau_applied, gravity.GetInputPort("tau"))
        b.builder.Connect(b.wires["x"], gravity.GetInputPort("x"))
        tau_applied = gravity.GetOutputPort("tau_applied")
    b.wires["tau_applied"] = tau_applied
    b.builder.Connect(tau_applied, b.plant.plant.get_actuation_input_port(
        b.plant.model_instance))


def _add_observer(b: _Builder) -> bool:
    """The observer slot: a momentum observer fed the applied (or, to show
    why the wiring matters, the commanded) torque, the true external torque,
    or zeros. Wire: ``tau_ext_hat``. Returns whether the estimate is held
    over the control period (the sampled momentum observer's)."""
    config = b.config

    def make():
        if isinstance(config.observer, MomentumObserverConfig):
            return MomentumObserver(b.nominal, config.observer,
                                    sample_period=config.control_period,
                                    hold_applied_torque=b.direct)
        return None

    observer = b.add_slot("observer", make)
    if observer is not None:
        b.connect_optional("x", observer)
        torque = "tau_applied" if config.observer_torque == "applied" else "tau_cmd"
        b.connect_optional(torque, observer, "tau_applied")
        b.wires["tau_ext_hat"] = observer.GetOutputPort("tau_ext_hat")
    elif isinstance(config.observer, GroundTruthObserver):
        b.wires["tau_ext_hat"] = b.wires["tau_ext"]
    else:
        b.wires["tau_ext_hat"] = b.zeros("zero_observer")
    return (config.control_period > 0 and "observer" not in b.custom
            and isinstance(observer, MomentumObserver))


def _add_admittance(b: _Builder, controller: System, estimate_is_held: bool) -> None:
    """The admittance slot (joint or task space; none when it is off or the
    controller tracks q_d itself), and the controller's reference, state
    and estimate inputs. Wires: ``q_r``, ``v_r``, ``a_r`` (q_d, v_d, a_d
    without admittance) and the task-space form's ``f_hat``, ``x_r``,
    ``x_d``, ``sigma_min``. The joint admittance is solved per period in
    closed form when the estimate is held, as Drake's discrete-time
    ``LinearSystem`` when the plant steps with the sampled loop; the
    task-space form's eq. (8) too is that discrete ``LinearSystem`` then."""
    config = b.config
    period = config.control_period

    def make():
        if getattr(controller, "tracks_desired", False):
            return None
        if isinstance(config.admittance, TaskSpaceAdmittanceConfig):
            return make_task_space_admittance(
                b.nominal.plant, b.plant.spec.end_frame, config.admittance, b.limits,
                sample_period=period, discrete_time=b.direct and estimate_is_held)
        if config.admittance is not None:
            return JointAdmittance(b.n, config.admittance,
                                   sample_period=period if estimate_is_held else 0.0,
                                   discrete_time=b.direct)
        return None

    admittance = b.add_slot("admittance", make)
    if admittance is not None:
        for name in ("q_d", "v_d", "a_d", "tau_ext_hat", "x"):
            b.connect_optional(name, admittance)
        for name in ("q_r", "v_r", "a_r", "f_hat", "x_r", "x_d", "sigma_min"):
            if admittance.HasOutputPort(name):
                b.wires[name] = admittance.GetOutputPort(name)
    else:
        for reference, desired in (("q_r", "q_d"), ("v_r", "v_d"), ("a_r", "a_d")):
            b.wires[reference] = b.wires[desired]
    for name in ("q_r", "v_r", "a_r", "x", "tau_ext_hat"):
        b.connect_optional(name, controller)


def _add_compensator(b: _Builder, controller: System) -> None:
    """The saturation compensator slot, fed e_v and Δτ, into the
    controller's ξ (zeros when it is off). Wire: ``xi`` (with a
    compensator)."""
    config = b.config
    compensator = b.add_slot("compensator", lambda: (
        SaturationCompensator(b.n, config.compensator)
        if config.compensator is not None else None))
    if compensator is not None:
        b.connect_optional("e_v", compensator)
        if controller.HasOutputPort("tau_held"):
            _add_held_saturation(b, controller)
            b.connect_optional("delta_tau_held", compensator, "delta_tau")
        else:
            b.connect_optional("delta_tau", compensator)
        b.wires["xi"] = compensator.GetOutputPort("xi")
        xi = b.wires["xi"]
    else:
        xi = b.zeros("no_compensator")
    if controller.HasInputPort("xi"):
        b.builder.Connect(xi, controller.GetInputPort("xi"))


def _add_held_saturation(b: _Builder, controller: System) -> None:
    """With a direct-output controller, the compensator integrates Δτ of
    the held τ_k over each period, as with the held output: a second
    saturation stage on ``tau_held``. Wire: ``delta_tau_held``."""
    sub = DiagramBuilder()
    held = add_saturation(sub, b.n, b.config.saturation)
    sub.ExportInput(held.tau_input, "tau")
    sub.ExportOutput(held.delta_tau_output, "delta_tau")
    held_saturation = sub.Build()
    held_saturation.set_name("held_saturation")
    b.builder.AddSystem(held_saturation)
    b.builder.Connect(controller.GetOutputPort("tau_held"), held_saturation.GetInputPort("tau"))
    b.wires["delta_tau_held"] = held_saturation.GetOutputPort("delta_tau")


def _add_contact_force(b: _Builder) -> None:
    """With an obstacle, the net contact force on the robot. Wire:
    ``contact_force``."""
    if b.plant.obstacle_geometry is None:
        return
    plant = b.plant.plant
    contact = b.add("contact_force", RobotContactForce(plant))
    b.builder.Connect(plant.get_contact_results_output_port(), contact.get_input_port())
    b.wires["contact_force"] = contact.get_output_port()


def _add_loggers(b: _Builder) -> dict[str, VectorLogSink]:
    """One VectorLogSink per logged wire of the signal registry that this
    diagram has, keyed by wire. The loggers sit in one sub-diagram "logs"
    (an input port per wire), so the top-level diagram has fewer subsystems
    to loop and search over at every integrator step."""
    wires = [name for name in logged_wires() if name in b.wires]
    log_builder = DiagramBuilder()
    loggers = {}
    for name in wires:
        logger = VectorLogSink(b.wires[name].size(), b.config.log_period)
        logger.set_name(f"log_{name}")
        log_builder.AddSystem(logger)
        log_builder.ExportInput(logger.get_input_port(), name)
        loggers[name] = logger
    logs = log_builder.Build()
    logs.set_name("logs")
    b.builder.AddSystem(logs)
    for name in wires:
        b.builder.Connect(b.wires[name], logs.GetInputPort(name))
    return loggers


def _check_clearance(b: _Builder, diagram: Diagram, x0: np.ndarray) -> None:
    """With an obstacle, raises ValueError if it penetrates the robot at q0."""
    if b.plant.obstacle_geometry is None:
        return
    context = diagram.CreateDefaultContext()
    plant = b.plant.plant
    plant.SetPositions(plant.GetMyMutableContextFromRoot(context), x0[: b.n])
    check_obstacle_clearance(b.plant, context)


def _make_controller(n, config, nominal: NominalModel, limits, period: float,
                     direct: bool = False) -> LeafSystem:
    options = {"sample_period": period, "direct_output": direct}
    if isinstance(config, AdaptiveImpedanceConfig):
        return AdaptiveImpedanceController(n, config, limits, **options)
    if isinstance(config, AdaptiveNNConfig):
        return AdaptiveNNController(n, config, limits, **options)
    if isinstance(config, PdGravityConfig):
        return PdGravityController(n, config, nominal, **options)
    if isinstance(config, ComputedTorqueConfig):
        return ComputedTorqueController(n, config, nominal, **options)
    raise TypeError(f"controller: unknown controller type {type(config).__name__}")
