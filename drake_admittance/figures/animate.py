"""A replay page of a results directory: ``animation.html``.

:func:`write_animation` reads a results directory (``scenario.yaml`` and
``log.npz``; see :mod:`drake_admittance.results.directory`), or a
comparison directory, and writes ``DIR/animation.html``: one self-contained
Meshcat page (no server, nothing fetched from the network) that replays the
logged motion in real time with Meshcat's animation controls (play, pause,
time slider). Nothing is simulated: the replay builds its own plant and
SceneGraph from the scenario and sets them to the logged positions.

The page shows, per run:

- the robot at the logged joint positions ``q``;
- the obstacle;
- a translucent green "ghost" of the reference the controller tracks:
  ``q_r`` (the admittance's output), or ``q_d`` when the admittance is off;
- with the admittance on, a translucent blue ghost of ``q_d``, so the
  yield (q_r away from q_d) is visible;
- the logged contact force (``contact_force``, the environment's force on
  the robot) as an amber arrow from the contact point, with the arrow's
  scale written in the page's caption;
- the desired hand path ``x_d`` as a purple line (task-space scenarios).

The members of a comparison stand side by side, in the caption's order
from left to right.

Frames: at most :data:`FRAMES_PER_SECOND` a second of simulated time, each
the log sample nearest to its frame time. A run that failed or was
interrupted is replayed up to where its log ends (up to its last finite
joint positions). An existing ``animation.html`` of the directory is
replaced: it is a file generated from the directory's own logs.
"""

from __future__ import annotations

import html as html_lib
import logging
import math
import os
import shutil
import subprocess
import tempfile
import uuid
from pathlib import Path

import numpy as np
from pydrake.geometry import (
    Cylinder,
    Meshcat,
    MeshcatAnimation,
    MeshcatCone,
    MeshcatParams,
    Rgba,
)
from pydrake.math import RigidTransform, RotationMatrix

from drake_admittance.figures.replay import (
    FORCE_SHOWN_ABOVE,
    FRAMES_PER_SECOND,
    ReplayFrames,
    _load,
    replay_frames,
)
from drake_admittance.results.comparison import is_comparison_dir, read_summary
from drake_admittance.results.directory import (
    Results,
    ResultsError,
)
from drake_admittance.results.store import record_files

ANIMATION_FILE = "animation.html"
# The longest arrow, at the largest logged force, is at most this long [m].
MAX_ARROW_LENGTH = 0.4
GHOST_RGBA = (0.2, 0.75, 0.3, 0.28)
DESIRED_RGBA = (0.35, 0.55, 1.0, 0.22)
FORCE_RGBA = (1.0, 0.7, 0.0, 1.0)
PATH_RGBA = (0.65, 0.1, 0.8, 1.0)
ROOT = "/replay"
# Arrow geometry [m]: shaft radius, head length and radius.
_SHAFT_RADIUS, _HEAD_LENGTH, _HEAD_RADIUS = 0.007, 0.04, 0.018
# Ghost geometry is drawn this much larger than the robot's.
_GHOST_INFLATION = {"reference": 1.02, "desired": 1.04}
# Camera direction (from the scene's centre towards the camera), per robot.
_VIEW = {"baxter": (0.9, 0.9, 1.0), "planar": (0.35, -0.55, 1.0), "iiwa14": (1.0, -0.8, 0.6),
         "panda": (1.0, -0.8, 0.6)}


def force_scale(max_force: float) -> float:
    """Arrow length per newton [m/N]: 1, 2 or 5 times a power of ten, the
    largest with ``max_force`` drawn at most MAX_ARROW_LENGTH long."""
    if not max_force > 0:
        return 0.01
    raw = MAX_ARROW_LENGTH / max_force
    exponent = math.floor(math.log10(raw))
    for mantissa in (5.0, 2.0, 1.0):
        if mantissa * 10.0**exponent <= raw * (1 + 1e-12):
            return mantissa * 10.0**exponent
    return 10.0**exponent


def _rgba(values) -> Rgba:
    return Rgba(*values)


def _arrow_pose(force: np.ndarray, tail: np.ndarray) -> RigidTransform:
    direction = force / np.linalg.norm(force)
    return RigidTransform(RotationMatrix.MakeFromOneVector(direction, 2), tail)


