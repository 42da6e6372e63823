"""Figures of one run or of several runs overlaid (the paper's Figs 6–19).

Each figure function takes a :class:`Results` or a sequence of them (one
line style per run, labelled with the run's name) and returns a
matplotlib ``Figure``. Figures are made with ``matplotlib.figure.Figure``
directly, not pyplot, so there is no global state and they render with the
Agg canvas whatever backend is configured.

=================  ==========================================  ==============
kind               shows                                       paper
=================  ==========================================  ==============
joint_tracking     q against q_r (and q_d when they differ)    Figs 6, 7, 11,
                                                               13, 17
ee_tracking        p_ee against p_ee_d, and their difference   Fig 6
tracking_error     q_r − q                                     Figs 8, 14, 18
control_input      τ commanded, against the actuator limits    Figs 9, 15
reference          q_d against q_r, and q_r − q_d              Fig 10
observer           τ_ext against τ̂_ext                         Fig 12
contact_torque     τ_ext (contact + applied) per joint         Fig 19
contact_force      ‖f_contact‖ and its wall-normal component   —
hand_path          the hand in the wall's (tangent, normal)    —
                   plane, and its distance to the wall
=================  ==========================================  ==============
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from drake_admittance.config.scenario import FIGURE_KINDS, Scenario
from drake_admittance.figures.safe_save import save_figure
from drake_admittance.plant.robot_plant import robot_name
from drake_admittance.results.directory import Results
from drake_admittance.results.metrics import wall_frame
from drake_admittance.systems.momentum_observer import MomentumObserverConfig

_COLORS = ("tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown")
_STYLES = ("-", "-.", "--", ":")


def _as_list(results: Results | Sequence[Results]) -> list[Results]:
    items = [results] if isinstance(results, Results) else list(results)
    if not items:
        raise ValueError("results: need at least one run")
    for r in items:
        if not r.ok:
            raise ValueError(f"results: run '{r.name}' has status '{r.status}', nothing to plot")
    return items


def _joints(items: list[Results], joints: Sequence[int] | None) -> list[int]:
    n = items[0].n
    if joints is None or len(joints) == 0:
        joints = items[0].scenario.plot_joints or range(n)
    joints = list(joints)
    for j in joints:
        if not 0 <= j < n:
            raise ValueError(f"joints: joint index must be in [0, {n}), got {j}")
    return joints


def _grid(rows: int, title: str, cols: int = 1) -> tuple[Figure, np.ndarray]:
    fig = Figure(figsize=(7.0 * cols, 1.9 * rows + 0.9), layout="constrained")
    axes = np.atleast_2d(fig.subplots(rows, cols, sharex=True, squeeze=False))
    fig.suptitle(title)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    return fig, axes


def _style(i: int) -> dict:
    return {"color": _COLORS[i % len(_COLORS)], "linestyle": _STYLES[i % len(_STYLES)]}


def _shade_windows(ax, items: list[Results]) -> None:
    """Shades the active window of an applied external torque."""
    for r in items:
        ext = r.scenario.external_torque
        if ext is not None and np.isfinite(ext.t_off):
            ax.axvspan(ext.t_on, ext.t_off, color="0.85", zorder=0)
            return


def _finish(fig: Figure, axes: np.ndarray) -> Figure:
    handles, labels = [], []
    for ax in axes.flat:
        for h, label in zip(*ax.get_legend_handles_labels(), strict=True):
            if label not in labels:
                handles.append(h)
                labels.append(label)
    if handles:
        longest = max(len(label) for label in labels)
        ncols = max(1, min(len(labels), 4, 100 // max(longest, 1)))
        fig.legend(handles, labels, loc="outside lower center", ncols=ncols, fontsize="small")
    return fig


def _label(items: list[Results], r: Results, what: str) -> str:
    return what if len(items) == 1 else f"{what} ({r.name})"


def _joint_name(items, j: int) -> str:
    """Joint j's name, or "joint j+1" when the runs are of different arms."""
    names = {r.joint_names[j] for r in items}
    return names.pop() if len(names) == 1 else f"joint {j + 1}"


