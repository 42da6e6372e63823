"""One diagram that simulates K members of a scenario.

The members share the scenario's structure and may differ in every number
(gains, limits, trajectories, external torques, observer and admittance
parameters, payload, ``link_mass_scale``, the obstacle's pose and contact
parameters). :func:`build_ensemble` runs the steps of a single run's
``diagram.build.build_diagram`` (``diagram.assembly``) on the ensemble
plant, K model instances of one MultibodyPlant (:mod:`ensemble.plant`),
with every joint-wide wire K n wide, member-major (entry k n + i is joint
i of member k) and each slot's system built from the members' configs
(``diagram.member_systems``). One member is the single run's diagram on a
plant of one member. Continuous or discrete plant, free space or one
obstacle per member (a robot touches its own obstacle only).

Structure that must be the same for every member (else ValueError naming
the field): the robot, ``plant.time_step``, obstacle or none, the
stiction tolerance, ``control_period``, ``gravity_compensation``,
``log_period``, saturation on or off, the number of trajectory terms, the
external torque's kind (or none), the admittance's form (or none), and
the controller's and observer's structure (their systems check it).

Refused for K > 1 (such a run runs alone), by the field that asks for it:

- ``custom`` systems in the slots;
- ``sensors`` (encoders, noise, velocity filter, actuation delay, torque
  sensor) and ``plant.joint_friction`` (``diagram.realism``);
- the task-space admittance (``TaskSpaceAdmittanceConfig``);
- controllers other than the adaptive NN one (``AdaptiveImpedanceConfig``,
  ``PdGravityConfig``, ``ComputedTorqueConfig``);
- the ground-truth and zero observers, and ``observer_torque: commanded``;
- what the member-axis systems refuse (see ``diagram.member_systems``).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, OutputPort, System
from pydrake.systems.primitives import VectorLogSink

from drake_admittance.controllers.adaptive_nn import AdaptiveNNConfig
from drake_admittance.diagram.assembly import (
    _Builder,
    add_subsystems,
)
from drake_admittance.diagram.build import SLOTS, initial_state
from drake_admittance.diagram.config_checks import check_build_arguments
from drake_admittance.diagram.nesting import NestingBuilder
from drake_admittance.diagram.realism import (
    initialize_sensors,
)
from drake_admittance.diagram.signals import split_logs
from drake_admittance.ensemble.plant import (
    EnsemblePlant,
    add_ensemble_plant,
    check_member_plants,
    make_ensemble_nominal_plant,
)
from drake_admittance.plant.ensemble_nominal import EnsembleNominalModel, member_instances
from drake_admittance.plant.nominal_model import NominalModel
from drake_admittance.plant.robot_plant import (
    check_obstacle_clearance,
    joint_position_limits,
    make_nominal_plant,
)
from drake_admittance.systems.admittance import AdmittanceConfig
from drake_admittance.systems.momentum_observer import MomentumObserverConfig


@dataclass
class EnsembleHandles:
    """The built ensemble diagram and its parts."""

    diagram: Diagram
    members: list  # the members' DiagramConfigs (copies)
    plant: EnsemblePlant
    nominal: NominalModel | EnsembleNominalModel
    systems: dict[str, System]
    loggers: dict[str, VectorLogSink]
    x0: np.ndarray  # [q (K, n), v (K, n)] flattened
    measured: dict[str, OutputPort] = field(default_factory=dict)

    @property
    def num_members(self) -> int:
        return len(self.members)

    @property
    def n(self) -> int:
        return self.plant.spec.num_joints

    @property
    def config(self):
        """Member 0's config (the structure every member shares)."""
        return self.members[0]

    def initialize(self, context) -> None:
        """What ``DiagramHandles.initialize`` does, for every member: the
        plant state x0, the sensors' seeds and history (one member), the
        momentum observer's p̂(0) = p(0), and the first samples of the
        gravity compensation and the controller."""
        plant = self.plant.plant
        plant.SetPositionsAndVelocities(plant.GetMyMutableContextFromRoot(context), self.x0)
        initialize_sensors(self, context)
        observer = self.systems.get("observer")
        if observer is not None and hasattr(observer, "set_initial_momentum"):
            x0 = self.x0
            if "x" in self.measured:
                port = self.measured["x"]
                x0 = port.Eval(port.get_system().GetMyContextFromRoot(context))
            observer.set_initial_momentum(observer.GetMyMutableContextFromRoot(context), x0)
        for name in ("gravity_compensation", "controller"):
            system = self.systems.get(name)
            if system is not None and hasattr(system, "initialize_sample"):
                system.initialize_sample(system.GetMyMutableContextFromRoot(context))

    def member_state(self, x: np.ndarray, k: int) -> np.ndarray:
        """Member k's [q, v] of the ensemble state x [2Kn] (or of log rows
        [N, 2Kn])."""
        K, n = self.num_members, self.n
        x = np.asarray(x)
        q = x[..., k * n:(k + 1) * n]
        v = x[..., K * n + k * n:K * n + (k + 1) * n]
        return np.concatenate([q, v], axis=-1)

    def member_logs(self, context, k: int) -> dict[str, np.ndarray]:
        """Member k's logged wires (wire → [N, width], a single run's names
        and widths) and the sample times ``t``."""
        K = self.num_members
        out = {}
        for name, logger in self.loggers.items():
            log = logger.FindLog(context)
            data = log.data().T
            out.setdefault("t", log.sample_times())
            if name == "x":
                out[name] = self.member_state(data, k)
            else:
                width = data.shape[1] // K
                out[name] = data[:, k * width:(k + 1) * width]
        return out


    def member_signals(self, context, k: int) -> dict[str, np.ndarray]:
        """Member k's logs as the registry's signals, as
        ``simulate.collect_logs`` gives a single run's (``x`` split into
        ``q`` and ``v``, ``t`` the sample times)."""
        wires = self.member_logs(context, k)
        times = wires.pop("t", None)
        if times is None:
            return {}
        return {"t": times.copy(), **split_logs(wires, self.n)}


