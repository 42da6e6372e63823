"""The ``sensors:`` section of a scenario: how the controller and the
observer see the robot (see ``sensors.chain`` for the models)."""

from dataclasses import dataclass, field

from drake_admittance.common.validation import (
    choices,
    per_joint,
    require_nonnegative,
    require_positive,
)

VELOCITY_SOURCES = ("finite_difference", "truth")


@choices(source=VELOCITY_SOURCES)
@dataclass
class VelocitySensingConfig:
    """Where the measured joint velocity comes from."""

    # "finite_difference": (q_k − q_{k−1})/h of the measured positions
    # through a first-order low-pass at cutoff_hz, as drivers compute it;
    # "truth": the plant's velocity (plus nothing).
    source: str = "truth"
    # Cut-off frequency f_c of the low-pass [Hz], > 0 (finite_difference).
    cutoff_hz: float = 100.0

    def check(self, n: int, where: str) -> None:
        require_positive(self.cutoff_hz, f"{where}.cutoff_hz")


@dataclass
class SensorsConfig:
    """Measured signals in place of the true ones (needs control_period > 0:
    every model samples at the control period h). Per-joint lists take one
    entry for every joint, or one per joint."""

    # Encoder resolution per joint [ticks per revolution], integers > 0:
    # the measured q is the true q rounded down to a multiple of 2π/ticks
    # (Drake's RotaryEncoders). Empty: no quantization.
    encoder_ticks_per_revolution: list[int] = field(default_factory=list)
    # How the measured velocity is obtained.
    velocity: VelocitySensingConfig = field(default_factory=VelocitySensingConfig)
    # Standard deviation of white Gaussian noise on the measured q, per
    # joint [rad], ≥ 0; a new draw every period h.
    position_noise_std: list[float] = field(default_factory=lambda: [0.0])
    # Standard deviation of white Gaussian noise on the measured torque the
    # observer is fed, per joint [N·m], ≥ 0; a new draw every period h.
    torque_noise_std: list[float] = field(default_factory=lambda: [0.0])
    # Actuation delay in whole control periods, ≥ 0: the plant receives the
    # torque sent N periods earlier (Drake's DiscreteTimeDelay).
    delay_periods: int = 0
    # Seed of the noise, ≥ 0: the same seed gives bit-identical runs. A
    # sweep varies it as a parameter (sensors.seed: {values: [...]}).
    seed: int = 0

    def check(self, n: int, where: str) -> None:
        ticks = self.encoder_ticks_per_revolution
        if ticks:
            per_joint(ticks, n, f"{where}.encoder_ticks_per_revolution")
            require_positive(ticks, f"{where}.encoder_ticks_per_revolution")
        for name in ("position_noise_std", "torque_noise_std"):
            require_nonnegative(per_joint(getattr(self, name), n, f"{where}.{name}"),
                                f"{where}.{name}")
        require_nonnegative(self.delay_periods, f"{where}.delay_periods")
        require_nonnegative(self.seed, f"{where}.seed")
