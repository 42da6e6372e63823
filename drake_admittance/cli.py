"""The ``drake-admittance`` command line (a thin layer over ``run``).

    drake-admittance run [SCENARIO_FILE] [--scenario-name N] [--scenario-text Y]
                         [--out DIR] [--overwrite] [--no-figures]
                         [--wall-time-limit SECONDS]
    drake-admittance compare SCENARIO_FILE (--scenario-name A --scenario-name B ...
                         | --comparison NAME) [--scenario-text Y] [--out DIR]
                         [--overwrite] [--jobs N] [--no-figures]
                         [--wall-time-limit SECONDS]
    drake-admittance sweep SPEC [--out DIR] [--workers N | --scheduler ADDR
                         | --scheduler-file F] [--resume [--retry-failed]]
                         [--overwrite] [--no-figures] [--batch K]
    drake-admittance list
    drake-admittance plot DIR [--figure KIND ...]
    drake-admittance animate DIR

``run`` and ``compare`` take ``--animation`` to write the replay page
``animation.html`` (see ``animate``) at the end of the run.

SCENARIO_FILE is a path, or the name of a shipped file (``baxter_saturation``
or ``baxter_saturation.yaml``); without it ``run`` uses the shipped
``baxter_admittance.yaml``. Without ``--scenario-name`` the scenario named
like the file is used, else the file's first one.

Exit status: 0 ok; 1 a simulation failed or hit ``--wall-time-limit``
(status "failed" / "timeout" in ``metrics.json``, logs up to then kept;
for ``compare`` and ``sweep``, any member or run), or the results could
not be written (e.g. a full disk; the output directory is left as it was);
2 bad input, including an output directory that cannot be used or that
appeared during the run (the message says where the result was kept); 130
interrupted by Ctrl-C (SIGINT), 143 by SIGTERM (status "interrupted", logs
up to then kept; a second signal, or one outside the simulation, writes
nothing; ``compare`` and ``sweep`` cancel what did not finish, keep what did
and mark the rest "not run"). A partial result never replaces a complete
one: with ``--overwrite`` it is kept beside it, under the name the message
gives. Bad input prints one line,
``drake-admittance: error: <file>: <field>: <what>``, on stderr; each
violated stability condition one line ``drake-admittance: warning: ...``.
Progress goes to stderr, only when it is a terminal.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from drake_admittance.common.interrupt import Interrupted, exit_status, terminate_raises
from drake_admittance.common.messages import MAX_MESSAGE, one_line
from drake_admittance.config.scenario import FIGURE_KINDS, ScenarioError
from drake_admittance.config.scenario_file import (
    build_error,
    read_scenario_file,
    resolve_scenario_path,
    shipped_scenario_files,
)
from drake_admittance.figures.animate import write_animation
from drake_admittance.figures.remake import remake_figures
from drake_admittance.results.directory import LOG_FILE, ResultsError
from drake_admittance.results.store import OutputDirError, ResultsWriteError
from drake_admittance.runs.run import VariantError, build, check_output_dir, run_scenario
from drake_admittance.studies.compare import run_comparison
from drake_admittance.studies.executor import (
    CONNECT_TIMEOUT,
    ClusterError,
    check_dashboard_available,
    scheduler_file_address,
)

PROG = "drake-admittance"
EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130
_FAILURE_WORDS = {"failed": "simulation failed", "timeout": "simulation timed out",
                  "interrupted": "simulation interrupted", "not run": "not run",
                  "crashed": "simulation crashed its worker"}


class BadInput(Exception):
    """Bad input; the message is the single line to print."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, same format as the other input errors
        command = self.prog.removeprefix(PROG).strip()
        raise BadInput(f"{command}: {message}" if command else message)


