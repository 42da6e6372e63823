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


def pulse_metrics(t: np.ndarray, tau_ext: np.ndarray, tau_ext_hat: np.ndarray,
                  deviation: np.ndarray) -> dict | None:
    """How an external torque episode is seen, on the joint j with the
    largest true |τ_ext| (None without one): the true peak, the estimate's
    peak while the true torque is above half its peak (the "on" samples),
    their ratio, the rise delay (the first time τ̂_j reaches half the true
    peak, with its sign, after τ_ext_j does; None if it never does) and
    the admittance's deflection max |q_r − q_d| on j over the on samples."""
    peaks = max_abs(tau_ext)
    j = int(np.argmax(peaks))
    peak = float(peaks[j])
    if not peak > 1e-9:
        return None
    true_j = tau_ext[:, j]
    on = np.abs(true_j) >= 0.5 * peak
    first = int(np.argmax(on))
    sign = np.sign(true_j[first])
    risen = (sign * tau_ext_hat[:, j] >= 0.5 * peak) & (np.arange(t.size) >= first)
    delay = float(t[int(np.argmax(risen))] - t[first]) if risen.any() else None
    estimate = float(np.max(np.abs(tau_ext_hat[on, j])))
    return {"joint": j, "peak_true": peak, "peak_estimate": estimate,
            "estimate_ratio": estimate / peak, "rise_delay": delay,
            "deflection": float(np.max(np.abs(deviation[on, j])))}


def peak_torque(tau: np.ndarray) -> dict[str, np.ndarray | float]:
    """Peak |τ| per joint and peak Euclidean norm ‖τ‖ over time [N·m]."""
    tau = np.asarray(tau, dtype=float)
    return {"per_joint": max_abs(tau), "norm": float(np.max(np.linalg.norm(tau, axis=1)))}


