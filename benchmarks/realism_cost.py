"""The cost of joint friction, the sensors and the dead band.

    python benchmarks/realism_cost.py [--final-time 2.0] [--repeats 2]

1. Per evaluation: the output port of each Drake system (friction law,
   dead band) evaluated after invalidating its input, against a ``Gain``
   of the same size evaluated the same way (the Python call's overhead);
   CPU time, best of 5 × 20000.
2. Closed loop: ``baxter_admittance`` (no external torque) on the default
   continuous plant and in study mode, each variant alternated with the
   ideal one ``--repeats`` times: integrator steps, derivative evaluations
   and CPU time per simulated second, and the CPU-time ratio to the ideal
   run of the same mode.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from pydrake.systems.primitives import Gain

from drake_admittance.config.scenario_file import load_scenario
from drake_admittance.diagram.simulate import simulate
from drake_admittance.friction.joint_friction import JointFrictionConfig, friction_system
from drake_admittance.runs.run import build
from drake_admittance.systems.dead_band import dead_band_system

# The Panda's identified law on Baxter's joints 1-6 (w2 too light for it on
# the discrete plant; see docs/real_arm.md), and the studies' sensors.
FRICTION = ("{model: gaz_sigmoid, phi1: [0.54615, 0.87224, 0.64068, 1.2794, 0.83904, "
            "0.30301, 0.0], phi2: [5.1181, 9.0657, 10.136, 5.5903, 8.3469, 17.133, 10.336], "
            "phi3: [0.039533, 0.025882, -0.04607, 0.036194, 0.026226, -0.021047, 0.0035526]}")
SENSORS = ("{encoder_ticks_per_revolution: [16384], velocity: {source: finite_difference, "
           "cutoff_hz: 100.0}, position_noise_std: [1.0e-5], torque_noise_std: [0.05], "
           "delay_periods: %d, seed: 0}")
VARIANTS = {
    "ideal": "",
    "plant friction": f"plant: {{joint_friction: {FRICTION}}}",
    "plant + observer friction": (f"plant: {{joint_friction: {FRICTION}}}, "
                                  f"observer: {{friction: {FRICTION}}}"),
    "sensors": "sensors: %s",
    "dead band": "admittance: {dead_band: [0.5]}",
}


def per_eval(system, x, number=20000, repeats=5) -> float:
    context = system.CreateDefaultContext()
    fixed = system.get_input_port().FixValue(context, x)
    out = system.get_output_port()
    best = np.inf
    for _ in range(repeats):
        t0 = time.process_time()
        for _ in range(number):
            fixed.GetMutableData()  # invalidates the output's cache
            out.Eval(context)
        best = min(best, (time.process_time() - t0) / number)
    return best * 1e6


def micro() -> None:
    x = np.concatenate([np.zeros(7), np.linspace(-0.5, 0.5, 7)])
    systems = {
        "Gain, 14 entries (the call's overhead)": Gain(1.0, 14),
        "gaz_sigmoid, panda_gaz2019, 7 joints": friction_system(
            JointFrictionConfig(model="gaz_sigmoid", preset="panda_gaz2019"), 7),
        "coulomb_viscous + Stribeck, 7 joints": friction_system(
            JointFrictionConfig(coulomb=[0.5], viscous=[0.1], stribeck_level=[0.2]), 7),
        "dead band, 7 entries": dead_band_system(np.full(7, 0.5)),
    }
    for name, system in systems.items():
        xi = x if system.get_input_port().size() == 14 else x[7:]
        print(f"  {name:42s} {per_eval(system, xi):6.2f} µs per evaluation")


def closed_loop(mode: str, variant: str, final_time: float) -> tuple[int, int, float]:
    text = VARIANTS[variant]
    if variant == "sensors":
        # One period of delay destabilizes Baxter's w1/w2 loop on the
        # continuous plant (docs/real_arm.md); the sensors without it there.
        text = text % (SENSORS % (1 if mode == "study" else 0))
    preset = "preset: study, " if mode == "study" else ""
    override = (f"{{{preset}final_time: {final_time}, transient: 0.0, external_torque: null"
                + (f", {text}" if text else "") + "}")
    _, scenario = load_scenario("baxter_admittance", None, override)
    handles = build(scenario)
    t0 = time.process_time()
    log = simulate(handles, final_time=final_time, simulator_config=scenario.simulator)
    return log.num_steps, log.num_derivative_evaluations, time.process_time() - t0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--final-time", type=float, default=2.0)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args(argv)
    print("per evaluation (CPU time, best of 5):")
    micro()
    for mode in ("continuous", "study"):
        print(f"closed loop, {mode} plant, {args.final_time:g} s of baxter_admittance "
              f"(no external torque), {args.repeats} alternations:")
        for variant in VARIANTS:
            if variant == "ideal":
                continue
            ideal, other = [], []
            for _ in range(args.repeats):
                ideal.append(closed_loop(mode, "ideal", args.final_time))
                other.append(closed_loop(mode, variant, args.final_time))
            cpu_ideal = min(r[2] for r in ideal)
            steps, evaluations, cpu = min(other, key=lambda r: r[2])
            print(f"  {variant:28s} {steps:7d} steps {evaluations:8d} derivative evaluations "
                  f"{cpu / args.final_time:7.3f} s CPU per s  ×{cpu / cpu_ideal:.2f} of ideal "
                  f"({ideal[0][0]} steps, {cpu_ideal / args.final_time:.3f} s CPU per s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