def plot_joint_tracking(results, joints=None) -> Figure:
    """q of each run against its reference q_r; q_d where it differs, and
    the measured q (sensors) where it differs from the true one."""
    items = _as_list(results)
    joints = _joints(items, joints)
    fig, axes = _grid(len(joints), "Joint tracking")
    for row, j in enumerate(joints):
        ax = axes[row, 0]
        first = items[0]
        ax.plot(first.t, first.q_d[:, j], color="k", linestyle=":", label="q_d")
        for i, r in enumerate(items):
            if np.max(np.abs(r.q_r[:, j] - r.q_d[:, j])) > 1e-9:
                ax.plot(r.t, r.q_r[:, j], color=_style(i)["color"], linestyle="--",
                        linewidth=1.0, label=_label(items, r, "q_r"))
            ax.plot(r.t, r.q[:, j], **_style(i), label=_label(items, r, "q"))
            if r.q_measured is not None and np.max(
                    np.abs(r.q_measured[:, j] - r.q[:, j])) > 1e-12:
                ax.plot(r.t, r.q_measured[:, j], color=_style(i)["color"], linestyle="-.",
                        linewidth=0.8, label=_label(items, r, "q measured"))
        ax.set_ylabel(f"{_joint_name(items, j)} [rad]")
    return _finish(fig, axes)


def plot_ee_tracking(results) -> Figure:
    """End-effector position p_ee against p_ee_d (from q_d), and p_ee − p_ee_d."""
    items = _as_list(results)
    for r in items:
        if r.p_ee is None or r.p_ee_d is None:
            raise ValueError(f"results: run '{r.name}' has no p_ee/p_ee_d")
    fig, axes = _grid(3, "End-effector tracking (world frame)", cols=2)
    for k, axis in enumerate("xyz"):
        first = items[0]
        axes[k, 0].plot(first.t, first.p_ee_d[:, k], color="k", linestyle=":",
                        label="p_ee_d")
        for i, r in enumerate(items):
            axes[k, 0].plot(r.t, r.p_ee[:, k], **_style(i), label=_label(items, r, "p_ee"))
            axes[k, 1].plot(r.t, r.p_ee[:, k] - r.p_ee_d[:, k], **_style(i),
                            label=_label(items, r, "p_ee − p_ee_d"))
        axes[k, 0].set_ylabel(f"{axis} [m]")
        axes[k, 1].set_ylabel(f"{axis} error [m]")
    return _finish(fig, axes)


def _overlay(results, joints, title: str, values, label: str, unit: str,
             zero_line: bool = False, decorate=None) -> Figure:
    """One axis per joint with ``values(r, j)`` of every run overlaid;
    ``decorate(ax, items, j)``, if given, adds to each axis."""
    items = _as_list(results)
    joints = _joints(items, joints)
    fig, axes = _grid(len(joints), title)
    for row, j in enumerate(joints):
        ax = axes[row, 0]
        for i, r in enumerate(items):
            ax.plot(r.t, values(r, j), **_style(i), label=_label(items, r, label))
        if zero_line:
            ax.axhline(0.0, color="k", linewidth=0.5)
        if decorate is not None:
            decorate(ax, items, j)
        ax.set_ylabel(f"{_joint_name(items, j)} [{unit}]")
    return _finish(fig, axes)


def plot_tracking_error(results, joints=None) -> Figure:
    """q_r − q of each run."""
    return _overlay(results, joints, "Tracking error q_r − q",
                    lambda r, j: r.q_r[:, j] - r.q[:, j], "e_q", "rad", zero_line=True)


def _actuator_limits(ax, items, j) -> None:
    applied = any(r.scenario.saturation.enabled for r in items)
    lower, upper = items[0].scenario.saturation.limits(items[0].n)
    for bound in (lower[j], upper[j]):
        ax.axhline(bound, color="k", linestyle="--", linewidth=0.8,
                   label="actuator limits" if applied else "actuator limits (not applied)")


