"""Runs a built diagram with Drake's Simulator and collects the logs."""

from __future__ import annotations

import numbers
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import EventStatus

from drake_admittance.diagram.build import DiagramHandles
from drake_admittance.diagram.signals import split_logs


@dataclass
class SimulationLog:
    """Logged signals, time along the first axis (``t`` [N], others [N, k])."""

    signals: dict[str, np.ndarray]
    num_steps: int
    num_derivative_evaluations: int
    final_time: float
    # Wall-clock time of Initialize() + AdvanceTo() [s].
    wall_time: float = float("nan")
    # Why the run ended before final_time without an error: "" (it did not),
    # "timeout" (the wall-clock limit) or "interrupted" (a stop request).
    stop_reason: str = ""

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.final_time / self.wall_time if self.wall_time > 0 else float("nan")


class SimulationFailure(RuntimeError):
    """The simulation stopped with an error; ``log`` holds the signals logged
    up to the failure time."""

    def __init__(self, message: str, log: SimulationLog):
        super().__init__(message)
        self.log = log


# Wall-clock time one chunk of simulation aims at [s]: the resolution of the
# progress reports, the wall-clock limit and stop requests.
CHUNK_WALL_TIME = 0.05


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
    """Returns the handles' logs as the registry's signals (see
    ``signals``), time along the first axis: ``t`` the sample times, the
    logged wires split into their signals (``x`` into ``q`` and ``v``)."""
    wires: dict[str, np.ndarray] = {}
    times = None
    for name, logger in handles.loggers.items():
        log = logger.FindLog(context)
        wires[name] = log.data().T.copy()
        if times is None:
            times = log.sample_times().copy()
    if times is None:
        return {}
    return {"t": times, **split_logs(wires, handles.n)}


def state_is_finite(context) -> bool:
    """Whether the continuous state and every discrete state group (a
    discrete plant's state among them) are finite."""
    if not np.all(np.isfinite(context.get_continuous_state_vector().CopyToVector())):
        return False
    discrete = context.get_discrete_state()
    return all(np.all(np.isfinite(discrete.get_vector(i).value()))
               for i in range(discrete.num_groups()))


def finite_prefix(signals: dict[str, np.ndarray]) -> tuple[dict[str, np.ndarray], bool]:
    """The logged samples before the first non-finite one, and whether there
    was one (a run that failed on a NaN logs it before it stops)."""
    if not signals:
        return signals, False
    # A publish event that failed part-way leaves some logs one sample longer.
    rows = min(v.shape[0] for v in signals.values())
    signals = {k: v[:rows] for k, v in signals.items()}
    bad = np.zeros(rows, dtype=bool)
    for value in signals.values():
        # One row per sample (an explicit width: reshape(0, -1) is ambiguous).
        width = int(np.prod(value.shape[1:], dtype=int))
        bad |= ~np.isfinite(value.reshape(rows, width)).all(axis=1)
    if not bad.any():
        return signals, False
    first = int(np.argmax(bad))
    return {k: v[:first] for k, v in signals.items()}, True


def simulate(
    handles: DiagramHandles,
    *,
    final_time: float,
    simulator_config: SimulatorConfig | None = None,
    progress: Callable[[float], None] | None = None,
    wall_time_limit: float | None = None,
    stop_requested: Callable[[], bool] | None = None,
) -> SimulationLog:
    """Simulates ``handles.diagram`` from its initial state to ``final_time``.

    The simulator advances in chunks of simulated time sized to take about
    :data:`CHUNK_WALL_TIME` of wall-clock time each (there is no per-step
    Python monitor: a chunk is one C++ ``AdvanceTo``). Between chunks:

    - ``progress``, if given, is called with the simulated time [s];
    - a non-finite state (NaN/Inf; continuous, or discrete such as a
      discrete plant's) fails the run;
    - past ``wall_time_limit`` seconds of wall-clock time the run stops with
      ``stop_reason`` "timeout";
    - when ``stop_requested()`` returns true (e.g. after Ctrl-C) the run
      stops with ``stop_reason`` "interrupted".

    Chunks end at multiples of the log period, where the loggers' publish
    events end an integrator step anyway, so the chunking changes no step.
    While a single log period takes longer than two chunks should (a
    crawling, stiff run), a per-step monitor checks the wall-clock limit and
    stop requests as well.

    An error during the simulation (a non-finite state, the integrator's
    step size falling below its minimum, any exception of a system) raises
    :class:`SimulationFailure`, a RuntimeError that carries the signals
    logged until then.
    """
    _check_arguments(handles, final_time, wall_time_limit)
    simulator = Simulator(handles.diagram)
    ApplySimulatorConfig(simulator_config or default_simulator_config(), simulator)
    handles.initialize(simulator.get_mutable_context())
    start_time = simulator.get_context().get_time()
    if not final_time > start_time:
        raise ValueError(f"final_time: must be > the context's time ({start_time:g} s), got "
                         f"{final_time:g}")
    start = time.perf_counter()
    stopper = Stopper(start + wall_time_limit if wall_time_limit is not None else None,
                       stop_requested)
    stop_reason = ""
    error: BaseException | None = None
    try:
        simulator.Initialize()
        stop_reason = advance_in_chunks(simulator, handles.config.log_period, final_time,
                                         progress, stopper)
    except (Exception, SystemExit) as e:
        # Drake's errors arrive as RuntimeError, a system's as anything, and
        # Drake's failed internal checks (e.g. a NaN handed to a
        # MultibodyPlant) as SystemExit.
        error = e
    log, cut_non_finite = _log(handles, simulator, time.perf_counter() - start, stop_reason,
                               failed=error is not None)
    if error is not None:
        context = simulator.get_context()
        if (cut_non_finite or not state_is_finite(context)) and "non-finite" not in str(error):
            error = RuntimeError(f"non-finite (NaN or Inf) state; {error}")
        raise SimulationFailure(
            f"at t = {context.get_time():.6g} s: {type(error).__name__}: {error}", log
        ) from error
    return log


