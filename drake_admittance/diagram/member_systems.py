"""The system of each slot of the diagram, for one run or for K members.

Every function takes the diagram under construction ``b``
(``assembly._Builder``): one member (``b.num_members == 1``) gets the
single-run system built from ``b.config``, today's diagram; K > 1 members
get one system on the member axis built from the members' configs
``b.members`` (K n-wide ports, member-major: entry k n + i is joint i of
member k). The shipped C++ blocks (trajectory, saturation, gravity
compensation, joint admittance) take the members' numbers side by side.
The Python systems (NN controller, observer, external torque,
compensator) are the single-run classes given the members' configs (the
observer also the K-member nominal model): each law has one
implementation, and one member is K = 1 of it.
"""

from __future__ import annotations

from dataclasses import dataclass

from pydrake.systems.framework import LeafSystem, System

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
from drake_admittance.ensemble.admittance import EnsembleJointAdmittance, side_by_side
from drake_admittance.plant.nominal_model import NominalModel
from drake_admittance.systems.admittance import JointAdmittance
from drake_admittance.systems.external_torque import ExternalTorqueSource
from drake_admittance.systems.gravity_compensation import GravityCompensation
from drake_admittance.systems.momentum_observer import MomentumObserver
from drake_admittance.systems.saturation import SaturationConfig
from drake_admittance.systems.saturation_compensator import SaturationCompensator
from drake_admittance.systems.trajectory import (
    SinusoidTerm,
    SinusoidTrajectory,
    TrajectoryConfig,
)


def trajectory_system(b) -> System:
    """The desired trajectory of every member (Drake's C++ sinusoids)."""
    if b.num_members == 1:
        return SinusoidTrajectory(b.n, b.config.trajectory)
    members, n = b.members, b.n
    terms = [SinusoidTerm(**{name: side_by_side(
        [getattr(c.trajectory.terms[j], name) for c in members], n)
        for name in ("amplitude", "frequency", "phase")})
        for j in range(len(members[0].trajectory.terms))]
    return SinusoidTrajectory(b.width, TrajectoryConfig(
        offset=side_by_side([c.trajectory.offset for c in members], n), terms=terms))


def saturation_config(b) -> SaturationConfig:
    """The actuator limits of every member, side by side."""
    if b.num_members == 1:
        return b.config.saturation
    members = b.members
    return SaturationConfig(
        enabled=members[0].saturation.enabled,
        tau_min=side_by_side([c.saturation.tau_min for c in members], b.n),
        tau_max=side_by_side([c.saturation.tau_max for c in members], b.n))


@dataclass
class _NominalPlant:
    """What GravityCompensation reads of a nominal model: its width and plant."""

    n: int
    plant: object


def gravity_system(b, sample_period: float) -> System:
    """Robot-side gravity compensation (InverseDynamics on the nominal
    plant: the members' nominal robots are its model instances)."""
    if b.num_members == 1:
        return GravityCompensation(b.nominal, sample_period=sample_period)
    return GravityCompensation(_NominalPlant(b.width, b.nominal.plant),
                               sample_period=sample_period)


def external_torque_system(b) -> LeafSystem:
    if b.num_members == 1:
        return ExternalTorqueSource(b.n, b.config.external_torque)
    return ExternalTorqueSource(b.n, [c.external_torque for c in b.members])


def controller_system(b) -> LeafSystem:
    config, period = b.config, b.config.control_period
    if b.num_members == 1:
        return make_controller(b.n, config.controller, b.nominal, b.limits, period, b.direct)
    return AdaptiveNNController(b.n, [c.controller for c in b.members], b.limits,
                                sample_period=period, direct_output=b.direct)


def observer_system(b) -> LeafSystem:
    config = b.config
    if b.num_members == 1:
        return MomentumObserver(b.nominal, config.observer, sample_period=config.control_period,
                                hold_applied_torque=b.direct)
    return MomentumObserver(b.nominal, [c.observer for c in b.members],
                            sample_period=config.control_period, hold_applied_torque=b.direct)


def joint_admittance_system(b, sample_period: float) -> System:
    if b.num_members == 1:
        return JointAdmittance(b.n, b.config.admittance, sample_period=sample_period,
                               discrete_time=b.direct)
    return EnsembleJointAdmittance(b.n, [c.admittance for c in b.members],
                                   sample_period=sample_period, discrete_time=b.direct)


def compensator_system(b) -> LeafSystem:
    if b.num_members == 1:
        return SaturationCompensator(b.n, b.config.compensator)
    return SaturationCompensator(b.n, [c.compensator for c in b.members])


def holds_its_output(controller: System) -> bool:
    """Whether a controller samples and holds its own ``tau`` (see
    ``controllers.base``); a custom one that does not gets a zero-order
    hold in the sampled-data variant."""
    return isinstance(controller, ControllerBase)


def make_controller(n, config, nominal: NominalModel, limits, period: float,
                    direct: bool = False) -> LeafSystem:
    """A single run's controller of the config's type."""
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
