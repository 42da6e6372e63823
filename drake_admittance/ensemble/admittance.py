"""The joint admittance of every member, in chunks of members side by side."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, Multiplexer

from drake_admittance.common.validation import per_joint
from drake_admittance.systems.admittance import AdmittanceConfig, JointAdmittance

# Members per block-diagonal model. Drake's LinearSystem multiplies dense
# matrices, (3 c n) × (2 c n) for c members, so its cost per member grows
# with c; every further Drake system costs a fixed overhead per period.
# Eight keeps both near their minimum (benchmarks/README.md, Ensembles).
CHUNK = 8


def side_by_side(values: list[list[float]], n: int) -> list[float]:
    """The members' per-joint values, member-major (K n entries)."""
    return np.concatenate([per_joint(v, n) for v in values]).tolist()


class EnsembleJointAdmittance(Diagram):
    """The members' joint admittances (``configs[k]``, its own M_d, C_d,
    K_d; one form for all) with the ensemble's K n-wide ports: inputs
    ``q_d``, ``v_d``, ``a_d``, ``tau_ext_hat``, outputs ``q_r``, ``v_r``,
    ``a_r`` (member-major). Every ``chunk`` consecutive members are one
    single-run :class:`JointAdmittance` (Drake's C++ systems, with
    ``sample_period`` and ``discrete_time`` as given) of chunk · n joints,
    whose diagonal gains are the members' side by side; with more than one
    chunk a ``Demultiplexer`` per input and a ``Multiplexer`` per output
    split and gather the wires."""

    def __init__(self, n: int, configs: list[AdmittanceConfig], sample_period: float = 0.0,
                 discrete_time: bool = False, chunk: int = CHUNK):
        super().__init__()
        if len({c.form for c in configs}) != 1:
            raise ValueError("admittance.form: must be the same for every member")
        groups = [configs[i:i + chunk] for i in range(0, len(configs), chunk)]
        builder = DiagramBuilder()
        models = [builder.AddNamedSystem(f"members_{i * chunk}", JointAdmittance(
            len(group) * n, AdmittanceConfig(form=group[0].form, **{
                gain: side_by_side([getattr(c, gain) for c in group], n)
                for gain in ("M_d", "C_d", "K_d")}),
            sample_period=sample_period, discrete_time=discrete_time))
            for i, group in enumerate(groups)]
        sizes = [len(group) * n for group in groups]
        for name in ("q_d", "v_d", "a_d", "tau_ext_hat"):
            if len(models) == 1:
                builder.ExportInput(models[0].GetInputPort(name), name)
                continue
            split = builder.AddNamedSystem(f"split_{name}", Demultiplexer(sizes))
            builder.ExportInput(split.get_input_port(), name)
            for i, model in enumerate(models):
                builder.Connect(split.get_output_port(i), model.GetInputPort(name))
        for name in ("q_r", "v_r", "a_r"):
            if len(models) == 1:
                builder.ExportOutput(models[0].GetOutputPort(name), name)
                continue
            gather = builder.AddNamedSystem(f"gather_{name}", Multiplexer(sizes))
            for i, model in enumerate(models):
                builder.Connect(model.GetOutputPort(name), gather.get_input_port(i))
            builder.ExportOutput(gather.get_output_port(), name)
        builder.BuildInto(self)
