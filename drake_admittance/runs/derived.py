"""Signals derived from the logs after a run: the end frame's position by
forward kinematics."""

from __future__ import annotations

import numpy as np

from drake_admittance.diagram.build import DiagramHandles
from drake_admittance.diagram.signals import DERIVED
from drake_admittance.diagram.simulate import SimulationLog


def end_effector_positions(handles: DiagramHandles, q: np.ndarray) -> np.ndarray:
    """p_WE [N, 3] of the robot's end frame for each row of q, by forward
    kinematics of the nominal model (the same kinematics as the robot)."""
    plant = handles.nominal.plant
    context = plant.CreateDefaultContext()
    frame = plant.GetFrameByName(handles.plant.spec.end_frame)
    out = np.empty((len(q), 3))
    for k, q_k in enumerate(np.asarray(q, dtype=float)):
        plant.SetPositions(context, q_k)
        out[k] = frame.CalcPoseInWorld(context).translation()
    return out


def postprocess(handles: DiagramHandles, log: SimulationLog) -> dict[str, np.ndarray]:
    """The contract's signals: the logs plus the registry's derived signals
    (p_ee from q, p_ee_d from q_d)."""
    signals = dict(log.signals)
    for derived in DERIVED:
        signals[derived.name] = end_effector_positions(handles, signals[derived.derived_from])
    return signals
