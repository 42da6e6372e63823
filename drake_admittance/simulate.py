"""Runs a built diagram with Drake's Simulator and collects the logs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig

from drake_admittance.diagram import DiagramHandles


@dataclass
class SimulationLog:
    """Logged signals, time along the first axis (``t`` [N], others [N, k])."""

    signals: dict[str, np.ndarray]
    num_steps: int
    num_derivative_evaluations: int
    final_time: float


def default_simulator_config() -> SimulatorConfig:
    """An error-controlled third-order Runge–Kutta at accuracy 1e-4."""
    return SimulatorConfig(
        integration_scheme="runge_kutta3",
        max_step_size=0.01,
        accuracy=1.0e-4,
        use_error_control=True,
        target_realtime_rate=0.0,
        publish_every_time_step=False,
    )


def collect_logs(handles: DiagramHandles, context) -> dict[str, np.ndarray]:
    """Returns the handles' logs as arrays with time along the first axis.

    ``x`` is split into ``q`` and ``v``; ``t`` is the sample times.
    """
    out: dict[str, np.ndarray] = {}
    n = handles.n
    for name, logger in handles.loggers.items():
        log = logger.FindLog(context)
        data = log.data().T.copy()
        if "t" not in out:
            out["t"] = log.sample_times().copy()
        if name == "x":
            out["q"] = data[:, :n]
            out["v"] = data[:, n:]
        else:
            out[name] = data
    return out


def simulate(
    handles: DiagramHandles,
    *,
    final_time: float,
    simulator_config: SimulatorConfig | None = None,
) -> SimulationLog:
    """Simulates ``handles.diagram`` from its initial state to ``final_time``."""
    simulator = Simulator(handles.diagram)
    ApplySimulatorConfig(simulator_config or default_simulator_config(), simulator)
    context = simulator.get_mutable_context()
    handles.initialize(context)
    simulator.Initialize()
    simulator.AdvanceTo(final_time)
    integrator = simulator.get_integrator()
    return SimulationLog(
        signals=collect_logs(handles, context),
        num_steps=integrator.get_num_steps_taken(),
        num_derivative_evaluations=integrator.get_num_derivative_evaluations(),
        final_time=context.get_time(),
    )
