"""One diagram that simulates K members of a study-mode scenario.

The members share the scenario's structure (the sampled adaptive NN
controller with per-period weights, the sampled momentum observer, the
joint admittance, the discrete plant stepping with the control period) and
may differ in every number. The wiring is that of
``diagram.build.build_diagram`` for one run, with every wire K n wide,
member-major (entry k n + i is joint i of member k):

- the plant: K model instances of one discrete MultibodyPlant
  (:mod:`ensemble.plant`), state [q, v] of all members;
- the Python systems batched over the member axis: the NN controller
  (:class:`EnsembleNNController`), the momentum observer
  (:class:`EnsembleMomentumObserver`, the nominal model's terms of all
  members from one call) and the external torque;
- the shipped C++ blocks at width K n with the members' parameters side
  by side: the trajectory (``SinusoidTrajectory``), the saturation and the
  gravity compensation (``InverseDynamics`` on the ensemble's nominal
  plant); the discrete-time joint admittance, a single run's
  ``JointAdmittance`` per chunk of members (:class:`EnsembleJointAdmittance`).

This is the prototype of issue "Ensembles": free space, study mode, the
``baxter_admittance`` structure; :func:`check_members` says what else it
refuses.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, OutputPort, System
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    Multiplexer,
    PassThrough,
    VectorLogSink,
)

from drake_admittance.common.validation import per_joint
from drake_admittance.controllers.adaptive_nn import AdaptiveNNConfig, AdaptiveNNController
from drake_admittance.diagram.signals import logged_wires
from drake_admittance.ensemble.admittance import EnsembleJointAdmittance, side_by_side
from drake_admittance.ensemble.external_torque import EnsembleLinearStateTorque
from drake_admittance.ensemble.nominal import EnsembleNominalModel, member_instances
from drake_admittance.ensemble.observer import EnsembleMomentumObserver
from drake_admittance.ensemble.plant import (
    EnsemblePlant,
    add_ensemble_plant,
    make_ensemble_nominal_plant,
)
from drake_admittance.systems.admittance import AdmittanceConfig
from drake_admittance.systems.gravity_compensation import GravityCompensation
from drake_admittance.systems.momentum_observer import MomentumObserverConfig
from drake_admittance.systems.saturation import SaturationConfig, add_saturation
from drake_admittance.systems.trajectory import (
    SinusoidTerm,
    SinusoidTrajectory,
    TrajectoryConfig,
)


@dataclass
class EnsembleHandles:
    """The built ensemble diagram and its parts."""

    diagram: Diagram
    members: list  # the members' DiagramConfigs (copies)
    plant: EnsemblePlant
    nominal: EnsembleNominalModel
    systems: dict[str, System]
    loggers: dict[str, VectorLogSink]
    x0: np.ndarray  # [q (K, n), v (K, n)] flattened

    @property
    def num_members(self) -> int:
        return len(self.members)

    @property
    def n(self) -> int:
        return self.plant.spec.num_joints

    def initialize(self, context) -> None:
        """The plant state x0, p̂(0) = p(0) and the controller's first sample
        (as DiagramHandles.initialize)."""
        plant = self.plant.plant
        plant.SetPositionsAndVelocities(plant.GetMyMutableContextFromRoot(context), self.x0)
        observer = self.systems["observer"]
        observer.set_initial_momentum(observer.GetMyMutableContextFromRoot(context), self.x0)
        controller = self.systems["controller"]
        controller.initialize_sample(controller.GetMyMutableContextFromRoot(context))

    def member_state(self, x: np.ndarray, k: int) -> np.ndarray:
        """Member k's [q, v] of the ensemble state x [2Kn] (or of log rows
        [N, 2Kn])."""
        K, n = self.num_members, self.n
        x = np.asarray(x)
        q = x[..., k * n:(k + 1) * n]
        v = x[..., K * n + k * n:K * n + (k + 1) * n]
        return np.concatenate([q, v], axis=-1)

    def member_logs(self, context, k: int) -> dict[str, np.ndarray]:
        """Member k's logged wires (wire → [N, width], a single run's
        widths) and the sample times ``t``."""
        n = self.n
        out = {}
        for name, logger in self.loggers.items():
            log = logger.FindLog(context)
            data = log.data().T
            out.setdefault("t", log.sample_times())
            if name == "x":
                out[name] = self.member_state(data, k)
            elif name == "weights_norm":
                out[name] = data[:, 3 * k:3 * k + 3]
            else:
                out[name] = data[:, k * n:(k + 1) * n]
        return out


def check_members(members: list) -> None:
    """ValueError unless the members (DiagramConfigs or Scenarios, presets
    expanded) share the structure the prototype builds."""
    if not members:
        raise ValueError("ensemble: needs at least one member")
    first = members[0]
    h = first.control_period
    for k, c in enumerate(members):
        where = f"members[{k}]"
        if not isinstance(c.controller, AdaptiveNNConfig):
            raise ValueError(f"{where}.controller: the prototype has the AdaptiveNNConfig only")
        if not (h > 0 and c.control_period == h and c.plant.time_step == h):
            raise ValueError(f"{where}: the prototype is study mode: one control_period > 0 "
                             "and plant.time_step equal to it for every member")
        if not isinstance(c.observer, MomentumObserverConfig) or c.observer_torque != "applied":
            raise ValueError(f"{where}.observer: the prototype has the momentum observer fed "
                             "the applied torque only")
        if not isinstance(c.admittance, AdmittanceConfig) or c.admittance.form != \
                first.admittance.form:
            raise ValueError(f"{where}.admittance: one joint-space form for every member")
        if c.compensator is not None:
            raise ValueError(f"{where}.compensator: the prototype has none")
        same = ("gravity_compensation", "log_period")
        if any(getattr(c, s) != getattr(first, s) for s in same) or \
                c.saturation.enabled != first.saturation.enabled or \
                len(c.trajectory.terms) != len(first.trajectory.terms) or \
                (c.external_torque is None) != (first.external_torque is None):
            raise ValueError(f"{where}: differs in structure from members[0] (gravity "
                             "compensation, log period, saturation on/off, number of "
                             "trajectory terms, external torque on/off)")


def _trajectory(members, n: int) -> TrajectoryConfig:
    terms = [SinusoidTerm(**{name: side_by_side(
        [getattr(c.trajectory.terms[j], name) for c in members], n)
        for name in ("amplitude", "frequency", "phase")})
        for j in range(len(members[0].trajectory.terms))]
    return TrajectoryConfig(offset=side_by_side([c.trajectory.offset for c in members], n),
                            terms=terms)


@dataclass
class _Wiring:
    builder: DiagramBuilder
    wires: dict[str, OutputPort] = field(default_factory=dict)
    systems: dict[str, System] = field(default_factory=dict)

    def add(self, name: str, system: System) -> System:
        system.set_name(name)
        self.builder.AddSystem(system)
        self.systems[name] = system
        return system


@dataclass
class _PlantShim:
    """What GravityCompensation reads of a nominal model: n and the plant."""

    n: int
    plant: object


def build_ensemble(members: list) -> EnsembleHandles:
    """The ensemble diagram of the members (DiagramConfigs or Scenarios in
    study mode, see :func:`check_members`); member k is ``members[k]``."""
    members = [copy.deepcopy(c) for c in members]
    for c in members:
        c.validate()
    check_members(members)
    K, first = len(members), members[0]
    b = _Wiring(DiagramBuilder())
    plant = add_ensemble_plant(b.builder, [c.plant for c in members])
    n = plant.spec.num_joints
    Kn = K * n
    nominal_plant = make_ensemble_nominal_plant(
        [c.nominal_plant if c.nominal_plant is not None else c.plant for c in members])
    nominal = EnsembleNominalModel(nominal_plant, plant.spec, K)
    limits = [(np.array([nominal_plant.GetJointByName(j, i).position_lower_limits()[0]
                         for j in plant.spec.joint_names]),
               np.array([nominal_plant.GetJointByName(j, i).position_upper_limits()[0]
                         for j in plant.spec.joint_names]))
              for i in member_instances(nominal_plant, K)]
    mbp = plant.plant
    b.wires["x"] = mbp.get_state_output_port()
    _add_external_torque(b, members, plant, n)
    trajectory = b.add("trajectory", SinusoidTrajectory(Kn, _trajectory(members, n)))
    for name in ("q_d", "v_d", "a_d"):
        b.wires[name] = trajectory.GetOutputPort(name)
    h = first.control_period
    controller = b.add("controller", AdaptiveNNController(
        n, [c.controller for c in members], limits, h, direct_output=True))
    b.wires["tau_cmd"] = controller.GetOutputPort("tau")
    b.wires["weights_norm"] = controller.GetOutputPort("weights_norm")
    saturation = add_saturation(b.builder, Kn, SaturationConfig(
        enabled=first.saturation.enabled,
        tau_min=side_by_side([c.saturation.tau_min for c in members], n),
        tau_max=side_by_side([c.saturation.tau_max for c in members], n)))
    b.builder.Connect(b.wires["tau_cmd"], saturation.tau_input)
    tau_applied = saturation.tau_sat_output
    if first.gravity_compensation:
        gravity = b.add("gravity_compensation",
                        GravityCompensation(_PlantShim(Kn, nominal_plant), sample_period=0.0))
        b.builder.Connect(tau_applied, gravity.GetInputPort("tau"))
        b.builder.Connect(b.wires["x"], gravity.GetInputPort("x"))
        tau_applied = gravity.GetOutputPort("tau_applied")
    b.wires["tau_applied"] = tau_applied
    b.builder.Connect(tau_applied, mbp.get_actuation_input_port())
    observer = b.add("observer", EnsembleMomentumObserver(
        nominal, [c.observer for c in members], h, hold_applied_torque=True))
    b.builder.Connect(b.wires["x"], observer.GetInputPort("x"))
    b.builder.Connect(tau_applied, observer.GetInputPort("tau_applied"))
    b.wires["tau_ext_hat"] = observer.GetOutputPort("tau_ext_hat")
    admittance = b.add("admittance", EnsembleJointAdmittance(
        n, [c.admittance for c in members], sample_period=h, discrete_time=True))
    for name in ("q_d", "v_d", "a_d", "tau_ext_hat"):
        b.builder.Connect(b.wires[name], admittance.GetInputPort(name))
    for name in ("q_r", "v_r", "a_r"):
        b.wires[name] = admittance.GetOutputPort(name)
    for name in ("q_r", "v_r", "a_r", "x", "tau_ext_hat"):
        b.builder.Connect(b.wires[name], controller.GetInputPort(name))
    zeros = b.builder.AddNamedSystem("no_compensator", ConstantVectorSource(np.zeros(Kn)))
    b.builder.Connect(zeros.get_output_port(), controller.GetInputPort("xi"))
    loggers = _add_loggers(b, first.log_period)
    diagram = b.builder.Build()
    diagram.set_name("ensemble")
    x0 = _initial_state(members, plant, n)
    return EnsembleHandles(diagram, members, plant, nominal, b.systems, loggers, x0)


def _add_external_torque(b: _Wiring, members, plant: EnsemblePlant, n: int) -> None:
    """The applied torque (or zeros) into the plant; wire ``tau_ext``, the
    true external torque: the members' generalized contact forces plus it."""
    K, mbp = len(members), plant.plant
    applied = b.builder.AddNamedSystem("tau_ext_applied", PassThrough(K * n))
    b.builder.Connect(applied.get_output_port(),
                      mbp.get_applied_generalized_force_input_port())
    if members[0].external_torque is not None:
        source = b.add("external_torque", EnsembleLinearStateTorque(
            n, [c.external_torque for c in members]))
        b.builder.Connect(b.wires["x"], source.get_input_port())
        b.builder.Connect(source.get_output_port(), applied.get_input_port())
    else:
        zeros = b.builder.AddNamedSystem("no_external_torque",
                                         ConstantVectorSource(np.zeros(K * n)))
        b.builder.Connect(zeros.get_output_port(), applied.get_input_port())
    contact = b.builder.AddNamedSystem("contact_torques", Multiplexer([n] * K))
    for k, instance in enumerate(plant.instances):
        b.builder.Connect(mbp.get_generalized_contact_forces_output_port(instance),
                          contact.get_input_port(k))
    total = b.builder.AddNamedSystem("tau_ext_true", Adder(2, K * n))
    b.builder.Connect(contact.get_output_port(), total.get_input_port(0))
    b.builder.Connect(applied.get_output_port(), total.get_input_port(1))
    b.wires["tau_ext"] = total.get_output_port()


def _add_loggers(b: _Wiring, period: float) -> dict[str, VectorLogSink]:
    """A single run's logged wires, K members wide, in one sub-diagram."""
    wires = [name for name in logged_wires() if name in b.wires]
    sub = DiagramBuilder()
    loggers = {}
    for name in wires:
        logger = sub.AddNamedSystem(f"log_{name}", VectorLogSink(b.wires[name].size(), period))
        sub.ExportInput(logger.get_input_port(), name)
        loggers[name] = logger
    logs = sub.Build()
    logs.set_name("logs")
    b.builder.AddSystem(logs)
    for name in wires:
        b.builder.Connect(b.wires[name], logs.GetInputPort(name))
    return loggers


def _initial_state(members, plant: EnsemblePlant, n: int) -> np.ndarray:
    """[q0 of every member, v0 of every member] (a single run's x0 each)."""
    q0 = [per_joint(c.q0, n) if c.q0 else np.array(plant.spec.q0) for c in members]
    v0 = [per_joint(c.v0, n) if c.v0 else np.zeros(n) for c in members]
    return np.concatenate(q0 + v0)