def _check_arguments(handles, final_time, wall_time_limit) -> None:
    """TypeError or ValueError naming the argument of :func:`simulate`."""
    if not isinstance(handles, DiagramHandles):
        raise TypeError(f"handles: expected the DiagramHandles of build_diagram, got "
                        f"{type(handles).__name__}")
    for name, value in (("final_time", final_time), ("wall_time_limit", wall_time_limit)):
        if value is None and name == "wall_time_limit":
            continue
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise TypeError(f"{name}: expected a number of seconds, got {type(value).__name__}"
                            f" {str(value)[:40]!r}")
    if not np.isfinite(final_time):
        raise ValueError(f"final_time: must be finite, got {final_time}")
    if wall_time_limit is not None and not wall_time_limit > 0:
        raise ValueError(f"wall_time_limit: must be > 0, got {wall_time_limit}")


class Stopper:
    """The wall-clock limit and stop requests: why the run should stop now
    ("timeout", "interrupted" or ""), and a simulator monitor that ends the
    current AdvanceTo for that reason (a monitor changes no step)."""

    def __init__(self, deadline: float | None, stop_requested: Callable[[], bool] | None):
        self.deadline = deadline
        self.stop_requested = stop_requested
        self.reason = ""  # set by the monitor

    @property
    def active(self) -> bool:
        return self.deadline is not None or self.stop_requested is not None

    def why(self, now: float) -> str:
        if self.deadline is not None and now > self.deadline:
            return "timeout"
        if self.stop_requested is not None and self.stop_requested():
            return "interrupted"
        return ""

    def monitor(self, root_context):
        self.reason = self.why(time.perf_counter())
        if self.reason:
            return EventStatus.ReachedTermination(None, self.reason)
        return EventStatus.Succeeded()


def advance_in_chunks(simulator: Simulator, period: float, final_time: float,
                       progress: Callable[[float], None] | None, stopper: Stopper) -> str:
    """Advances to ``final_time`` in chunks of whole log periods (see
    :func:`simulate`); returns the stop reason ("" when it got there).
    Raises RuntimeError on a non-finite state."""
    context = simulator.get_context()
    last = int(np.ceil(final_time / period))
    # The last multiple at or before the start (a config may start late).
    k, per_chunk = int(np.floor(context.get_time() / period)), 1
    # Until the first chunk shows the run is fast, monitor every step; later
    # only while one log period takes longer than a chunk should.
    monitored = stopper.active
    if monitored:
        simulator.set_monitor(stopper.monitor)
    while k < last:
        w0 = time.perf_counter()
        k = min(k + per_chunk, last)
        simulator.AdvanceTo(min(k * period, final_time))
        now = time.perf_counter()
        # The next chunk aims at CHUNK_WALL_TIME, at most twice as long.
        elapsed = max(now - w0, 1e-9)
        per_chunk = max(1, min(int(per_chunk * CHUNK_WALL_TIME / elapsed), 2 * per_chunk))
        crawling = stopper.active and elapsed > 2 * CHUNK_WALL_TIME and per_chunk == 1
        if crawling != monitored:
            if crawling:
                simulator.set_monitor(stopper.monitor)
            else:
                simulator.clear_monitor()
            monitored = crawling
        if not state_is_finite(context):
            raise RuntimeError("non-finite (NaN or Inf) state")
        if progress is not None:
            progress(context.get_time())
        reason = stopper.reason or stopper.why(now)
        if reason:
            return reason
    return ""


def _log(handles: DiagramHandles, simulator: Simulator, wall_time: float,
         stop_reason: str, failed: bool) -> tuple[SimulationLog, bool]:
    """The run's SimulationLog, and whether a non-finite sample was cut: a
    failed run's signals end before the first non-finite sample."""
    context = simulator.get_context()
    integrator = simulator.get_integrator()
    signals = collect_logs(handles, context)
    cut = False
    if failed:
        signals, cut = finite_prefix(signals)
    return SimulationLog(
        signals=signals,
        num_steps=integrator.get_num_steps_taken(),
        num_derivative_evaluations=integrator.get_num_derivative_evaluations(),
        final_time=context.get_time(),
        wall_time=wall_time,
        stop_reason=stop_reason,
    ), cut
