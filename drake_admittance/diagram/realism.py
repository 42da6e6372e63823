"""The diagram steps of an imperfect robot (all opt-in): joint friction on
the simulated plant, the sensors between the plant and the controller side,
and the actuation delay. (The dead band before the admittance belongs to
the admittance: ``systems.dead_band``.)

:func:`add_joint_friction` feeds −τ_f(q̇) of ``plant.joint_friction`` into
the plant's applied-generalized-force input, beside the applied external
torque; the true external torque (``tau_ext``) stays contact + applied, so
friction the observer does not model shows in τ̂_ext.

With ``sensors`` (see ``sensors.chain``), :func:`add_position_sensors`
makes the measured state x_m = [q_m, v_m] from the true x, and the builder
feeds x_m instead of x to every system of the controller side (controller,
observer, admittance, robot-side gravity compensation);
:func:`add_actuation_delay` delays the torque on its way to the plant, and
:func:`add_torque_sensor` gives the observer the measured torque. The
environment (external torque source, contact) and friction still act on
the true state. Wires: ``x_measured``, ``tau_measured`` and, with a delay,
``tau_sent`` (the torque before it).
"""

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.framework import OutputPort
from pydrake.systems.primitives import (
    Adder,
    Demultiplexer,
    DiscreteTimeDelay,
    Multiplexer,
    ZeroOrderHold,
)
from pydrake.systems.sensors import RotaryEncoders

from drake_admittance.common.validation import per_joint
from drake_admittance.friction.joint_friction import FrictionLaw, friction_system
from drake_admittance.sensors.chain import add_noise, noise_seeds, velocity_filter

# The RandomSources, in the order they take the scenario seed's streams.
NOISE_SOURCES = ("position_noise", "torque_noise")


def add_joint_friction(b, x0: np.ndarray) -> None:
    """With ``plant.joint_friction``: the friction law (a SymbolicVectorSystem
    of the plant state x, see ``friction.joint_friction``) added to the
    applied external torque at the plant's applied-generalized-force input.
    ``b`` is the diagram under construction (``build._Builder``), with every
    other system added (whether they have continuous states decides the
    friction system's form); the applied torque's PassThrough already
    drives that input."""
    config = b.config.plant.joint_friction
    if config is None:
        return
    plant = b.plant.plant
    if plant.time_step() > 0:
        check_explicit_step(b, FrictionLaw(config, b.n), x0)
    force_input = plant.get_applied_generalized_force_input_port()
    applied = b.plant.applied_torque_input.get_system().get_output_port()
    b.builder.Disconnect(applied, force_input)
    continuous = any(system.num_continuous_states() > 0 for system in b.builder.GetSystems())
    friction = b.add("joint_friction", friction_system(config, b.n, continuous))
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


def add_position_sensors(b) -> None:
    """With ``sensors``: encoders, position noise and the velocity estimate
    from the true state; the measured state feeds the controller side
    (``b.measured["x"]``). Wire: ``x_measured``."""
    config = b.config.sensors
    if config is None:
        return
    n, h, builder = b.n, b.config.control_period, b.builder
    split = builder.AddNamedSystem("true_state", Demultiplexer([n, n]))
    builder.Connect(b.wires["x"], split.get_input_port())
    q = split.get_output_port(0)
    if config.encoder_ticks_per_revolution:
        ticks = per_joint(config.encoder_ticks_per_revolution, n).astype(int)
        encoders = b.add("encoders", RotaryEncoders([int(t) for t in ticks]))
        builder.Connect(q, encoders.get_input_port())
        q = encoders.get_output_port()
    std = per_joint(config.position_noise_std, n)
    if np.any(std > 0):
        q, source = add_noise(builder, "position_noise", q, std, h)
        b.systems["position_noise"] = source
    v = split.get_output_port(1)
    if config.velocity.source == "finite_difference":
        velocity = b.add("velocity_filter", velocity_filter(n, h, config.velocity.cutoff_hz))
        builder.Connect(q, velocity.get_input_port())
        v = velocity.get_output_port()
    measured = builder.AddNamedSystem("measured_state", Multiplexer([n, n]))
    builder.Connect(q, measured.get_input_port(0))
    builder.Connect(v, measured.get_input_port(1))
    b.wires["x_measured"] = b.measured["x"] = measured.get_output_port()


def add_actuation_delay(b, tau: OutputPort) -> OutputPort:
    """With ``sensors.delay_periods`` N > 0: ``tau`` delayed by N control
    periods on its way to the plant (wire ``tau_sent`` before it); returns
    the port the plant receives.

    The delay block samples its input at t_k, as the plant would have read
    it, so a ZeroOrderHold at the period is itself one period: the plant
    then applies over [t_k, t_{k+1}) the torque it would have applied over
    [t_{k−1}, t_k). N > 1 adds Drake's DiscreteTimeDelay of N − 1 updates,
    which holds its input as well (its output after the update at t_k is
    the input sampled N − 1 updates before)."""
    config = b.config.sensors
    if config is None or config.delay_periods == 0:
        return tau
    b.wires["tau_sent"] = tau
    h, N = b.config.control_period, config.delay_periods
    delay = b.add("actuation_delay", ZeroOrderHold(h, b.n) if N == 1
                  else DiscreteTimeDelay(h, N - 1, b.n))
    b.builder.Connect(tau, delay.get_input_port())
    return delay.get_output_port()


def add_torque_sensor(b) -> None:
    """With ``sensors``: the measured torque τ_m = τ_a (+ noise) that the
    observer is fed (``b.measured["tau_applied"]``). Wire: ``tau_measured``."""
    config = b.config.sensors
    if config is None:
        return
    tau = b.wires["tau_applied"]
    std = per_joint(config.torque_noise_std, b.n)
    if np.any(std > 0):
        tau, source = add_noise(b.builder, "torque_noise", tau, std,
                                b.config.control_period)
        b.systems["torque_noise"] = source
    b.wires["tau_measured"] = b.measured["tau_applied"] = tau


def initialize_sensors(handles, context) -> None:
    """Seeds the noise sources from ``sensors.seed`` (one stream each) and
    starts the velocity filter at rest history: q_m,−1 = q_m(0) and
    v_−1 = v(0), so the first estimate is v(0) rather than a jump."""
    config = handles.config.sensors
    if config is None:
        return
    seeds = noise_seeds(config.seed, len(NOISE_SOURCES))
    for name, seed in zip(NOISE_SOURCES, seeds, strict=True):
        source = handles.systems.get(name)
        if source is not None:
            source.SetRandomContext(source.GetMyMutableContextFromRoot(context),
                                    RandomGenerator(seed))
    velocity = handles.systems.get("velocity_filter")
    if velocity is not None:
        n = handles.n
        q_port = velocity.get_input_port()
        q_m = q_port.Eval(velocity.GetMyContextFromRoot(context))
        velocity.GetMyMutableContextFromRoot(context).SetDiscreteState(
            np.concatenate([q_m, handles.x0[n:]]))