def plot_control_input(results, joints=None) -> Figure:
    """Commanded τ of each run against the configured actuator limits."""
    return _overlay(results, joints, "Control input (commanded) and actuator limits",
                    lambda r, j: r.tau_cmd[:, j], "τ_cmd", "N·m",
                    decorate=_actuator_limits)


def plot_reference(results, joints=None) -> Figure:
    """The desired q_d against the admittance reference q_r (left) and the
    deviation q_r − q_d (right), with the applied-torque window shaded."""
    items = _as_list(results)
    joints = _joints(items, joints)
    fig, axes = _grid(len(joints), "Trajectory adaptation: q_d and q_r", cols=2)
    for row, j in enumerate(joints):
        left, right = axes[row]
        for ax in (left, right):
            _shade_windows(ax, items)
        left.plot(items[0].t, items[0].q_d[:, j], color="k", linestyle=":", label="q_d")
        for i, r in enumerate(items):
            left.plot(r.t, r.q_r[:, j], **_style(i), label=_label(items, r, "q_r"))
            right.plot(r.t, r.q_r[:, j] - r.q_d[:, j], **_style(i),
                       label=_label(items, r, "q_r − q_d"))
        name = _joint_name(items, j)
        left.set_ylabel(f"{name} [rad]")
        right.set_ylabel(f"{name} q_r − q_d [rad]")
    return _finish(fig, axes)


def plot_observer(results, joints=None) -> Figure:
    """The true external torque τ_ext against the observer's τ̂_ext."""
    items = _as_list(results)
    joints = _joints(items, joints)
    fig, axes = _grid(len(joints), "External torque and its estimate")
    for row, j in enumerate(joints):
        ax = axes[row, 0]
        _shade_windows(ax, items)
        for i, r in enumerate(items):
            color = _style(i)["color"]
            ax.plot(r.t, r.tau_ext[:, j], color=color, linestyle="-",
                    label=_label(items, r, "τ_ext"))
            ax.plot(r.t, r.tau_ext_hat[:, j], color=color, linestyle="--",
                    label=_label(items, r, "τ̂_ext"))
        ax.set_ylabel(f"{_joint_name(items, j)} [N·m]")
    return _finish(fig, axes)


def plot_contact_torque(results, joints=None) -> Figure:
    """The external (contact + applied) joint torque τ_ext of each run."""
    return _overlay(results, joints, "Interaction torque τ_ext",
                    lambda r, j: r.tau_ext[:, j], "τ_ext", "N·m")


def _wall(r: Results):
    o = r.scenario.plant.obstacle
    if o is None or r.p_ee is None:
        raise ValueError(f"results: run '{r.name}' has no obstacle (no wall to plot against)")
    return wall_frame(o.size, o.position, o.rpy_deg, r.p_ee[0])


def plot_contact_force(results, joints=None) -> Figure:
    """The environment's force on the robot: its norm ‖f_contact‖, and its
    normal component n·f_contact (n the wall normal, towards the robot),
    the wall's reaction to the robot's push."""
    items = _as_list(results)
    for r in items:
        if r.contact_force is None:
            raise ValueError(f"results: run '{r.name}' has no contact_force (no obstacle)")
    fig, axes = _grid(2, "Contact force on the robot (world frame)")
    for i, r in enumerate(items):
        n, _, _ = _wall(r)
        axes[0, 0].plot(r.t, np.linalg.norm(r.contact_force, axis=1), **_style(i),
                        label=_label(items, r, "‖f_contact‖"))
        axes[1, 0].plot(r.t, r.contact_force @ n, **_style(i),
                        label=_label(items, r, "n·f_contact"))
    axes[0, 0].set_ylabel("‖f‖ [N]")
    axes[1, 0].set_ylabel("normal force [N]")
    return _finish(fig, axes)


