"""Every signal a run records, declared once.

Each :class:`Signal` names one array of the logs (time along the first axis,
N samples, n joints): its unit, its shape, which runs have it and where it
comes from. The diagram's loggers (:func:`logged_wires`), the collection of
the logs (:func:`split_logs`), the derived signals (:data:`DERIVED`), the
results loader's checks (:func:`check_signals`) and the documentation table
(:func:`signals_table`) all read :data:`SIGNALS`.

A signal comes from one of:

- a *wire* of the diagram: an output port that the builder names (``x``,
  ``q_r``, ``tau_cmd``, …) and logs with one VectorLogSink per wire;
  ``columns`` picks a part of the wire (q and v are the halves of x);
- a derivation from other signals after the run (``derived_from``: p_ee
  from q by forward kinematics);
- the loggers' sample times (``t``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


class SignalError(ValueError):
    """Signals that do not follow the registry's names or shapes."""


@dataclass(frozen=True)
class Signal:
    """One logged (or derived) signal."""

    name: str
    unit: str
    # Allowed widths of the second axis: "n" (one per joint), an int, or a
    # tuple of ints; None for the 1-D time axis.
    width: str | int | tuple[int, ...] | None
    description: str
    # Which runs have it.
    variants: str
    # Every results log must hold it (a loader refuses one without it).
    required: bool = False
    # The diagram wire it is logged from, or "" for t and derived signals.
    wire: str = ""
    # (start, stop) in units of n of the wire's entries, when the signal is a
    # part of it; None: the whole wire.
    columns: tuple[int, int] | None = None
    # For a derived signal, the joint-position signal whose end-frame world
    # position it is (forward kinematics of the nominal model, after the run).
    derived_from: str = ""
    # How: the port or the derivation, for the documentation.
    source: str = ""

    def widths(self, n: int) -> tuple[int, ...]:
        """The allowed widths for a robot of n joints (empty for t)."""
        if self.width is None:
            return ()
        if self.width == "n":
            return (n,)
        if isinstance(self.width, int):
            return (self.width,)
        return tuple(self.width)

    @property
    def shape(self) -> str:
        """The shape rule, e.g. "[N, n]", "[N, 3 or 6]"."""
        if self.width is None:
            return "[N]"
        if isinstance(self.width, tuple):
            return f"[N, {' or '.join(str(w) for w in self.width)}]"
        return f"[N, {self.width}]"


EVERY_RUN = "every run"

SIGNALS: tuple[Signal, ...] = (
    Signal("t", "s", None, "sample times of the logs", EVERY_RUN, required=True,
           source="the loggers' sample times (every log_period)"),
    Signal("q", "rad", "n", "joint positions", EVERY_RUN, required=True,
           wire="x", columns=(0, 1), source="plant state output, first half"),
    Signal("v", "rad/s", "n", "joint velocities", EVERY_RUN, required=True,
           wire="x", columns=(1, 2), source="plant state output, second half"),
    Signal("q_d", "rad", "n", "desired joint trajectory", EVERY_RUN, required=True,
           wire="q_d", source="trajectory.q_d"),
    Signal("q_r", "rad", "n", "reference the controller tracks", EVERY_RUN, required=True,
           wire="q_r", source="admittance.q_r, or trajectory.q_d without admittance"),
    Signal("tau_cmd", "N·m", "n", "commanded torque before saturation", EVERY_RUN,
           required=True, wire="tau_cmd",
           source="controller.tau (through control_hold for a custom sampled controller)"),
    Signal("tau_applied", "N·m", "n", "torque the actuators apply", EVERY_RUN, required=True,
           wire="tau_applied", source="Sat(τ), plus G_nom(q) with gravity compensation "
                                      "(delayed with sensors.delay_periods)"),
    Signal("q_measured", "rad", "n", "joint positions the controller side measures",
           "with sensors", wire="x_measured", columns=(0, 1),
           source="encoders and position noise of the true q (sensors)"),
    Signal("v_measured", "rad/s", "n", "joint velocities the controller side measures",
           "with sensors", wire="x_measured", columns=(1, 2),
           source="the filtered finite difference of q_measured, or the true v (sensors)"),
    Signal("tau_measured", "N·m", "n", "torque the observer is fed", "with sensors",
           wire="tau_measured", source="tau_applied plus torque noise (sensors)"),
    Signal("tau_sent", "N·m", "n", "torque sent to the actuators, before the delay",
           "with an actuation delay", wire="tau_sent",
           source="Sat(τ) (+ G_nom(q)) before sensors.delay_periods"),
    Signal("tau_ext", "N·m", "n", "true external torque (contact + applied)", EVERY_RUN,
           required=True, wire="tau_ext",
           source="the plant's contact torque plus the applied external torque"),
    Signal("tau_ext_hat", "N·m", "n", "estimated external torque", EVERY_RUN, required=True,
           wire="tau_ext_hat",
           source="observer.tau_ext_hat (tau_ext, or zeros, for the ground-truth and zero "
                  "observers)"),
    Signal("xi", "N·m", "n", "saturation compensator state ξ", "with a compensator",
           wire="xi", source="compensator.xi"),
    Signal("weights_norm", "—", 3, "‖Ŵ_D‖, ‖Ŵ_C‖, ‖Ŵ_G‖ (Frobenius; the weights' own units)",
           "with an adaptive NN or adaptive impedance controller", wire="weights_norm",
           source="controller.weights_norm"),
    Signal("p_ee", "m", 3, "end-frame position in world", EVERY_RUN,
           derived_from="q", source="forward kinematics of q (nominal model)"),
    Signal("p_ee_d", "m", 3, "desired end-frame position in world", EVERY_RUN,
           derived_from="q_d", source="forward kinematics of q_d (nominal model)"),
    Signal("contact_force", "N", 3, "the environment's force on the robot, world",
           "with an obstacle", wire="contact_force",
           source="contact_force (sum of the plant's contact results)"),
    Signal("x_r", "m", 3, "Cartesian reference position", "with the task-space admittance",
           wire="x_r", source="admittance.x_r"),
    Signal("x_d", "m", 3, "desired end-frame position", "with the task-space admittance",
           wire="x_d", source="admittance.x_d"),
    Signal("f_hat", "N, N·m", (3, 6), "estimated force, then moment",
           "with the task-space admittance", wire="f_hat", source="admittance.f_hat"),
    Signal("sigma_min", "m/rad", 1, "smallest singular value of the wrench Jacobian J(q)",
           "with the task-space admittance", wire="sigma_min",
           source="admittance.sigma_min"),
)

