"""The checks of a whole DiagramConfig (see ``common.validation``): every
field's finiteness, choices and kind, then the diagram-level relations, then
each subsystem config's own ``check``."""

from drake_admittance.common.validation import check_fields, check_tree, per_joint
from drake_admittance.plant.robot_model import check_effort_limits
from drake_admittance.plant.robot_plant import robot_spec


def check_build_arguments(config, custom, config_type: type, slots: tuple[str, ...]) -> None:
    """``build_diagram``'s arguments: ``config`` a ``config_type``
    (DiagramConfig), ``custom`` None or a mapping of ``slots`` to Drake
    systems. TypeError or ValueError naming the argument."""
    from collections.abc import Mapping

    from pydrake.systems.framework import System

    if not isinstance(config, config_type):
        raise TypeError(f"config: expected a {config_type.__name__}, got {type(config).__name__}")
    if custom is None:
        return
    if not isinstance(custom, Mapping):
        raise TypeError(f"custom: expected a mapping of slot names ({', '.join(slots)}) to "
                        f"systems, got {type(custom).__name__}")
    unknown = [k for k in custom if k not in slots]
    if unknown:
        raise ValueError(f"custom: unknown slot(s) {sorted(unknown, key=str)}; valid: "
                         f"{', '.join(slots)}")
    for slot, system in custom.items():
        if not isinstance(system, System):
            raise TypeError(f"custom[{slot!r}]: expected a Drake system (a LeafSystem), got "
                            f"{type(system).__name__}")


def validate_diagram_config(config) -> None:
    """Raises ValueError naming the dotted field of the first problem of
    ``config`` (a DiagramConfig, or a Scenario, whose own ``check`` adds the
    run settings)."""
    check_fields(config)
    spec = robot_spec(config.plant.robot, "plant")
    n = spec.num_joints
    if config.nominal_plant is not None and config.nominal_plant.robot != config.plant.robot:
        raise ValueError(
            f"nominal_plant.robot: must match plant.robot ('{config.plant.robot}'), "
            f"got '{config.nominal_plant.robot}'")
    for name in ("q0", "v0"):
        if getattr(config, name):
            per_joint(getattr(config, name), n, name)
    if not config.log_period > 0:
        raise ValueError(f"log_period: must be > 0, got {config.log_period}")
    if not config.control_period >= 0:
        raise ValueError(f"control_period: must be >= 0, got {config.control_period}")
    _check_weight_update(config)
    sensors = getattr(config, "sensors", None)
    if sensors is not None and not config.control_period > 0:
        where = "sensors.delay_periods" if sensors.delay_periods > 0 else "sensors"
        raise ValueError(
            f"{where}: the sensor models and the delay sample at the control period, so they "
            f"need a sampled controller (control_period > 0), got control_period = "
            f"{config.control_period:g}")
    observer = config.observer
    if getattr(observer, "coriolis_transpose", "") == "sample_difference" \
            and not config.control_period > 0:
        raise ValueError(
            "observer.coriolis_transpose: sample_difference needs the sampled observer "
            f"(control_period > 0), got control_period = {config.control_period:g}")
    check_tree(config, n)
    check_effort_limits(spec, *config.saturation.limits(n))


def _check_weight_update(config) -> None:
    """``weight_update: per_period`` solves the update laws over a sampling
    period, so it needs one."""
    controller = config.controller
    nested = getattr(controller, "nn", None)
    for where, nn in (("controller", controller), ("controller.nn", nested)):
        if getattr(nn, "weight_update", "continuous") == "per_period" \
                and not config.control_period > 0:
            raise ValueError(
                f"{where}.weight_update: per_period needs a sampled controller "
                f"(control_period > 0), got control_period = {config.control_period:g}")