def check_members(members: list) -> None:
    """ValueError naming the field unless the members (DiagramConfigs or
    Scenarios, presets expanded) share one structure that an ensemble of
    them can build (see the module docstring)."""
    if not members:
        raise ValueError("ensemble: needs at least one member")
    first = members[0]
    for k, c in enumerate(members):
        where = f"members[{k}]"
        same = ("control_period", "gravity_compensation", "log_period", "observer_torque")
        for name in same:
            if getattr(c, name) != getattr(first, name):
                raise ValueError(f"{where}.{name}: must be the same for every member")
        kinds = {"controller": c.controller, "observer": c.observer,
                 "admittance": c.admittance, "compensator": c.compensator,
                 "external_torque": c.external_torque}
        for name, value in kinds.items():
            if type(value) is not type(getattr(first, name)):
                raise ValueError(f"{where}.{name}: must be of the same kind for every member")
        if c.saturation.enabled != first.saturation.enabled:
            raise ValueError(f"{where}.saturation.enabled: must be the same for every member")
        if len(c.trajectory.terms) != len(first.trajectory.terms):
            raise ValueError(f"{where}.trajectory.terms: must be as many for every member")
        if isinstance(c.admittance, AdmittanceConfig) and \
                c.admittance.form != first.admittance.form:
            raise ValueError(f"{where}.admittance.form: must be the same for every member")
    check_member_plants([c.plant for c in members])
    if len(members) > 1:
        _check_batched(first)


def _check_batched(config) -> None:
    """ValueError naming the field of structure that K > 1 members do not
    have on the member axis (such a run runs alone)."""
    alone = "runs alone, not in an ensemble of K > 1 members"
    if getattr(config, "sensors", None) is not None:
        raise ValueError(f"sensors: a run with sensors {alone}")
    if config.plant.joint_friction is not None:
        raise ValueError(f"plant.joint_friction: a run with joint friction {alone}")
    if config.admittance is not None and not isinstance(config.admittance, AdmittanceConfig):
        raise ValueError(f"admittance: the task-space admittance {alone}")
    if not isinstance(config.controller, AdaptiveNNConfig):
        raise ValueError(f"controller: a {type(config.controller).__name__} {alone}")
    if not isinstance(config.observer, MomentumObserverConfig):
        raise ValueError(f"observer: a {type(config.observer).__name__} {alone}")
    if config.observer_torque != "applied":
        raise ValueError(f"observer_torque: {config.observer_torque!r} {alone}")


