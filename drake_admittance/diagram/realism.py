"""The diagram steps of an imperfect robot (all opt-in): joint friction on
the simulated plant, the sensors between the plant and the controller side,
the actuation delay, and the dead band before the admittance.

:func:`add_joint_friction` feeds −τ_f(q̇) of ``plant.joint_friction`` into
the plant's applied-generalized-force input, beside the applied external
torque; the true external torque (``tau_ext``) stays contact + applied, so
friction the observer does not model shows in τ̂_ext.
"""

import numpy as np
from pydrake.systems.primitives import Adder

from drake_admittance.friction.joint_friction import FrictionLaw, friction_system


def add_joint_friction(b, x0: np.ndarray) -> None:
    """With ``plant.joint_friction``: the friction law (a SymbolicVectorSystem
    of the plant state x, see ``friction.joint_friction``) added to the
    applied external torque at the plant's applied-generalized-force input.
    ``b`` is the diagram under construction (``build._Builder``); the
    applied torque's PassThrough already drives that input."""
    config = b.config.plant.joint_friction
    if config is None:
        return
    plant = b.plant.plant
    if plant.time_step() > 0:
        check_explicit_step(b, FrictionLaw(config, b.n), x0)
    force_input = plant.get_applied_generalized_force_input_port()
    applied = b.plant.applied_torque_input.get_system().get_output_port()
    b.builder.Disconnect(applied, force_input)
    friction = b.add("joint_friction", friction_system(config, b.n))
    b.builder.Connect(b.wires["x"], friction.get_input_port())
    total = b.builder.AddNamedSystem("generalized_force", Adder(2, b.n))
    b.builder.Connect(applied, total.get_input_port(0))
    b.builder.Connect(friction.get_output_port(), total.get_input_port(1))
    b.builder.Connect(total.get_output_port(), force_input)
    b.wires["tau_friction"] = friction.get_output_port()


def check_explicit_step(b, law: FrictionLaw, x0: np.ndarray) -> None:
    """The discrete plant applies friction explicitly, from the velocity at
    the start of each step: a law steeper than M_jj/h at rest (h the time
    step, M_jj the joint's own inertia at q0) would reverse the joint's
    velocity within one step and chatter. Raises ValueError naming the
    field that sets the slope."""
    plant = b.plant.plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, b.plant.model_instance, x0[: b.n])
    inertia = np.diag(plant.CalcMassMatrix(context))
    h = plant.time_step()
    ratio = h * law.max_slope() / inertia
    worst = int(np.argmax(ratio))
    if ratio[worst] > 1.0:
        field = ("regularization_velocity" if law.model == "coulomb_viscous" else "phi2")
        raise ValueError(
            f"plant.joint_friction.{field}: on the discrete plant (time_step {h:g} s) the "
            f"friction law's slope at rest on joint {b.plant.spec.joint_names[worst]} "
            f"({law.max_slope()[worst]:.4g} N·m·s/rad) exceeds its inertia over the step "
            f"(M_jj/h = {inertia[worst] / h:.4g}); friction applied explicitly would chatter: "
            f"lower that joint's level or make the law flatter")
