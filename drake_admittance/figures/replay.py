"""The frames of a replay: a results directory's logged motion sampled at
:data:`FRAMES_PER_SECOND`, with the poses of every body of the robot, its
ghosts (q_r, q_d), the contact force and the hand path, from a replay plant
built from the scenario (nothing is simulated)."""

from __future__ import annotations

import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.geometry import (
    Rgba,
    Role,
)
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder

from drake_admittance.plant.robot_plant import add_robot_plant, robot_name, robot_spec
from drake_admittance.results.directory import (
    LOG_FILE,
    SCENARIO_FILE,
    Results,
    ResultsError,
    load_results,
)

FRAMES_PER_SECOND = 30
# A contact force below this is drawn as no arrow [N].
FORCE_SHOWN_ABOVE = 0.1

@dataclass
class Visual:
    """One illustration geometry of the replay plant."""

    body: str
    name: str
    shape: object
    X_BG: RigidTransform
    rgba: Rgba


@dataclass
class ReplayFrames:
    """The data of one run's replay, just before it goes into Meshcat.

    K frames; frame k is shown at ``frame_numbers[k] / FRAMES_PER_SECOND``
    seconds after the log's first sample, and shows the log sample
    ``log_index[k]``. Poses are 4x4 homogeneous transforms X_WB.
    """

    name: str
    robot: str
    status: str
    reference: str  # "q_r" or "q_d": the signal the ghost shows
    t: np.ndarray  # [K] logged time of each frame's sample [s]
    frame_numbers: np.ndarray  # [K] int, strictly increasing
    log_index: np.ndarray  # [K] int
    visuals: list[Visual]
    # Bodies that move (not welded to the world), by name: [K, 4, 4].
    body_poses: dict[str, np.ndarray]
    ghost_poses: dict[str, np.ndarray]
    # With the admittance on, a second ghost: q_d (else empty).
    desired_poses: dict[str, np.ndarray]
    # Bodies welded in place: one pose each.
    static_poses: dict[str, np.ndarray]
    force: np.ndarray | None  # [K, 3] N, world
    contact_point: np.ndarray | None  # [K, 3] m, world (the arrow's tail)
    x_d: np.ndarray | None  # [M, 3] m
    log_end: float  # time of the last logged sample [s]
    note: str = ""  # why the replay ends before the log does, if it does
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def num_frames(self) -> int:
        return len(self.frame_numbers)

    def points(self) -> np.ndarray:
        """Points the camera should see (world, without the offset)."""
        pts = []
        for v in self.visuals:  # each geometry's centre, in every frame
            X = self.body_poses.get(v.body)
            if X is None:
                X = self.static_poses[v.body][None]
            pts.append(X[:, :3, :3] @ v.X_BG.translation() + X[:, :3, 3])
        if self.x_d is not None:
            pts.append(self.x_d)
        return np.concatenate(pts) if pts else np.zeros((1, 3))


def select_frames(t: np.ndarray, fps: float = FRAMES_PER_SECOND
                  ) -> tuple[np.ndarray, np.ndarray]:
    """(frame_numbers, log_index): for each frame number round((t - t0) fps)
    that some sample falls on, the sample nearest to the frame's time."""
    t = np.asarray(t, dtype=float)
    scaled = (t - t[0]) * fps
    numbers = np.round(scaled).astype(int)
    error = np.abs(scaled - numbers)
    order = np.lexsort((error, numbers))  # by frame number, then nearest first
    first = np.ones(len(order), dtype=bool)
    first[1:] = numbers[order][1:] != numbers[order][:-1]
    index = order[first]
    return numbers[index], index


def _finite_rows(*arrays) -> int:
    """The number of leading rows where every array is finite."""
    ok = np.ones(len(arrays[0]), dtype=bool)
    for a in arrays:
        ok &= np.isfinite(a).reshape(len(a), -1).all(axis=1)
    bad = np.flatnonzero(~ok)
    return int(bad[0]) if bad.size else len(ok)


_LOAD_ERRORS = (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile, zlib.error)
# Longest replay [s]: frame numbers stay well inside a C int.
_MAX_SPAN = 1.0e6


def _load(directory: Path) -> Results:
    try:
        return load_results(directory)
    except ResultsError:
        raise
    except _LOAD_ERRORS as e:
        # Unreadable scenario.yaml and metrics.json are ResultsErrors already:
        # this is the log, or a scenario that does not name a shipped robot.
        log = directory / LOG_FILE
        if not zipfile.is_zipfile(log):
            raise ResultsError(f"{log}: unreadable: not a NumPy .npz archive") from None
        try:
            with np.load(log) as data:
                for k in data.files:
                    data[k]
        except _LOAD_ERRORS as log_error:
            raise ResultsError(f"{log}: unreadable: {log_error}") from None
        raise ResultsError(f"{directory / SCENARIO_FILE}: {e}") from None