def make_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog=PROG,
        description="Force-sensorless admittance control with neural learning under "
        "actuator saturation, simulated in Drake.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    run = sub.add_parser("run", help="simulate one scenario and write its results directory")
    run.add_argument("scenario_file", nargs="?", metavar="SCENARIO_FILE",
                     help="scenario file or shipped file name (default: baxter_admittance)")
    run.add_argument("--scenario-name", help="scenario of the file (default: see --help)")
    _common(run)

    compare = sub.add_parser("compare", help="simulate several scenarios in parallel and "
                             "overlay their figures")
    compare.add_argument("scenario_file", metavar="SCENARIO_FILE")
    compare.add_argument("--scenario-name", action="append", default=[],
                         help="a scenario to compare (repeat)")
    compare.add_argument("--comparison", help="a comparison listed in the file")
    _cluster(compare)
    compare.add_argument("--jobs", type=int, default=None, dest="jobs",
                         help=argparse.SUPPRESS)  # the former name of --workers
    _common(compare)

    sweep = sub.add_parser("sweep", help="run a parameter sweep (a spec file or a shipped "
                           "study) and write its table of results")
    sweep.add_argument("spec", metavar="SPEC",
                       help="sweep spec file or shipped study name (scenarios/studies)")
    sweep.add_argument("--out", type=Path, default=None, metavar="DIR",
                       help="sweep directory (default: results/<spec name>)")
    _cluster(sweep)
    sweep.add_argument("--resume", action="store_true",
                       help="continue a sweep in DIR: skip runs that are ok")
    sweep.add_argument("--retry-failed", action="store_true",
                       help="with --resume: rerun failed, timed-out and crashed runs too")
    sweep.add_argument("--overwrite", action="store_true",
                       help="replace a previous sweep in DIR")
    sweep.add_argument("--no-figures", action="store_true",
                       help="do not draw the summary figures")
    sweep.add_argument("--batch", type=int, default=None, metavar="K",
                       help="simulate up to K compatible runs as one ensemble diagram per "
                       "task (default: the spec's batch, else 1; see docs/sweeps.md)")

    sub.add_parser("list", help="list the shipped scenarios and comparisons")

    plot = sub.add_parser("plot", help="remake the figures of a results or comparison "
                          "directory without simulating")
    plot.add_argument("directory", metavar="DIR")
    plot.add_argument("--figure", action="append", choices=FIGURE_KINDS, default=None,
                      help="figure to draw (repeat; default: the scenario's)")

    animate = sub.add_parser("animate", help="write DIR/animation.html, a self-contained "
                             "replay page of a results or comparison directory (replaces "
                             "an earlier one)")
    animate.add_argument("directory", metavar="DIR")
    return parser


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scenario-text", default="", metavar="YAML",
                   help="YAML mapping merged over the scenario, e.g. '{final_time: 0.5}'")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="results directory (default: results/<name>)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace a previous run in the output directory")
    p.add_argument("--no-figures", action="store_true", help="do not draw figures")
    p.add_argument("--animation", action="store_true",
                   help="also write the replay page animation.html (see 'animate')")
    p.add_argument("--wall-time-limit", type=float, default=None, metavar="SECONDS",
                   help="stop a simulation after this much wall-clock time, keeping its "
                   "logs, with status 'timeout' (exit 1); inf: no limit")


def _cluster(p: argparse.ArgumentParser) -> None:
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="local worker processes (default: number of CPUs)")
    p.add_argument("--scheduler", default=None, metavar="ADDR",
                   help="run on a running Dask cluster, e.g. tcp://host:8786 (default: local "
                   f"workers); waits at most {CONNECT_TIMEOUT:g} s for it to answer. Workers "
                   "need no shared disk: results come back through Dask")
    p.add_argument("--scheduler-file", default=None, metavar="FILE",
                   help="run on the Dask cluster of this scheduler file (as --scheduler)")
    p.add_argument("--dashboard", action="store_true",
                   help="start the local cluster's Dask dashboard and print its URL (needs "
                   "bokeh: pip install 'drake_admittance[dashboard]'); with --scheduler the "
                   "cluster's own dashboard link is printed when it has one")


def _check_cluster(args) -> None:
    jobs = getattr(args, "jobs", None)
    if jobs is not None:
        if args.workers is not None and args.workers != jobs:
            raise BadInput(f"{args.command}: give --workers or --jobs (the same), not both")
        args.workers = jobs
    if args.workers is not None and args.workers < 1:
        raise BadInput(f"{args.command}: --workers: must be >= 1, got {args.workers}")
    if args.scheduler and args.scheduler_file:
        raise BadInput(f"{args.command}: give --scheduler or --scheduler-file, not both")
    if args.workers is not None and (args.scheduler or args.scheduler_file):
        raise BadInput(f"{args.command}: --workers: local workers; not with --scheduler")
    if args.dashboard and not (args.scheduler or args.scheduler_file):
        check_dashboard_available()
    if args.scheduler_file:
        scheduler_file_address(args.scheduler_file)


def _print_dashboard(url: str) -> None:
    print(f"{PROG}: Dask dashboard: {url}", file=sys.stderr, flush=True)


def _check_wall_time_limit(args) -> None:
    # inf is allowed: no limit, as without the option.
    limit = args.wall_time_limit
    if limit is not None and not limit > 0:
        raise BadInput(f"{args.command}: --wall-time-limit: must be > 0, got {limit}")


def _report(outcome) -> None:
    words = _FAILURE_WORDS.get(outcome.status, "simulation failed")
    note = f"; {outcome.note}" if getattr(outcome, "note", "") else ""
    print(one_line(f"{PROG}: {words}: {outcome.path}: {outcome.error}{note}"), file=sys.stderr)


