"""Force-sensorless admittance control with neural learning under actuator
saturation (Peng, Yang, He, Chen), as a Drake systems diagram.

The short public API::

    from drake_admittance import DiagramConfig, build_diagram, simulate

    handles = build_diagram(DiagramConfig())
    log = simulate(handles, final_time=2.0)

    name, scenario = load_scenario("baxter_admittance")   # a Scenario is a DiagramConfig
    results = load_results("results/baxter_admittance")
    table = load_sweep("results/saturation_compensation_map")  # a sweep's results.csv

    ensemble = build_ensemble(members)           # K scenarios of one structure, one diagram
    log, _ = simulate_ensemble(ensemble, members[0])   # log.logs[k]: member k's signals

The layers, each a subpackage: ``common`` → ``plant`` → ``systems``,
``task_space`` → ``controllers`` → ``diagram`` → ``ensemble`` → ``config`` → ``results``
→ ``figures`` → ``runs`` → ``studies`` → ``cli``.
"""

from drake_admittance.config.scenario import Scenario
from drake_admittance.config.scenario_file import load_scenario
from drake_admittance.controllers.adaptive_impedance import AdaptiveImpedanceConfig
from drake_admittance.controllers.adaptive_nn import AdaptiveNNConfig
from drake_admittance.controllers.computed_torque import ComputedTorqueConfig
from drake_admittance.controllers.pd_gravity import PdGravityConfig
from drake_admittance.diagram.build import DiagramConfig, DiagramHandles, build_diagram
from drake_admittance.diagram.simulate import SimulationLog, simulate
from drake_admittance.ensemble.diagram import EnsembleHandles, build_ensemble
from drake_admittance.plant.robot_plant import ContactConfig, ObstacleConfig, PlantConfig
from drake_admittance.results.directory import Results, load_results
from drake_admittance.runs.ensemble_run import simulate_ensemble
from drake_admittance.runs.run import run_scenario
from drake_admittance.studies.table import load_sweep
from drake_admittance.systems.admittance import AdmittanceConfig
from drake_admittance.systems.external_torque import (
    ConstantTorque,
    ExternalTorqueConfig,
    LinearStateTorque,
    SinusoidalTorque,
)
from drake_admittance.systems.momentum_observer import MomentumObserverConfig
from drake_admittance.systems.saturation import SaturationConfig
from drake_admittance.systems.saturation_compensator import SaturationCompensatorConfig
from drake_admittance.systems.trajectory import SinusoidTerm, TrajectoryConfig
from drake_admittance.task_space.admittance import TaskSpaceAdmittanceConfig

__version__ = "0.1.0"

__all__ = [
    "AdaptiveImpedanceConfig",
    "AdaptiveNNConfig",
    "AdmittanceConfig",
    "ComputedTorqueConfig",
    "ConstantTorque",
    "ContactConfig",
    "DiagramConfig",
    "DiagramHandles",
    "EnsembleHandles",
    "ExternalTorqueConfig",
    "LinearStateTorque",
    "MomentumObserverConfig",
    "ObstacleConfig",
    "PdGravityConfig",
    "PlantConfig",
    "Results",
    "SaturationCompensatorConfig",
    "SaturationConfig",
    "Scenario",
    "SimulationLog",
    "SinusoidTerm",
    "SinusoidalTorque",
    "TaskSpaceAdmittanceConfig",
    "TrajectoryConfig",
    "build_diagram",
    "build_ensemble",
    "load_results",
    "load_scenario",
    "load_sweep",
    "run_scenario",
    "simulate",
    "simulate_ensemble",
]
