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


def _batchable(scenario) -> bool:
    from drake_admittance.ensemble.diagram import check_members

    config = scenario.diagram_config()
    try:  # two members: the checks of what K > 1 members build
        check_members([config, config])
    except (ValueError, TypeError, AttributeError):
        return False
    return True


def _compatible(first, scenario) -> bool:
    from drake_admittance.ensemble.diagram import check_members

    if _key(first) != _key(scenario):
        return False
    try:
        check_members([first.diagram_config(), scenario.diagram_config()])
    except (ValueError, TypeError, AttributeError):
        return False
    return True


def group_runs(runs: list, batch: int) -> list[list]:
    """The runs (``Run`` objects with a ``scenario``) in groups of at most
    ``batch`` compatible runs, each group in run order."""
    if batch <= 1:
        return [[run] for run in runs]
    groups: list[list] = []
    open_groups: list[list] = []
    for run in runs:
        if not _batchable(run.scenario):
            groups.append([run])
            continue
        for group in open_groups:
            if _compatible(group[0].scenario, run.scenario):
                group.append(run)
                if len(group) == batch:
                    open_groups.remove(group)
                break
        else:
            group = [run]
            groups.append(group)
            open_groups.append(group)
    return groups