def plot_hand_path(results, joints=None) -> Figure:
    """The hand (end frame) against the wall: left, its path in the plane of
    the wall normal n and the horizontal tangent t, relative to the face;
    right, its distance to the face along n over time. Actual p_ee (solid),
    desired p_ee_d (from q_d, dotted) and, for a task-space admittance, the
    Cartesian reference x_r (dashed). Negative distance: behind the face."""
    items = _as_list(results)
    fig = Figure(figsize=(13.0, 5.0), layout="constrained")
    left, right = fig.subplots(1, 2)
    fig.suptitle("Hand path at the wall")
    n, t_dir, face = _wall(items[0])
    for ax in (left, right):
        ax.grid(True, alpha=0.3)
    left.axhline(0.0, color="k", linewidth=1.5, label="wall face")
    right.axhline(0.0, color="k", linewidth=1.5, label="wall face")
    first = items[0]

    def coords(p):
        d = np.asarray(p) - face
        return d @ t_dir, d @ n

    tt, nn = coords(first.p_ee_d)
    left.plot(tt, nn, color="k", linestyle=":", label="p_ee_d (from q_d)")
    right.plot(first.t, nn, color="k", linestyle=":", label="p_ee_d (from q_d)")
    for i, r in enumerate(items):
        color = _style(i)["color"]
        tt, nn = coords(r.p_ee)
        left.plot(tt, nn, color=color, label=_label(items, r, "p_ee"))
        right.plot(r.t, nn, color=color, label=_label(items, r, "p_ee"))
        if r.x_r is not None:
            tt, nn = coords(r.x_r)
            left.plot(tt, nn, color=color, linestyle="--", linewidth=1.0,
                      label=_label(items, r, "x_r"))
            right.plot(r.t, nn, color=color, linestyle="--", linewidth=1.0,
                       label=_label(items, r, "x_r"))
    left.set_xlabel("along the wall, t [m]")
    left.set_ylabel("distance to the face, n [m]")
    left.set_aspect("equal", adjustable="datalim")
    right.set_xlabel("t [s]")
    right.set_ylabel("distance to the face, n [m]")
    return _finish(fig, np.array([[left, right]]))


FIGURES: dict[str, Callable[..., Figure]] = {
    "joint_tracking": plot_joint_tracking,
    "ee_tracking": lambda results, joints=None: plot_ee_tracking(results),
    "tracking_error": plot_tracking_error,
    "control_input": plot_control_input,
    "reference": plot_reference,
    "observer": plot_observer,
    "contact_torque": plot_contact_torque,
    "contact_force": plot_contact_force,
    "hand_path": plot_hand_path,
}
assert tuple(FIGURES) == FIGURE_KINDS


def default_figures(scenarios: Sequence[Scenario]) -> list[str]:
    """The figures worth drawing for these scenarios when none are listed."""
    kinds = ["joint_tracking", "tracking_error", "control_input"]
    if any(robot_name(s.plant.robot) != "planar" for s in scenarios):
        kinds.append("ee_tracking")
    if any(s.admittance is not None for s in scenarios):
        kinds.append("reference")
    if any(isinstance(s.observer, MomentumObserverConfig) for s in scenarios) and any(
        s.external_torque is not None or s.plant.obstacle is not None for s in scenarios
    ):
        kinds.append("observer")
    if any(s.plant.obstacle is not None for s in scenarios):
        kinds.append("contact_torque")
    return kinds


def save_figures(results: Results | Sequence[Results], directory: str | Path,
                 kinds: Sequence[str] | None = None, joints: Sequence[int] | None = None,
                 dpi: int = 110) -> list[Path]:
    """Draws ``kinds`` (default: the scenarios' ``figures``, else
    :func:`default_figures`) and saves each as ``<kind>.png``."""
    items = _as_list(results)
    if not kinds:
        kinds = items[0].scenario.figures if len(items) == 1 else []
    if not kinds:
        kinds = default_figures([r.scenario for r in items])
    paths = []
    for kind in kinds:
        if kind not in FIGURES:
            raise ValueError(f"figures: unknown figure '{kind}'; valid: {', '.join(FIGURES)}")
        if kind == "ee_tracking" and any(r.p_ee is None for r in items):
            continue
        if kind in ("contact_force", "hand_path") and any(
                r.contact_force is None or r.p_ee is None for r in items):
            continue
        fig = FIGURES[kind](items, joints)
        path = Path(directory) / f"{kind}.png"
        save_figure(fig, path, dpi=dpi)
        paths.append(path)
    return paths
