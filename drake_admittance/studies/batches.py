"""A sweep's runs grouped into ensembles (``batch: K`` in a spec,
``sweep --batch K``).

Runs that share their structure (:func:`~drake_admittance.ensemble.
diagram.check_members`, and the same final time and simulator settings)
go into tasks of up to K members, in run order: each run joins the first
open group it is compatible with. A run that cannot be a member of any
ensemble (a structure the ensemble does not build) is a group of one and
runs alone, exactly as with ``batch: 1``. The worker simulates a group
with :func:`~drake_admittance.studies.tasks.run_batch_task`, and each
member's results come back as a single run's, into its own ``runs/<id>``.
"""

from __future__ import annotations


def _key(scenario) -> tuple:
    """What members must share besides the diagram's structure."""
    from pydrake.common.yaml import yaml_dump_typed

    return (scenario.final_time, yaml_dump_typed(scenario.simulator))


def _ensemble_of(configs: list) -> bool:
    """Whether these DiagramConfigs can be members of one ensemble."""
    from drake_admittance.ensemble.diagram import check_members

    try:
        check_members(configs)
    except (ValueError, TypeError, AttributeError):
        return False
    return True


def group_runs(runs: list, batch: int) -> list[list]:
    """The runs (``Run`` objects with a ``scenario``) in groups of at most
    ``batch`` compatible runs, each group in run order."""
    if batch <= 1:
        return [[run] for run in runs]
    groups: list[list] = []
    open_groups: list[tuple] = []  # (key, first member's config, group)
    for run in runs:
        config = run.scenario.diagram_config()
        # Two members: the checks of what K > 1 members build.
        if not _ensemble_of([config, config]):
            groups.append([run])
            continue
        key = _key(run.scenario)
        for entry in open_groups:
            first_key, first_config, group = entry
            if first_key == key and _ensemble_of([first_config, config]):
                group.append(run)
                if len(group) == batch:
                    open_groups.remove(entry)
                break
        else:
            groups.append([run])
            open_groups.append((key, config, groups[-1]))
    return groups
