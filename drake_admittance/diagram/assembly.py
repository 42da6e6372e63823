"""The steps of :func:`drake_admittance.diagram.build.build_diagram`: the
diagram under construction (:class:`_Builder`) and each subsystem added and
wired to it (trajectory, external torque, controller, actuation, observer,
admittance, compensator, contact force, loggers). The same steps build the
diagram of K members (``ensemble.diagram.build_ensemble``): each slot's
system comes from ``member_systems``, every joint-wide wire K n wide."""

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pydrake.systems.framework import (
    DiagramBuilder,
    InputPort,
    LeafSystem,
    OutputPort,
    System,
)
from pydrake.systems.primitives import ConstantVectorSource, VectorLogSink, ZeroOrderHold

from drake_admittance.diagram import member_systems as slots
from drake_admittance.diagram.realism import (
    add_actuation_delay,
    add_joint_friction,
    add_position_sensors,
    add_torque_sensor,
)
from drake_admittance.diagram.signals import logged_wires
from drake_admittance.plant.contact_force import RobotContactForce
from drake_admittance.systems.momentum_observer import MomentumObserverConfig
from drake_admittance.systems.saturation import add_saturation
from drake_admittance.task_space.admittance import TaskSpaceAdmittanceConfig
from drake_admittance.task_space.chain import make_task_space_admittance


@dataclass
class GroundTruthObserver:
    """Use the true external torque (contact + applied) as τ̂_ext."""


@dataclass
class ZeroObserver:
    """τ̂_ext = 0: no external-torque information."""


@dataclass
class _Builder:
    """The diagram under construction: the builder (a ``NestingBuilder``
    over Drake's, see ``diagram.nesting``), the robot, the
    nominal model, the named subsystems so far and the named output ports
    ("wires") that later steps connect and the loggers record (see
    ``signals``).

    One run has one member; an ensemble has K (``members``, their
    DiagramConfigs, which share the structure of ``config`` = members[0]),
    and every joint-wide wire is K n wide, member-major (see
    ``member_systems``): ``plant`` is then the ensemble plant, ``nominal``
    the K-member nominal model and ``limits`` one (lower, upper) per member."""

    config: Any  # the DiagramConfig being built (members[0] of an ensemble)
    custom: dict[str, LeafSystem]
    builder: Any  # NestingBuilder: DiagramBuilder's AddSystem … Build
    plant: Any  # PlantHandles, or the ensemble plant's EnsemblePlant
    nominal: Any  # NominalModel, or the K-member EnsembleNominalModel
    limits: Any  # (lower, upper), or a list of one per member
    # The plant's actuation input (every member's).
    actuation_input: InputPort
    members: list = field(default_factory=list)  # empty: [config]
    systems: dict[str, System] = field(default_factory=dict)
    wires: dict[str, OutputPort] = field(default_factory=dict)
    # Measured signals that replace a wire at the controller side's inputs
    # (see diagram.realism).
    measured: dict[str, OutputPort] = field(default_factory=dict)

    def __post_init__(self):
        if not self.members:
            self.members = [self.config]

    @property
    def n(self) -> int:
        return self.plant.spec.num_joints

    @property
    def num_members(self) -> int:
        return len(self.members)

    @property
    def width(self) -> int:
        """The width of a joint-wide wire: K n."""
        return self.num_members * self.n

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
        """The output of a constant zero source [K n] named ``name``."""
        source = self.builder.AddNamedSystem(name, ConstantVectorSource(np.zeros(self.width)))
        return source.get_output_port()

    def connect_optional(self, wire: str, system: System, port: str | None = None) -> None:
        """Connects the wire to the system's input ``port`` (default: the
        wire's name), if the system declares that input."""
        port = port or wire
        if system.HasInputPort(port):
            self.builder.Connect(self.measured.get(wire, self.wires[wire]),
                                 system.GetInputPort(port))


