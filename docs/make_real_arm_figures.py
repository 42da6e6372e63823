"""The figures of the sensorless_on_a_real_arm studies (docs/studies.md)
from a finished sweep directory:

    python docs/make_real_arm_figures.py results/sensorless_on_a_real_arm_baxter PREFIX

writes docs/PREFIX_false_compliance.png (free space: the largest false
compliance max |q_r − q_d| over the joints, per remedy, for each friction
× sensors case) and docs/PREFIX_pulse.png (the pulse runs: the admittance's
deflection of the pulsed joint during the pulse, relative to the ideal run).
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drake_admittance.studies.table import load_sweep  # noqa: E402

REMEDIES = [("none", "none"), ("identified", "none"), ("identified_x1.3", "none"),
            ("none", "0.5"), ("none", "1.0"), ("identified", "0.5"), ("identified", "1.0")]


def _cases(rows):
    frictions = list(dict.fromkeys(r["plant.joint_friction"] for r in rows))
    sensors = list(dict.fromkeys(r["sensors"] for r in rows))
    return [(f, s) for s in sensors for f in frictions]


def _value(rows, case, remedy, column):
    for r in rows:
        if (r["plant.joint_friction"], r["sensors"]) == case and \
                (r["observer.friction"], r["admittance.dead_band"]) == remedy:
            return float(column(r))
    return np.nan


def _bars(ax, rows, column, ylabel):
    cases = _cases(rows)
    width = 0.8 / len(REMEDIES)
    for k, remedy in enumerate(REMEDIES):
        values = [_value(rows, case, remedy, column) for case in cases]
        ax.bar(np.arange(len(cases)) + (k - len(REMEDIES) / 2 + 0.5) * width, values, width,
               label=f"observer friction {remedy[0]}, dead band {remedy[1]}")
    ax.set_xticks(np.arange(len(cases)), [f"friction {f}\nsensors {s}" for f, s in cases],
                  fontsize=8)
    ax.set_ylabel(ylabel)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=7, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.16))


def main(directory: str, prefix: str) -> None:
    table = load_sweep(directory)
    rows = [r for r in table.rows if r["status"] == "ok"]
    out = Path(__file__).resolve().parent
    free = [r for r in rows if r["external_torque"] == "free_space"]
    fig, ax = plt.subplots(figsize=(11, 5.2))
    _bars(ax, free, lambda r: max(float(r[f"desired_deviation.max_abs[{j}]"])
                                  for j in range(7)), "false compliance max |q_r − q_d| [rad]")
    ax.set_title("Free space: false compliance per remedy (largest over the joints)")
    fig.tight_layout()
    fig.savefig(out / f"{prefix}_false_compliance.png", dpi=110)
    pulse = [r for r in rows if r["external_torque"] == "pulse"]
    ideal = _value(pulse, ("none", "ideal"), ("none", "none"),
                   lambda r: r["pulse.deflection"])
    fig, ax = plt.subplots(figsize=(11, 5.2))
    _bars(ax, pulse, lambda r: float(r["pulse.deflection"]) / ideal,
          "deflection during the pulse / ideal run's")
    ax.axhline(1.0, color="k", linewidth=0.8)
    ax.set_title("5 N·m pulse: the admittance's response on the pulsed joint, relative to "
                 "the ideal arm without remedy")
    fig.tight_layout()
    fig.savefig(out / f"{prefix}_pulse.png", dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
