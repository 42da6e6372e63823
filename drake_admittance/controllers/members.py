"""The member axis of a controller: one config (one run) or a list of K
configs (K members of an ensemble, member k's numbers), and the fields that
are structure and so must be equal across members."""

from __future__ import annotations

from operator import attrgetter


def as_members(config_or_configs) -> list:
    """The members' configs: a list of K configs as given, or one config as
    the list of one member."""
    if isinstance(config_or_configs, (list, tuple)):
        if not config_or_configs:
            raise ValueError("controller: an ensemble needs at least one member")
        return list(config_or_configs)
    return [config_or_configs]


def require_shared(configs: list, names: tuple[str, ...], where: str = "controller") -> None:
    """Raises ValueError naming the first field of ``names`` (dotted for a
    nested field, e.g. ``rbf.num_nodes``) whose value differs between
    members: such a field is the structure of the system, not a number."""
    for name in names:
        get = attrgetter(name)
        first = get(configs[0])
        if any(get(c) != first for c in configs[1:]):
            raise ValueError(f"{where}.{name}: must be the same for every member")
