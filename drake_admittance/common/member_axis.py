"""The member axis of the systems that simulate K members at once.

A system on the member axis takes one config (one member, the arrays of
its per-joint numbers of shape (n,)) or a list of K configs (member k's
numbers, arrays of shape (K, n), scalars (K, 1) so that they broadcast
against them). Its K·n-wide ports are member-major: entry k n + i is
joint i of member k.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from drake_admittance.common.validation import per_joint


def member_configs(config_or_configs: Any, where: str) -> tuple[list, bool]:
    """(the configs as a list, whether a list was given)."""
    if isinstance(config_or_configs, (list, tuple)):
        if not config_or_configs:
            raise ValueError(f"{where}: needs at least one member's config")
        return list(config_or_configs), True
    return [config_or_configs], False


def same_for_all(values: list, where: str) -> Any:
    """The members' common value of a structural parameter; ValueError
    naming ``where`` if they differ."""
    if any(value != values[0] for value in values[1:]):
        raise ValueError(f"{where}: must be the same for every member")
    return values[0]


def joint_values(values: list, n: int, stacked: bool) -> np.ndarray:
    """Per-joint lists of the members: (K, n) if ``stacked``, else the one
    member's (n,)."""
    if stacked:
        return np.array([per_joint(value, n) for value in values])
    return per_joint(values[0], n)


def scalar_values(values: list, stacked: bool) -> np.ndarray | float:
    """A number per member: (K, 1) if ``stacked``, else the one member's float."""
    if stacked:
        return np.array([[float(value)] for value in values])
    return float(values[0])