def _add_trajectory(b: _Builder) -> None:
    """The desired trajectory. Wires: ``q_d``, ``v_d``, ``a_d``."""
    trajectory = b.add("trajectory", slots.trajectory_system(b))
    for name in ("q_d", "v_d", "a_d"):
        b.wires[name] = trajectory.GetOutputPort(name)


def _add_external_torque(b: _Builder) -> None:
    """The torque applied to the robot besides contact (zeros without one)."""
    if b.config.external_torque is not None:
        source = b.add("external_torque", slots.external_torque_system(b))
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
    controller = b.add_slot("controller", lambda: slots.controller_system(b))
    tau_cmd = controller.GetOutputPort("tau")
    if config.control_period > 0 and not slots.holds_its_output(controller):
        hold = b.builder.AddNamedSystem(
            "control_hold", ZeroOrderHold(config.control_period, b.width))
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
    saturation = add_saturation(b.builder, b.width, slots.saturation_config(b))
    b.builder.Connect(b.wires["tau_cmd"], saturation.tau_input)
    b.wires["delta_tau"] = saturation.delta_tau_output
    tau_applied = saturation.tau_sat_output
    if b.config.gravity_compensation:
        # Direct: G(q_k) from the discrete plant's state at its step, unheld.
        gravity = b.add("gravity_compensation", slots.gravity_system(
            b, sample_period=0.0 if b.direct else b.config.control_period))
        b.builder.Connect(tau_applied, gravity.GetInputPort("tau"))
        b.builder.Connect(b.measured.get("x", b.wires["x"]), gravity.GetInputPort("x"))
        tau_applied = gravity.GetOutputPort("tau_applied")
    tau_applied = add_actuation_delay(b, tau_applied)
    b.wires["tau_applied"] = tau_applied
    b.builder.Connect(tau_applied, b.actuation_input)
    add_torque_sensor(b)


def _add_observer(b: _Builder) -> bool:
    """The observer slot: a momentum observer fed the applied (or, to show
    why the wiring matters, the commanded) torque, the true external torque,
    or zeros. Wire: ``tau_ext_hat``. Returns whether the estimate is held
    over the control period (the sampled momentum observer's)."""
    config = b.config

    def make():
        if isinstance(config.observer, MomentumObserverConfig):
            return slots.observer_system(b)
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
            and isinstance(config.observer, MomentumObserverConfig))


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
            return slots.joint_admittance_system(
                b, sample_period=period if estimate_is_held else 0.0)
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
        slots.compensator_system(b) if config.compensator is not None else None))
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
    held = add_saturation(sub, b.width, slots.saturation_config(b))
    sub.ExportInput(held.tau_input, "tau")
    sub.ExportOutput(held.delta_tau_output, "delta_tau")
    held_saturation = sub.Build()
    held_saturation.set_name("held_saturation")
    b.builder.AddSystem(held_saturation)
    b.builder.Connect(controller.GetOutputPort("tau_held"), held_saturation.GetInputPort("tau"))
    b.wires["delta_tau_held"] = held_saturation.GetOutputPort("delta_tau")


def _add_contact_force(b: _Builder) -> None:
    """With an obstacle, the net contact force on the robot (on each
    member's robot: 3 K wide, member-major). Wire: ``contact_force``."""
    if b.plant.obstacle_geometry is None:
        return
    plant = b.plant.plant
    contact = b.add("contact_force", RobotContactForce(
        plant, getattr(b.plant, "instances", None)))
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


def add_subsystems(b: _Builder, x0: np.ndarray) -> dict[str, VectorLogSink]:
    """Every step after the plant, in order (one run or K members): the
    trajectory, external torque, sensors, controller, actuation, observer,
    admittance, compensator, contact force, joint friction and loggers.
    Returns the loggers (see :func:`_add_loggers`)."""
    _add_trajectory(b)
    _add_external_torque(b)
    add_position_sensors(b)
    controller = _add_controller(b)
    _add_actuation(b)
    estimate_is_held = _add_observer(b)
    _add_admittance(b, controller, estimate_is_held)
    _add_compensator(b, controller)
    _add_contact_force(b)
    add_joint_friction(b, x0)
    return _add_loggers(b)