class _Progress:
    """Rewrites one stderr line with the simulated time, at most every 0.2 s."""

    def __init__(self, label: str, final_time: float):
        self._label = label
        self._final = final_time
        self._last = 0.0

    def __call__(self, t: float) -> None:
        now = time.monotonic()
        if now - self._last < 0.2:
            return
        self._last = now
        pct = 100.0 * t / self._final if self._final > 0 else 100.0
        sys.stderr.write(f"\r{self._label}: t = {t:.2f} / {self._final:.2f} s ({pct:3.0f}%)")
        sys.stderr.flush()

    def done(self) -> None:
        self._last = 0.0
        self(self._final)
        sys.stderr.write("\n")
        sys.stderr.flush()


def load(scenario_arg: str | None, name: str | None, text: str):
    """The (file, name, scenario) of ``run``'s arguments, validated;
    ScenarioError on bad input."""
    path = resolve_scenario_path(scenario_arg)
    scenario_file = read_scenario_file(path)
    name = scenario_file.default_name() if name is None else name
    return scenario_file, name, scenario_file.load(name, text)


def build_loaded(scenario_file, name: str, scenario, text: str):
    """The diagram of a scenario :func:`load` returned; ScenarioError
    blaming the file or ``--scenario-text`` (see ``build_error``)."""
    try:
        return build(scenario)
    except ValueError as e:
        raise build_error(scenario_file.source, name, text, e) from None


def _cmd_run(args) -> int:
    scenario_file, name, scenario = load(args.scenario_file, args.scenario_name,
                                         args.scenario_text)
    _check_wall_time_limit(args)
    out = args.out if args.out is not None else Path("results") / name
    check_output_dir(out, args.overwrite)
    handles = build_loaded(scenario_file, name, scenario, args.scenario_text)
    tty = sys.stderr.isatty()
    progress = _Progress(name, scenario.final_time) if tty else None
    outcome = run_scenario(scenario, out, name=name, overwrite=args.overwrite,
                           progress=progress, figures=not args.no_figures, handles=handles,
                           wall_time_limit=args.wall_time_limit)
    if progress is not None:
        if outcome.ok:
            progress.done()
        else:
            sys.stderr.write("\n")
    if args.animation and (outcome.path / LOG_FILE).is_file():
        write_animation(outcome.path)
    if not outcome.ok:
        _report(outcome)
        if outcome.status == "interrupted":
            return exit_status(outcome.signum) if outcome.signum else EXIT_INTERRUPTED
        return EXIT_FAILED
    if outcome.note:
        print(f"{PROG}: {outcome.path}: {outcome.note}", file=sys.stderr)
    print(outcome.path)
    return EXIT_OK


def _cmd_compare(args) -> int:
    path = resolve_scenario_path(args.scenario_file)
    scenario_file = read_scenario_file(path)
    comparison = None
    if args.comparison and args.scenario_name:
        raise BadInput("compare: give --comparison or --scenario-name, not both")
    if args.comparison:
        comparison = scenario_file.require_comparison(args.comparison)
        names = list(comparison.scenarios)
        default_out = Path("results") / args.comparison
    elif args.scenario_name:
        names = list(args.scenario_name)
        default_out = Path("results") / f"{path.stem}-compare"
    else:
        raise BadInput("compare: give --comparison NAME or --scenario-name (repeated)")
    if len(set(names)) != len(names):
        raise ScenarioError(scenario_file.source, "--scenario-name", "a scenario is given twice")
    scenarios = []
    for name in names:
        scenario_file.require_name(name)
        scenarios.append((name, scenario_file.load(name, args.scenario_text)))
    _check_cluster(args)
    _check_wall_time_limit(args)
    out = args.out if args.out is not None else default_out
    check_output_dir(out, args.overwrite)
    try:
        outcome = run_comparison(scenarios, out, comparison=comparison,
                                 overwrite=args.overwrite, workers=args.workers,
                                 progress=sys.stderr.isatty(), figures=not args.no_figures,
                                 wall_time_limit=args.wall_time_limit,
                                 scheduler=args.scheduler, scheduler_file=args.scheduler_file,
                                 dashboard=args.dashboard, on_dashboard=_print_dashboard)
    except VariantError as e:
        raise build_error(scenario_file.source, e.name, args.scenario_text, e.error) from None
    if args.animation and any((o.path / LOG_FILE).is_file() for o in outcome.outcomes):
        write_animation(outcome.path)
    failed = [o for o in outcome.outcomes if not o.ok]
    for o in failed:
        _report(o)
    if outcome.note:
        print(f"{PROG}: {outcome.path}: {outcome.note}", file=sys.stderr)
    print(outcome.path)
    if outcome.interrupted:
        return exit_status(outcome.interrupted)
    if any(o.status == "interrupted" for o in failed):
        return EXIT_INTERRUPTED
    return EXIT_FAILED if failed else EXIT_OK