def _add_run(meshcat: Meshcat, animation: MeshcatAnimation, run: ReplayFrames, scale: float,
             start_frame: int | None) -> None:
    prefix = f"{ROOT}/{run.name}"
    meshcat.SetTransform(prefix, RigidTransform(run.offset))
    # The static scene shows frame `start` (the first unless asked otherwise).
    start = 0 if start_frame is None else int(np.searchsorted(run.frame_numbers, start_frame))
    start = min(start, run.num_frames - 1)
    for v in run.visuals:
        for group, rgba, poses in (("robot", v.rgba, None),
                                   ("reference", _rgba(GHOST_RGBA), run.ghost_poses),
                                   ("desired", _rgba(DESIRED_RGBA), run.desired_poses)):
            if poses is not None and v.body not in poses:
                continue
            where = "obstacle" if v.body == "world" else f"{group}/{v.body}"
            path = f"{prefix}/{where}/{v.name}"
            meshcat.SetObject(path, v.shape, rgba)
            if group == "robot":
                meshcat.SetTransform(path, v.X_BG)
            else:  # a little larger, so coincident surfaces do not flicker
                X = v.X_BG.GetAsMatrix4()
                X[:3, :3] *= _GHOST_INFLATION[group]
                meshcat.SetTransform(path, np.asfortranarray(X))
    for body, X in run.static_poses.items():
        if body != "world":
            meshcat.SetTransform(f"{prefix}/robot/{body}", RigidTransform(X))
    for group, poses in (("robot", run.body_poses), ("reference", run.ghost_poses),
                         ("desired", run.desired_poses)):
        for body, X in poses.items():
            path = f"{prefix}/{group}/{body}"
            meshcat.SetTransform(path, RigidTransform(X[start]))
            for k, frame in enumerate(run.frame_numbers):
                animation.SetTransform(int(frame), path, RigidTransform(X[k]))
    if run.x_d is not None and len(run.x_d) > 1:
        meshcat.SetLine(f"{prefix}/x_d", np.asfortranarray(run.x_d.T), 2.0, _rgba(PATH_RGBA))
    if run.force is not None:
        _add_arrow(meshcat, animation, run, scale, start, f"{prefix}/contact_force")


def _add_arrow(meshcat, animation, run: ReplayFrames, scale: float, start: int,
               path: str) -> None:
    rgba = _rgba(FORCE_RGBA)
    meshcat.SetObject(f"{path}/shaft/cylinder", Cylinder(_SHAFT_RADIUS, 1.0), rgba)
    meshcat.SetTransform(f"{path}/shaft/cylinder", RigidTransform([0.0, 0.0, 0.5]))
    meshcat.SetObject(f"{path}/head/cone", MeshcatCone(_HEAD_LENGTH, _HEAD_RADIUS,
                                                        _HEAD_RADIUS), rgba)
    meshcat.SetTransform(f"{path}/head/cone",
                         RigidTransform(RotationMatrix.MakeXRotation(math.pi),
                                        [0.0, 0.0, _HEAD_LENGTH]))
    last = RigidTransform()
    for k, frame in enumerate(run.frame_numbers):
        f = run.force[k]
        shown = bool(np.isfinite(run.contact_point[k]).all())
        if shown:
            last = _arrow_pose(f, run.contact_point[k])
        shaft = max(np.linalg.norm(f) * scale - _HEAD_LENGTH, 1e-4) if shown else 1e-4
        frame = int(frame)
        animation.SetTransform(frame, path, last)
        animation.SetProperty(frame, path, "visible", shown)
        animation.SetProperty(frame, f"{path}/shaft", "scale", [1.0, 1.0, shaft])
        animation.SetTransform(frame, f"{path}/head", RigidTransform([0.0, 0.0, shaft]))
        if k == start:
            meshcat.SetTransform(path, last)
            meshcat.SetProperty(path, "visible", shown)
            meshcat.SetProperty(f"{path}/shaft", "scale", [1.0, 1.0, shaft])
            meshcat.SetTransform(f"{path}/head", RigidTransform([0.0, 0.0, shaft]))


