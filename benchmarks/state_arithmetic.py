"""What the error-controlled integrator's vector arithmetic costs per
continuous state, and how it grows with the number of subsystems at the
top of the diagram.

    python benchmarks/state_arithmetic.py
    python benchmarks/state_arithmetic.py --states 11984 --widths 2 5 8 14 --repeats 5

A Diagram's continuous state is a ``Supervector`` over its subsystems'
states, and Drake's integrators do their arithmetic on it element by
element (``VectorBase::PlusEqScaled``, ``SetFrom``, ``CopyToVector``):
each access is a binary search over the top-level subsystems and a
virtual call. This measures that cost alone, with C++ systems only: one
``Integrator`` of ``--states`` states (11,984 is the default mode's
16 × (14 + 735) at K = 16) driven by a constant, RK3 at the 1 ms steps of
the default mode, and W − 2 state-free ``PassThrough`` systems beside
them (W subsystems at the top), or the same systems nested in one
sub-diagram (3 at the top). It prints the CPU time per state per step,
best of ``--repeats``, the widths alternating in each round.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, Integrator, PassThrough

FINAL_TIME = 0.3


def build(states: int, width: int, nested: bool):
    """The diagram: integrator, constant and width − 2 pass-throughs, at
    the top or nested in one sub-diagram."""
    builder = DiagramBuilder()
    integrator = builder.AddSystem(Integrator(states))
    source = builder.AddSystem(ConstantVectorSource(np.ones(states)))
    builder.Connect(source.get_output_port(), integrator.get_input_port())
    extra = builder
    if nested:
        extra = DiagramBuilder()
    for _ in range(width - 2):
        extra.AddSystem(PassThrough(1))
    if nested and width > 2:
        builder.AddSystem(extra.Build())
    return builder.Build()


def seconds_per_state_step(states: int, width: int, nested: bool) -> tuple[float, int]:
    """CPU seconds of AdvanceTo per state per step, and the steps."""
    simulator = Simulator(build(states, width, nested))
    ApplySimulatorConfig(SimulatorConfig(integration_scheme="runge_kutta3",
                                         max_step_size=1e-3, accuracy=1e-3), simulator)
    simulator.Initialize()
    start = time.process_time()
    simulator.AdvanceTo(FINAL_TIME)
    elapsed = time.process_time() - start
    steps = simulator.get_num_steps_taken()
    return elapsed / (steps * states), steps


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--states", type=int, default=11984)
    parser.add_argument("--widths", type=int, nargs="+", default=[2, 5, 8, 14])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    for name, value, least in (("--states", args.states, 1), ("--repeats", args.repeats, 1),
                               ("--widths", min(args.widths), 2)):
        if value < least:
            parser.error(f"{name}: must be at least {least}, got {value}")
    cases = [(w, False) for w in args.widths] + [(max(args.widths), True)]
    best: dict[tuple[int, bool], float] = {}
    steps = 0
    for _ in range(args.repeats):
        for case in cases:
            cost, steps = seconds_per_state_step(args.states, *case)
            best[case] = min(best.get(case, cost), cost)
    base = best[(min(args.widths), False)]
    print(f"{args.states} states, RK3, {steps} steps of 1 ms, best of {args.repeats}")
    print("| subsystems at the top | ns per state per step | ÷ narrowest |")
    print("| --- | --- | --- |")
    for (width, nested), cost in best.items():
        label = f"3 ({width - 2} pass-throughs nested)" if nested else str(width)
        print(f"| {label} | {cost * 1e9:.1f} | {cost / base:.2f} |")


if __name__ == "__main__":
    main()