def _cmd_sweep(args) -> int:
    from drake_admittance.studies.spec import load_spec, resolve_spec_path
    from drake_admittance.studies.sweep import run_sweep

    _check_cluster(args)
    if args.retry_failed and not args.resume:
        raise BadInput("sweep: --retry-failed: needs --resume")
    if args.resume and args.overwrite:
        raise BadInput("sweep: give --resume or --overwrite, not both")
    path = resolve_spec_path(args.spec)
    spec = load_spec(path)
    if args.batch is not None:
        from drake_admittance.studies.spec import check_batch

        try:
            check_batch(args.batch, "sweep", "--batch")
        except ValueError as e:
            raise BadInput(str(e)) from None
    out = args.out if args.out is not None else Path("results") / path.stem
    outcome = run_sweep(spec, out, workers=args.workers, scheduler=args.scheduler,
                        scheduler_file=args.scheduler_file, resume=args.resume,
                        retry_failed=args.retry_failed, overwrite=args.overwrite,
                        figures=not args.no_figures, progress=True, dashboard=args.dashboard,
                        on_dashboard=_print_dashboard, batch=args.batch)
    counts = ", ".join(f"{outcome.count(s)} {s}" for s in
                       ("ok", "failed", "timeout", "crashed", "not run") if outcome.count(s))
    skipped = f" ({outcome.skipped} kept from before)" if outcome.skipped else ""
    print(f"{PROG}: sweep: {len(outcome.runs)} runs: {counts}{skipped}", file=sys.stderr)
    print(outcome.path)
    if outcome.interrupted:
        return exit_status(outcome.interrupted)
    return EXIT_OK if outcome.ok else EXIT_FAILED


def _cmd_list(args) -> int:
    for path in shipped_scenario_files():
        scenario_file = read_scenario_file(path)
        print(path.name)
        width = max(len(n) for n in [*scenario_file.names, *scenario_file.comparisons])
        for name in scenario_file.names:
            print(f"  {name:<{width}}  {scenario_file.descriptions[name]}")
        for name, comparison in scenario_file.comparisons.items():
            print(f"  {name:<{width}}  [comparison of {len(comparison.scenarios)}] "
                  f"{comparison.description}")
    from drake_admittance.studies.spec import load_spec, shipped_studies

    studies = shipped_studies()
    if studies:
        print("studies (drake-admittance sweep NAME)")
        width = max(len(p.stem) for p in studies)
        for path in studies:
            print(f"  {path.stem:<{width}}  {load_spec(path).description}")
    return EXIT_OK


def _cmd_plot(args) -> int:
    try:
        paths = remake_figures(args.directory, args.figure)
    except OSError as e:
        where = f" ({e.filename})" if e.filename else ""
        raise ResultsWriteError(f"{args.directory}: could not write the figures: "
                                f"{e.strerror or e}{where}") from None
    for p in paths:
        print(p)
    return EXIT_OK


def _cmd_animate(args) -> int:
    print(write_animation(args.directory))
    return EXIT_OK


COMMANDS = {"run": _cmd_run, "compare": _cmd_compare, "sweep": _cmd_sweep, "list": _cmd_list,
            "plot": _cmd_plot, "animate": _cmd_animate}


def main(argv: list[str] | None = None) -> int:
    parser = make_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return EXIT_OK
        with terminate_raises():
            return COMMANDS[args.command](args)
    except (BadInput, ScenarioError, OutputDirError, ResultsError, ClusterError) as e:
        print(f"{PROG}: error: {_one_line(e)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ResultsWriteError as e:
        print(f"{PROG}: error: {_one_line(e)}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Interrupted as e:
        print(f"{PROG}: interrupted ({e})", file=sys.stderr)
        return exit_status(e.signum)
    except BrokenPipeError:
        # The reader of stdout went away (`drake-admittance list | head`):
        # quiet, as other command-line tools are; the interpreter must not
        # try to flush the dead pipe again at exit.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_FAILED


def _one_line(e: Exception, prefix: str = f"{PROG}: error: ") -> str:
    """The message of ``e`` on one line that, after ``prefix``, is at most
    MAX_MESSAGE characters long."""
    return one_line(str(e), MAX_MESSAGE - len(prefix))


if __name__ == "__main__":
    sys.exit(main())