def _layout(runs: list[ReplayFrames]) -> tuple[np.ndarray, np.ndarray]:
    """Sets each run's offset (side by side, left to right as seen from the
    camera) and returns the camera's position and target."""
    view = np.asarray(_VIEW.get(runs[0].robot, (1.0, -0.5, 0.8)), dtype=float)
    view /= np.linalg.norm(view)
    right = np.cross(-view, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    extents = [np.ptp(run.points() @ right) for run in runs]
    spacing = max(extents) + 0.3
    for i, run in enumerate(runs):
        run.offset = (i - (len(runs) - 1) / 2) * spacing * right
    pts = np.concatenate([run.points() + run.offset for run in runs])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    target = 0.5 * (lo + hi)
    radius = max(0.5 * np.linalg.norm(hi - lo), 0.2)
    distance = 1.0 * (radius + 0.05) / math.sin(math.radians(37.5))
    camera = target + distance * view
    target = target - [0.0, 0.0, 0.3 * radius]  # the scene a little above the caption
    return camera, target


def _caption(runs: list[ReplayFrames], scale: float, skipped: list[str],
             start_time: float | None = None) -> str:
    e = html_lib.escape
    lines = []
    if start_time is not None:
        lines.append(f"<b>Paused at t = {runs[0].t[0] + start_time:.3f} s</b> (press play "
                     "to replay "
                     "from the start)")
    if len(runs) > 1:
        lines.append("<b>Left to right:</b> " + ", ".join(e(r.name) for r in runs))
    for r in runs:
        status = "" if r.status == "ok" else f" — status <b>{e(r.status)}</b>"
        end = f"; replay ends at t = {r.t[-1]:.3f} s"
        if r.note:
            end += f" ({e(r.note)})"
        lines.append(f"<b>{e(r.name)}</b>{status}: t = {r.t[0]:.3f}–{r.log_end:.3f} s "
                     f"logged{end}; ghost: {r.reference}")
    for name in skipped:
        lines.append(f"<b>{e(name)}</b>: nothing logged; not shown")
    refs = sorted({r.reference for r in runs})
    ghost = " / ".join(refs)
    legend = [
        "Solid robot: the logged joint positions q.",
        f"Translucent green: the reference the controller tracks ({ghost}; q_r is the "
        "admittance's output, q_d the desired trajectory when the admittance is off).",
    ]
    if any(r.desired_poses for r in runs):
        legend.append("Translucent blue (with the admittance on): the desired trajectory q_d, "
                      "from which the reference yields.")
    if any(r.force is not None for r in runs):
        legend.append(
            f"Amber arrow: the contact force on the robot, from the contact point; "
            f"<b>1 cm = {0.01 / scale:.3g} N</b> ({scale * 1000:.3g} mm per N); "
            f"not drawn below {FORCE_SHOWN_ABOVE:g} N.")
    if any(r.x_d is not None for r in runs):
        legend.append("Purple line: the desired hand path x_d.")
    legend.append(f"Real-time playback at up to {FRAMES_PER_SECOND} frames/s; "
                  "Open Controls → Animations: play, pause, time slider.")
    body = "<br>".join(lines + legend)
    return ('<div id="drake-admittance-caption" style="position: fixed; left: 8px; '
            'bottom: 8px; max-width: 44vw; padding: 5px 8px; z-index: 10; '
            'font: 12px/1.3 sans-serif; color: #111; background: rgba(255,255,255,0.82); '
            f'border-radius: 4px;">{body}</div>')


def render_page(runs: list[ReplayFrames], caption: str, title: str, scale: float,
            start_time: float | None) -> tuple[str, int]:
    """The static page of the runs, and the port its Meshcat server used
    (closed on return)."""
    drake_log = logging.getLogger("drake")
    level = drake_log.level
    drake_log.setLevel(logging.WARNING)  # not the "listening at" line of a server we close
    try:
        meshcat = Meshcat(MeshcatParams(host="localhost", port=0, show_stats_plot=False))
    finally:
        drake_log.setLevel(level)
    try:
        port = meshcat.port()
        animation = MeshcatAnimation(FRAMES_PER_SECOND)
        animation.set_autoplay(start_time is None)
        animation.set_loop_mode(MeshcatAnimation.LoopMode.kLoopRepeat)
        animation.set_repetitions(1)
        start_frame = None if start_time is None else round(start_time * FRAMES_PER_SECOND)
        camera, target = _layout(runs)
        for run in runs:
            _add_run(meshcat, animation, run, scale, start_frame)
        meshcat.SetAnimation(animation)
        meshcat.SetCameraPose(camera, target)
        meshcat.SetProperty("/Axes", "visible", False)
        page = meshcat.StaticHtml()
    finally:
        del meshcat  # stops its server and closes the port
    if "<body>" not in page:
        raise RuntimeError("Meshcat.StaticHtml(): no <body> to put the caption in")
    page = page.replace("<body>", "<body>\n" + caption, 1)
    page = page.replace("<title>Drake MeshCat</title>",
                        f"<title>{html_lib.escape(title)}</title>", 1)
    return page, port


def _members(directory: Path) -> tuple[list[Results], str]:
    if is_comparison_dir(directory):
        summary = read_summary(directory)
        return [_load(directory / name) for name in summary["scenarios"]], directory.name
    results = _load(directory)
    return [results], results.name


def animation_html(directory: str | Path, *, start_time: float | None = None
                   ) -> tuple[str, list[ReplayFrames]]:
    """The page of a results or comparison directory, and the frames it
    shows. With ``start_time`` [s from the log's start] the page opens
    paused at that time instead of playing (for still pictures)."""
    directory = Path(directory)
    if not directory.is_dir():
        raise ResultsError(f"{directory}: not a directory")
    members, title = _members(directory)
    runs, skipped = [], []
    for results in members:
        if results.t is None and len(members) > 1:
            skipped.append(results.name)
            continue
        runs.append(replay_frames(results))
    if not runs:
        raise ResultsError(f"{directory}: no member logged anything; nothing to animate")
    forces = [np.linalg.norm(r.force, axis=1).max() for r in runs
              if r.force is not None and len(r.force)]
    scale = force_scale(max(forces, default=0.0))
    page, _ = render_page(runs, _caption(runs, scale, skipped, start_time), f"{title}: replay",
                          scale, start_time)
    return page, runs


def write_animation(directory: str | Path) -> Path:
    """Writes ``directory/animation.html``, the replay of a results or
    comparison directory, replacing an earlier one; returns its path.
    Raises ResultsError (naming the file) on a missing or damaged
    directory."""
    directory = Path(directory)
    page, _ = animation_html(directory)
    path = directory / ANIMATION_FILE
    if path.is_dir():
        raise ResultsError(f"{path}: is a directory; not replacing it")
    tmp = directory / f".{ANIMATION_FILE}.{uuid.uuid4().hex[:8]}.tmp"
    try:
        with open(tmp, "x", encoding="utf-8") as f:
            f.write(page)
        os.replace(tmp, path)
        record_files(directory, [path])
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise ResultsError(f"{path}: cannot write: {e.strerror or e}") from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


# ------------------------------------------------------------ looking at it

# Headless Chromium with WebGL through SwiftShader (no GPU, no display), no
# background traffic, and no name resolution: a page that needed the network
# would not load.
CHROMIUM_FLAGS = (
    "--headless", "--no-sandbox", "--use-gl=angle", "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader", "--disable-gpu-sandbox",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--no-first-run", "--disable-quic", "--host-resolver-rules=MAP * ~NOTFOUND",
)


def find_chromium() -> str | None:
    """The Chromium executable on PATH (Debian's package: ``chromium``), or None."""
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


def screenshot(page: str | Path, png: str | Path, *, size: tuple[int, int] = (1280, 800),
               budget_ms: int = 3000, timeout: float = 180.0) -> Path:
    """Opens ``page`` in headless Chromium (a fresh profile, see
    :data:`CHROMIUM_FLAGS`), lets ``budget_ms`` of virtual time pass and
    saves a ``size`` screenshot to ``png``. RuntimeError without Chromium or
    when it writes no picture."""
    exe = find_chromium()
    if exe is None:
        raise RuntimeError("chromium not found on PATH (Debian: apt-get install chromium)")
    png = Path(png).resolve()
    png.unlink(missing_ok=True)
    with tempfile.TemporaryDirectory(prefix="drake-admittance-chromium.") as profile:
        done = subprocess.run(
            [exe, *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
             f"--window-size={size[0]},{size[1]}", f"--virtual-time-budget={budget_ms}",
             f"--screenshot={png}", Path(page).resolve().as_uri()],
            timeout=timeout, capture_output=True, text=True, stdin=subprocess.DEVNULL)
    if not png.is_file():
        tail = " | ".join(done.stderr.strip().splitlines()[-3:])
        raise RuntimeError(f"chromium wrote no screenshot (exit {done.returncode}): {tail}")
    return png