BY_NAME: dict[str, Signal] = {s.name: s for s in SIGNALS}
NAMES: tuple[str, ...] = tuple(BY_NAME)
DERIVED: tuple[Signal, ...] = tuple(s for s in SIGNALS if s.derived_from)


def logged_wires() -> tuple[str, ...]:
    """The diagram wires that get a logger, each once, in registry order."""
    return tuple(dict.fromkeys(s.wire for s in SIGNALS if s.wire))


def split_logs(logs: dict[str, np.ndarray], n: int) -> dict[str, np.ndarray]:
    """The signals of the logged wires ``logs`` (wire name → [N, width]):
    each registry signal whose wire was logged, with its columns."""
    out = {}
    for s in SIGNALS:
        if s.wire in logs:
            data = logs[s.wire]
            out[s.name] = data if s.columns is None else (
                data[:, s.columns[0] * n : s.columns[1] * n])
    return out


def check_signals(signals: dict[str, np.ndarray], n: int) -> None:
    """Raises SignalError unless ``signals`` has every signal of every run,
    only registry names, and each with its shape (N samples as t has)."""
    if "t" not in signals:
        raise SignalError("t: missing")
    t = np.asarray(signals["t"])
    if t.ndim != 1 or t.size == 0:
        raise SignalError(f"t: must be a non-empty 1-D array, got shape {t.shape}")
    N = t.size
    for s in SIGNALS:
        if s.required and s.name not in signals:
            raise SignalError(f"{s.name}: missing")
    for name, value in signals.items():
        if name == "t":
            continue
        if name not in BY_NAME:
            raise SignalError(f"{name}: unknown signal")
        widths = BY_NAME[name].widths(n)
        shape = np.shape(value)
        if len(shape) != 2 or shape[0] != N or shape[1] not in widths:
            expected = (N, widths[0]) if len(widths) == 1 else f"(N, w) with N = {N}, w in {widths}"
            raise SignalError(f"{name}: expected shape {expected}, got {shape}")


def signals_table() -> str:
    """The registry as a Markdown table (name, shape, unit, meaning, which
    runs, source), for the documentation."""
    rows = ["| signal | shape | unit | meaning | present | source |",
            "|---|---|---|---|---|---|"]
    for s in SIGNALS:
        rows.append(f"| `{s.name}` | {s.shape} | {s.unit} | {s.description} | "
                    f"{s.variants} | {s.source} |")
    return "\n".join(rows) + "\n"
