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
the wires the signal registry (``signals``) lists. The systems with
continuous state that the steps add (the NN controller's weights in the
default mode) sit at the diagram's top and every other system, the plant
included, in one sub-diagram ``scheme`` (``nesting``); a diagram with no
such system is flat.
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
from pydrake.systems.primitives import VectorLogSink

from drake_admittance.common.validation import choices, per_joint
from drake_admittance.controllers.adaptive_impedance import (
    AdaptiveImpedanceConfig,
)
from drake_admittance.controllers.adaptive_nn import AdaptiveNNConfig
from drake_admittance.controllers.base import ControllerBase
from drake_admittance.controllers.computed_torque import (
    ComputedTorqueConfig,
)
from drake_admittance.controllers.pd_gravity import PdGravityConfig
from drake_admittance.diagram.assembly import (
    GroundTruthObserver,
    ZeroObserver,
    _Builder,
    add_subsystems,
)
from drake_admittance.diagram.config_checks import check_build_arguments, validate_diagram_config
from drake_admittance.diagram.nesting import NestingBuilder
from drake_admittance.diagram.realism import (
    initialize_sensors,
)
from drake_admittance.plant.nominal_model import NominalModel
from drake_admittance.plant.robot_plant import (
    PlantConfig,
    PlantHandles,
    add_robot_plant,
    check_obstacle_clearance,
    joint_position_limits,
    make_nominal_plant,
)
from drake_admittance.sensors.config import SensorsConfig
from drake_admittance.systems.admittance import AdmittanceConfig
from drake_admittance.systems.external_torque import ExternalTorqueConfig
from drake_admittance.systems.momentum_observer import MomentumObserver, MomentumObserverConfig
from drake_admittance.systems.saturation import SaturationConfig
from drake_admittance.systems.saturation_compensator import (
    SaturationCompensatorConfig,
)
from drake_admittance.systems.trajectory import TrajectoryConfig
from drake_admittance.task_space.admittance import TaskSpaceAdmittanceConfig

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
    # None (the default): the controller side reads the true state and
    # torque, and the plant applies the torque at once. Else the measured
    # signals of a real arm's sensors and an actuation delay (see
    # sensors.config and diagram.realism); needs control_period > 0.
    sensors: SensorsConfig | None = None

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
    # The measured signals the controller side reads instead of the wire
    # of the same name ("x", "tau_applied"), with sensors.
    measured: dict[str, OutputPort] = field(default_factory=dict)

    @property
    def n(self) -> int:
        return self.plant.spec.num_joints

    def initialize(self, context: Context) -> None:
        """Sets the plant state to x0 and the momentum observer to p̂(0) = p(0)."""
        plant = self.plant.plant
        plant.SetPositionsAndVelocities(
            plant.GetMyMutableContextFromRoot(context), self.x0
        )
        initialize_sensors(self, context)
        observer = self.systems.get("observer")
        if isinstance(observer, MomentumObserver):
            x0 = self.x0
            if "x" in self.measured:
                port = self.measured["x"]
                x0 = port.Eval(port.get_system().GetMyContextFromRoot(context))
            observer.set_initial_momentum(observer.GetMyMutableContextFromRoot(context), x0)
        gravity = self.systems.get("gravity_compensation")
        if gravity is not None:
            gravity.initialize_sample(gravity.GetMyMutableContextFromRoot(context))
        controller = self.systems.get("controller")
        if isinstance(controller, ControllerBase):
            controller.initialize_sample(controller.GetMyMutableContextFromRoot(context))


SLOTS = ("observer", "admittance", "controller", "compensator")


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
    loggers = add_subsystems(b, x0)
    diagram = b.builder.Build()
    diagram.set_name("admittance_control")
    _check_clearance(b, diagram, x0)
    return DiagramHandles(diagram=diagram, config=config, plant=b.plant, nominal=b.nominal,
                          systems=b.systems, loggers=loggers, x0=x0, measured=b.measured)


def _start(config: DiagramConfig, custom: dict[str, LeafSystem]) -> _Builder:
    """The robot plant in a new builder, and the nominal model (the
    controller's and observer's) with its joint position limits. Wires:
    ``x`` (the plant state) and ``tau_ext`` (the true external torque)."""
    builder = DiagramBuilder()
    plant = add_robot_plant(builder, config.plant)
    nominal_config = config.nominal_plant if config.nominal_plant is not None else config.plant
    nominal = NominalModel(make_nominal_plant(nominal_config), plant.spec)
    b = _Builder(config, custom, NestingBuilder(builder), plant, nominal,
                 joint_position_limits(nominal.plant, plant.spec),
                 plant.plant.get_actuation_input_port(plant.model_instance))
    b.wires["x"] = plant.plant.get_state_output_port(plant.model_instance)
    b.wires["tau_ext"] = plant.tau_ext_output
    return b


def _initial_state(config: DiagramConfig, b: _Builder) -> np.ndarray:
    """x0 = [q0, v0]: the config's (q0 within the joint limits) or the
    robot's default posture at rest."""
    return initial_state(config, b.plant.spec, b.limits)


def initial_state(config: DiagramConfig, spec, limits) -> np.ndarray:
    """x0 = [q0, v0] of ``config`` for the robot ``spec`` (a RobotSpec)
    with joint position ``limits`` (lower, upper); ValueError naming
    ``q0`` outside them."""
    n = spec.num_joints
    q0 = per_joint(config.q0, n, "q0") if config.q0 else np.array(spec.q0)
    lower, upper = limits
    for i, name in enumerate(spec.joint_names):
        if not lower[i] <= q0[i] <= upper[i]:
            raise ValueError(
                f"q0: joint {name} (q0[{i}]) = {q0[i]:g} rad is outside its limits "
                f"[{lower[i]:g}, {upper[i]:g}]"
            )
    v0 = per_joint(config.v0, n, "v0") if config.v0 else np.zeros(n)
    return np.concatenate([q0, v0])


def _check_clearance(b: _Builder, diagram: Diagram, x0: np.ndarray) -> None:
    """With an obstacle, raises ValueError if it penetrates the robot at q0."""
    if b.plant.obstacle_geometry is None:
        return
    context = diagram.CreateDefaultContext()
    plant = b.plant.plant
    plant.SetPositions(plant.GetMyMutableContextFromRoot(context), x0[: b.n])
    check_obstacle_clearance(b.plant, context)
