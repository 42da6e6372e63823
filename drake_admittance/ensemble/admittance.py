"""The joint admittance of every member, K Drake systems side by side."""

from __future__ import annotations

from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, Multiplexer

from drake_admittance.systems.admittance import AdmittanceConfig, JointAdmittance


class EnsembleJointAdmittance(Diagram):
    """One :class:`JointAdmittance` per member (``configs[k]``, its own
    M_d, C_d, K_d; one form for all), with the ensemble's K n-wide ports:
    inputs ``q_d``, ``v_d``, ``a_d``, ``tau_ext_hat``, outputs ``q_r``,
    ``v_r``, ``a_r`` (member-major). Each member's model is the single
    run's own Drake system (C++, with ``sample_period`` and
    ``discrete_time`` as given), fed its slice by a ``Demultiplexer`` and
    gathered by a ``Multiplexer``, so its cost grows with K; one
    block-diagonal model of K n joints instead costs Drake's dense
    products over (K n)² entries."""

    def __init__(self, n: int, configs: list[AdmittanceConfig], sample_period: float = 0.0,
                 discrete_time: bool = False):
        super().__init__()
        if len({c.form for c in configs}) != 1:
            raise ValueError("admittance.form: must be the same for every member")
        K = len(configs)
        builder = DiagramBuilder()
        models = [builder.AddNamedSystem(f"member{k}", JointAdmittance(
            n, c, sample_period=sample_period, discrete_time=discrete_time))
            for k, c in enumerate(configs)]
        for name in ("q_d", "v_d", "a_d", "tau_ext_hat"):
            split = builder.AddNamedSystem(f"split_{name}", Demultiplexer([n] * K))
            builder.ExportInput(split.get_input_port(), name)
            for k, model in enumerate(models):
                builder.Connect(split.get_output_port(k), model.GetInputPort(name))
        for name in ("q_r", "v_r", "a_r"):
            gather = builder.AddNamedSystem(f"gather_{name}", Multiplexer([n] * K))
            for k, model in enumerate(models):
                builder.Connect(model.GetOutputPort(name), gather.get_input_port(k))
            builder.ExportOutput(gather.get_output_port(), name)
        builder.BuildInto(self)