def build_ensemble(members: list, custom: dict | None = None) -> EnsembleHandles:
    """The ensemble diagram of the members (DiagramConfigs or Scenarios,
    see :func:`check_members`); member k is ``members[k]``. ``custom``
    (slot → system, as ``build_diagram``'s) with one member only."""
    members = [copy.deepcopy(c) for c in members]
    for c in members:
        c.validate()
    check_members(members)
    if custom and len(members) > 1:
        raise ValueError(f"custom: custom systems in the slots ({', '.join(sorted(custom))}) "
                         "run alone, not in an ensemble of K > 1 members")
    if custom:
        check_build_arguments(members[0], custom, type(members[0]), SLOTS)
    b = _start(members, dict(custom or {}))
    x0 = _initial_state(b)
    loggers = add_subsystems(b, x0)
    diagram = b.builder.Build()
    diagram.set_name("ensemble")
    _check_clearance(b, diagram, x0)
    return EnsembleHandles(diagram, members, b.plant, b.nominal, b.systems, loggers, x0,
                           b.measured)


def _start(members: list, custom: dict) -> _Builder:
    """The ensemble plant in a new builder and the members' nominal model
    (one member: a single run's NominalModel) with their joint position
    limits. Wires: ``x`` and ``tau_ext``, as ``build._start``'s."""
    builder = DiagramBuilder()
    plant = add_ensemble_plant(builder, [c.plant for c in members])
    nominal_configs = [c.nominal_plant if c.nominal_plant is not None else c.plant
                       for c in members]
    K = len(members)
    if K == 1:
        nominal = NominalModel(make_nominal_plant(nominal_configs[0]), plant.spec)
        limits = joint_position_limits(nominal.plant, plant.spec)
    else:
        nominal_plant = make_ensemble_nominal_plant(nominal_configs)
        nominal = EnsembleNominalModel(nominal_plant, plant.spec, K)
        names = plant.spec.joint_names
        limits = [(np.array([nominal_plant.GetJointByName(j, i).position_lower_limits()[0]
                             for j in names]),
                   np.array([nominal_plant.GetJointByName(j, i).position_upper_limits()[0]
                             for j in names]))
                  for i in member_instances(nominal_plant, K)]
    b = _Builder(members[0], custom, NestingBuilder(builder), plant, nominal, limits,
                 plant.plant.get_actuation_input_port(), members=members)
    b.wires["x"] = plant.plant.get_state_output_port()
    b.wires["tau_ext"] = plant.tau_ext_output
    return b


def _initial_state(b: _Builder) -> np.ndarray:
    """[q0 of every member, v0 of every member], each a single run's x0
    (ValueError naming ``members[k].q0`` outside the joint limits)."""
    limits = [b.limits] if b.num_members == 1 else b.limits
    states = []
    for k, (c, member_limits) in enumerate(zip(b.members, limits, strict=True)):
        try:
            states.append(initial_state(c, b.plant.spec, member_limits))
        except ValueError as error:
            raise ValueError(f"members[{k}].{error}") from None
    n = b.n
    return np.concatenate([x[:n] for x in states] + [x[n:] for x in states])


@dataclass
class _MemberObstacle:
    """What ``check_obstacle_clearance`` reads: the plant and one obstacle."""

    plant: object
    obstacle_geometry: object


def _check_clearance(b: _Builder, diagram: Diagram, x0: np.ndarray) -> None:
    """ValueError naming ``members[k].plant.obstacle`` if member k's
    obstacle penetrates its robot at q0 (the collision filter hides the
    other members' robots from it)."""
    if b.plant.obstacle_geometry is None:
        return
    context = diagram.CreateDefaultContext()
    plant = b.plant.plant
    plant.SetPositions(plant.GetMyMutableContextFromRoot(context), x0[: b.width])
    for k, obstacle in enumerate(b.plant.obstacle_geometries):
        check_obstacle_clearance(_MemberObstacle(plant, obstacle), context,
                                 where=f"members[{k}].plant")