def wall_frame(size, position, rpy_deg, p_ref) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The wall of a box obstacle: its thinnest side's face towards ``p_ref``.

    Returns (n, t, p_face): the unit normal n of that face, pointing from the
    box towards ``p_ref`` (the hand's start); a unit tangent t, horizontal
    (⊥ n and the world z axis; the world x axis if n is vertical); and a
    point on the face [m]. ``size`` [3] m, ``position`` [3] m (centre),
    ``rpy_deg`` [3] deg, as in ObstacleConfig.
    """
    from pydrake.math import RollPitchYaw

    R = RollPitchYaw(np.radians(np.asarray(rpy_deg, dtype=float))).ToRotationMatrix().matrix()
    size = np.asarray(size, dtype=float)
    centre = np.asarray(position, dtype=float)
    k = int(np.argmin(size))
    n = R[:, k].copy()
    if n @ (np.asarray(p_ref, dtype=float) - centre) < 0:
        n = -n
    t = np.cross([0.0, 0.0, 1.0], n)
    if np.linalg.norm(t) < 1e-9:
        t = np.array([1.0, 0.0, 0.0])
    t /= np.linalg.norm(t)
    return n, t, centre + 0.5 * size[k] * n


def wall_metrics(signals: Mapping[str, np.ndarray], mask: np.ndarray, normal: np.ndarray,
                 contact_threshold: float = 0.5) -> dict:
    """Contact force and the hand's motion relative to a wall of normal n.

    - ``peak_contact_force``: max ‖f_contact‖ [N]; ``peak_normal_force``:
      max of n·f_contact, the wall's normal reaction on the robot (as large
      as the robot's push into the face) [N].
    - ``normal_yield_max``: max of n·(p_ee − p_ee_d) [m], how far the hand
      stays back from its desired position along the normal (positive: on
      the robot's side); ``reference_normal_yield_max``: the same for
      n·(x_r − x_d) of a task-space admittance.
    - ``tangential_error_rms``: RMS of ‖(I − nnᵀ)(p_ee − p_ee_d)‖ [m], the
      tracking error in the wall's plane; ``..._in_contact`` over the samples
      with ‖f_contact‖ > ``contact_threshold`` N (NaN if there are none).
    """
    n = np.asarray(normal, dtype=float)
    f = np.asarray(signals["contact_force"], dtype=float)[mask]
    norm = np.linalg.norm(f, axis=1)
    out: dict = {"normal": n, "peak_contact_force": float(norm.max()),
                 "peak_normal_force": float(np.max(f @ n))}
    if "p_ee" in signals and "p_ee_d" in signals:
        e = (np.asarray(signals["p_ee"]) - np.asarray(signals["p_ee_d"]))[mask]
        e_t = np.linalg.norm(e - np.outer(e @ n, n), axis=1)
        contact = norm > contact_threshold
        out["normal_yield_max"] = float(np.max(e @ n))
        out["tangential_error_rms"] = float(np.sqrt(np.mean(e_t**2)))
        out["tangential_error_rms_in_contact"] = (
            float(np.sqrt(np.mean(e_t[contact] ** 2))) if contact.any() else float("nan"))
        out["contact_fraction"] = float(contact.mean())
    if "x_r" in signals and "x_d" in signals:
        d = (np.asarray(signals["x_r"]) - np.asarray(signals["x_d"]))[mask]
        out["reference_normal_yield_max"] = float(np.max(d @ n))
    return out


def contact_episodes(force_norm: np.ndarray, on: float = 0.5, off: float = 0.1) -> int:
    """The number of separate contact episodes: intervals where ‖f‖ rises
    above ``on`` N, each ending when it falls below ``off`` N (hysteresis,
    so noise around one level is not counted as bounces)."""
    count, touching = 0, False
    for f in np.asarray(force_norm, dtype=float):
        if not touching and f > on:
            count, touching = count + 1, True
        elif touching and f < off:
            touching = False
    return count


def contact_metrics(t: np.ndarray, force: np.ndarray, stiffness: float,
                    steady_fraction: float = 0.1) -> dict:
    """Contact episodes (bounces) and the steady penetration.

    - ``episodes``: :func:`contact_episodes` of ‖f_contact‖;
    - ``steady_force``: the mean ‖f_contact‖ over the last ``steady_fraction``
      of the window [N];
    - ``steady_penetration``: that force over the contact's point stiffness
      k, the depth δ = f/k of the compliant point contact at rest (its
      Hunt–Crossley dissipation term vanishes with δ̇) [m].
    """
    t = np.asarray(t, dtype=float)
    norm = np.linalg.norm(np.asarray(force, dtype=float), axis=1)
    tail = t >= t[-1] - steady_fraction * (t[-1] - t[0])
    steady = float(np.mean(norm[tail]))
    return {"episodes": contact_episodes(norm), "steady_force": steady,
            "steady_penetration": steady / stiffness}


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
    wall_normal: np.ndarray | None = None,
    contact_stiffness: float | None = None,
) -> dict:
    """The metrics of one run as a JSON-ready dict.

    ``signals`` holds at least t, q, q_r, tau_cmd, tau_applied, tau_ext,
    tau_ext_hat; p_ee and p_ee_d [N, 3], xi and weights_norm when present.
    ``tau_min``/``tau_max`` are the configured actuator limits [N·m]; the
    saturation fraction is measured against them even when the saturation
    block is disabled (then it is the fraction of time the unconstrained
    command would be clipped).

    With a non-zero external torque: ``pulse`` (:func:`pulse_metrics`).
    With a ``contact_force`` signal: ``contact_force`` (peak ‖f‖ and per
    axis; with ``contact_stiffness`` also the episodes and steady
    penetration of :func:`contact_metrics`); with ``wall_normal`` as well:
    ``wall`` (:func:`wall_metrics`).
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
    pulse = pulse_metrics(t[mask], s("tau_ext"), s("tau_ext_hat"), s("q_r") - s("q_d"))
    if pulse is not None:
        out["pulse"] = pulse
    if "p_ee" in signals and "p_ee_d" in signals:
        out["ee_error"] = error_range(s("p_ee"), s("p_ee_d"))
    if "contact_force" in signals:
        f = s("contact_force")
        out["contact_force"] = {"peak_norm": float(np.max(np.linalg.norm(f, axis=1))),
                                "peak_abs": max_abs(f)}
        if contact_stiffness is not None:
            out["contact_force"].update(contact_metrics(t[mask], f, contact_stiffness))
        if wall_normal is not None:
            out["wall"] = wall_metrics(signals, mask, wall_normal)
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
