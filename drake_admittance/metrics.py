"""Metrics of a run: pure functions of logged signals (numpy arrays, time
along the first axis), and :func:`compute_metrics`, which gathers them into
the JSON-ready dictionary written as ``metrics.json``.

Every metric except the run statistics uses the samples with
t >= ``transient`` only. Units follow the signals: rad, N·m, m.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np


def after(t: np.ndarray, transient: float) -> np.ndarray:
    """Boolean mask of the samples with t >= transient; at least the last
    sample, so every metric is defined."""
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise ValueError(f"t: must be a non-empty 1-D array, got shape {t.shape}")
    mask = t >= transient
    if not mask.any():
        mask[-1] = True
    return mask


def rms(x: np.ndarray) -> np.ndarray:
    """Root mean square along time, per column."""
    x = np.asarray(x, dtype=float)
    return np.sqrt(np.mean(x * x, axis=0))


def max_abs(x: np.ndarray) -> np.ndarray:
    """Largest magnitude along time, per column."""
    return np.max(np.abs(np.asarray(x, dtype=float)), axis=0)


def tracking_error(q_r: np.ndarray, q: np.ndarray) -> dict[str, np.ndarray]:
    """RMS and max |q_r − q| per joint [rad]."""
    e = np.asarray(q_r) - np.asarray(q)
    return {"rms": rms(e), "max_abs": max_abs(e)}


def error_range(p: np.ndarray, p_d: np.ndarray) -> dict[str, np.ndarray]:
    """Min and max of p − p_d per axis (the paper's end-effector error ranges)."""
    e = np.asarray(p) - np.asarray(p_d)
    return {"min": e.min(axis=0), "max": e.max(axis=0)}


def saturation_fraction(tau: np.ndarray, tau_min: np.ndarray, tau_max: np.ndarray
                        ) -> np.ndarray:
    """Fraction of samples per joint with the command outside [tau_min, tau_max].

    The log is uniformly sampled, so this is the fraction of time."""
    tau = np.asarray(tau, dtype=float)
    outside = (tau > np.asarray(tau_max)) | (tau < np.asarray(tau_min))
    return outside.mean(axis=0)


def observer_error(tau_ext_hat: np.ndarray, tau_ext: np.ndarray) -> dict[str, np.ndarray]:
    """RMS and max |τ̂_ext − τ_ext| per joint [N·m]."""
    e = np.asarray(tau_ext_hat) - np.asarray(tau_ext)
    return {"rms": rms(e), "max_abs": max_abs(e)}


def peak_torque(tau: np.ndarray) -> dict[str, np.ndarray | float]:
    """Peak |τ| per joint and peak Euclidean norm ‖τ‖ over time [N·m]."""
    tau = np.asarray(tau, dtype=float)
    return {"per_joint": max_abs(tau), "norm": float(np.max(np.linalg.norm(tau, axis=1)))}


def _jsonable(value):
    """Arrays to lists, non-finite floats to None (JSON has no NaN)."""
    if isinstance(value, Mapping):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        value = float(value)
        return value if np.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def compute_metrics(
    signals: Mapping[str, np.ndarray],
    *,
    transient: float,
    tau_min: np.ndarray,
    tau_max: np.ndarray,
    saturation_enabled: bool,
) -> dict:
    """The metrics of one run as a JSON-ready dict.

    ``signals`` holds at least t, q, q_r, tau_cmd, tau_applied, tau_ext,
    tau_ext_hat; p_ee and p_ee_d [N, 3], xi and weights_norm when present.
    ``tau_min``/``tau_max`` are the configured actuator limits [N·m]; the
    saturation fraction is measured against them even when the saturation
    block is disabled (then it is the fraction of time the unconstrained
    command would be clipped).
    """
    t = np.asarray(signals["t"], dtype=float)
    mask = after(t, transient)

    def s(name):
        return np.asarray(signals[name], dtype=float)[mask]

    out: dict = {
        "window": {"t_start": float(t[mask][0]), "t_end": float(t[mask][-1]),
                   "num_samples": int(mask.sum())},
        "tracking_error": tracking_error(s("q_r"), s("q")),
        "desired_deviation": {"max_abs": max_abs(s("q_r") - s("q_d"))},
        "saturation": {
            "enabled": bool(saturation_enabled),
            "tau_min": np.asarray(tau_min, dtype=float),
            "tau_max": np.asarray(tau_max, dtype=float),
            "fraction": saturation_fraction(s("tau_cmd"), tau_min, tau_max),
            # Including the transient, where the initial error saturates most.
            "fraction_whole_run": saturation_fraction(
                np.asarray(signals["tau_cmd"], dtype=float), tau_min, tau_max
            ),
        },
        "control": {
            "peak_abs_tau_cmd": max_abs(s("tau_cmd")),
            "peak_abs_tau_applied": max_abs(s("tau_applied")),
        },
        "observer_error": observer_error(s("tau_ext_hat"), s("tau_ext")),
        "external_torque": peak_torque(s("tau_ext")),
    }
    if "p_ee" in signals and "p_ee_d" in signals:
        out["ee_error"] = error_range(s("p_ee"), s("p_ee_d"))
    if "xi" in signals:
        out["compensator"] = {"max_abs_xi": max_abs(s("xi"))}
    if "weights_norm" in signals:
        out["weights_norm"] = {"final": np.asarray(signals["weights_norm"])[-1],
                               "max": np.max(np.asarray(signals["weights_norm"]), axis=0)}
    return _jsonable(out)


def run_statistics(*, wall_time: float, simulated_time: float, num_steps: int,
                   num_derivative_evaluations: int) -> dict:
    """Wall time [s], real-time factor, integrator steps and derivative
    evaluations, JSON-ready."""
    rtf = simulated_time / wall_time if wall_time > 0 else float("nan")
    return _jsonable({
        "wall_time": wall_time,
        "simulated_time": simulated_time,
        "real_time_factor": rtf,
        "num_steps": int(num_steps),
        "num_derivative_evaluations": int(num_derivative_evaluations),
    })