class _ReplayPlant:
    """The scenario's plant and SceneGraph, for kinematics and geometry."""

    def __init__(self, results: Results):
        builder = DiagramBuilder()
        try:
            self.handles = add_robot_plant(builder, results.scenario.plant)
        except ValueError as e:
            raise ResultsError(f"{results.path / SCENARIO_FILE}: {e}") from None
        self.plant = self.handles.plant
        self.diagram = builder.Build()
        self.root_context = self.diagram.CreateDefaultContext()
        self.context = self.plant.GetMyContextFromRoot(self.root_context)
        self.inspector = self.handles.scene_graph.model_inspector()
        self.spec = robot_spec(results.scenario.plant.robot)

    def visuals(self) -> list[Visual]:
        out = []
        for gid in self.inspector.GetAllGeometryIds(Role.kIllustration):
            body = self.plant.GetBodyFromFrameId(self.inspector.GetFrameId(gid))
            props = self.inspector.GetIllustrationProperties(gid)
            rgba = props.GetPropertyOrDefault("phong", "diffuse", Rgba(0.9, 0.9, 0.9, 1.0))
            name = self.inspector.GetName(gid).replace("/", "_")
            out.append(Visual(body.name(), name, self.inspector.GetShape(gid),
                              self.inspector.GetPoseInFrame(gid), rgba))
        return out

    def body_poses(self, q: np.ndarray, bodies: list[str]) -> dict[str, np.ndarray]:
        """X_WB [K, 4, 4] of each named body for each row of q."""
        out = {b: np.empty((len(q), 4, 4)) for b in bodies}
        handles = {b: self.plant.GetBodyByName(b) for b in bodies}
        for k, q_k in enumerate(q):
            self.plant.SetPositions(self.context, self.handles.model_instance, q_k)
            for b, body in handles.items():
                out[b][k] = self.plant.EvalBodyPoseInWorld(self.context, body).GetAsMatrix4()
        return out

    def contact_point(self, q_k: np.ndarray) -> np.ndarray | None:
        """The depth-weighted mean of the robot-obstacle contact points at q_k,
        None without penetration."""
        obstacle = self.handles.obstacle_geometry
        if obstacle is None:
            return None
        self.plant.SetPositions(self.context, self.handles.model_instance, q_k)
        query = self.plant.get_geometry_query_input_port().Eval(self.context)
        points, weights = [], []
        for pair in query.ComputePointPairPenetration():
            if obstacle in (pair.id_A, pair.id_B) and pair.depth > 0:
                points.append(0.5 * (pair.p_WCa + pair.p_WCb))
                weights.append(pair.depth)
        if not points:
            return None
        return np.average(np.asarray(points), axis=0, weights=np.asarray(weights))

    def end_frame_position(self, q_k: np.ndarray) -> np.ndarray:
        self.plant.SetPositions(self.context, self.handles.model_instance, q_k)
        frame = self.plant.GetFrameByName(self.spec.end_frame)
        return frame.CalcPoseInWorld(self.context).translation()


def replay_frames(results: Results, fps: float = FRAMES_PER_SECOND) -> ReplayFrames:
    """The frames of one run's replay (see :class:`ReplayFrames`). Raises
    ResultsError naming the file when there is nothing to replay."""
    log_path = results.path / LOG_FILE if results.path is not None else Path(LOG_FILE)
    if results.t is None or results.q is None:
        raise ResultsError(f"{log_path}: missing (the run logged nothing); nothing to animate")
    reference = "q_d" if results.scenario.admittance is None else "q_r"
    q_ref = getattr(results, reference)
    n_rows = _finite_rows(results.t, results.q, q_ref, results.q_d)
    note = ""
    if n_rows == 0:
        raise ResultsError(f"{log_path}: no finite joint positions; nothing to animate")
    if n_rows < len(results.t):
        note = f"non-finite values from t = {results.t[n_rows]:.6g} s on"
    t = results.t[:n_rows]
    if np.any(np.diff(t) <= 0):
        raise ResultsError(f"{log_path}: t: must be strictly increasing")
    if t[-1] - t[0] > _MAX_SPAN:
        raise ResultsError(f"{log_path}: t: spans more than {_MAX_SPAN:g} s")
    numbers, index = select_frames(t, fps)
    replay = _ReplayPlant(results)
    visuals = replay.visuals()
    bodies = sorted({v.body for v in visuals})
    poses = replay.body_poses(results.q[index], bodies)
    moving = [b for b in bodies if not replay.plant.IsAnchored(replay.plant.GetBodyByName(b))]
    static = {b: poses[b][0] for b in bodies if b not in moving}
    ghost = replay.body_poses(q_ref[index], moving)
    desired = {}
    if reference == "q_r":
        desired = replay.body_poses(results.q_d[index], moving)
    force = contact = None
    if results.contact_force is not None and replay.handles.obstacle_geometry is not None:
        force = np.nan_to_num(results.contact_force[index])
        contact = np.full((len(index), 3), np.nan)
        for k, i in enumerate(index):
            if np.linalg.norm(force[k]) < FORCE_SHOWN_ABOVE:
                continue
            p = replay.contact_point(results.q[i])
            if p is None:
                p = (results.p_ee[i] if results.p_ee is not None
                     else replay.end_frame_position(results.q[i]))
            contact[k] = p
    x_d = None
    if results.x_d is not None:
        x_d = results.x_d[:n_rows][index]
        x_d = x_d[np.isfinite(x_d).all(axis=1)]
    return ReplayFrames(
        name=results.name, robot=robot_name(results.scenario.plant.robot), status=results.status,
        reference=reference, t=t[index], frame_numbers=numbers, log_index=index,
        visuals=visuals, body_poses={b: poses[b] for b in moving}, ghost_poses=ghost,
        desired_poses=desired,
        static_poses=static, force=force, contact_point=contact, x_d=x_d,
        log_end=float(results.t[-1]) if np.isfinite(results.t[-1]) else float(t[-1]),
        note=note,
    )


# ---------------------------------------------------------------- the page
