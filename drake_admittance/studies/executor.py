"""The execution engine of ``compare`` and ``sweep``: scenarios run as tasks
on Dask distributed workers, each in its own process.

No Drake object crosses a process boundary, and no path does: workers need
no file system in common with the driver. A task is :func:`run_task`, a
module-level function of plain data (the resolved scenario's YAML text, its
name, the wall-time limit); it writes the results directory with
:func:`run_scenario` into a temporary directory local to its worker and
returns plain data: status, metrics, wall time, the error's one line, and
the results directory's files as bytes with their manifest
(:mod:`drake_admittance.results.transport`). The driver publishes them
(:mod:`drake_admittance.studies.delivery`) as each task finishes.

:class:`Executor` starts a local cluster (``LocalCluster(n_workers=<cores>,
threads_per_worker=1, processes=True, dashboard_address=None)``, workers
started by *spawn*, one thread each: ``DRAKE_NUM_THREADS``,
``OMP_NUM_THREADS``, ``MKL_NUM_THREADS``, ``OPENBLAS_NUM_THREADS`` = 1) or
connects to a running scheduler (``tcp://host:8786`` or a scheduler file).
:meth:`Executor.map` keeps at most one task per worker thread in flight and
turns every way a task can end into a result, never an exception:

- the run's own status (``ok``, ``failed``, ``timeout``) and any exception
  of the task (``failed``, with its one line);
- a worker process that dies during a task (out of memory, a segfault,
  ``kill -9``): the scheduler retries the task once on another worker
  (``distributed.scheduler.allowed-failures`` = 1), then it is ``crashed``;
- a task still running ``wall_time_limit`` + :data:`TIMEOUT_MARGIN` after it
  started (a hang the simulator's own limit cannot stop): its worker is
  restarted and it is ``timeout``.

Ctrl-C or SIGTERM during :meth:`Executor.map` cancels every task not
finished and raises :class:`Interrupted`, which carries the results that
did finish.

On a cluster started by hand, the workers should run one thread with the
thread variables above, and the scheduler should have ``allowed-failures:
1``. Connecting to it waits at most :data:`CONNECT_TIMEOUT` seconds; a
scheduler that cannot be reached, a scheduler file that does not exist or
holds no address, raise :class:`ClusterError` (bad input) with one line.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import threading
import time
import uuid
import warnings
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from drake_admittance.studies.tasks import THREAD_ENV, one_line, run_batch_task, run_task

# Dask settings of the driver and (through the nanny) of the local workers.
DASK_CONFIG = {
    "distributed.worker.multiprocessing-method": "spawn",
    "distributed.scheduler.allowed-failures": 1,
    "distributed.scheduler.worker-saturation": 1.0,
    "distributed.nanny.pre-spawn-environ": dict(THREAD_ENV),
    "distributed.worker.daemon": False,
    # The worker's statistical profiler samples every thread's stack every
    # 10 ms and the GIL monitor every 1 ms, both taking the GIL from the
    # task's thread; nothing here reads them.
    "distributed.worker.profile.enabled": False,
    "distributed.admin.system-monitor.gil.enabled": False,
}
# The longest wait for a running scheduler to answer [s].
CONNECT_TIMEOUT = 10.0
# The local cluster's dashboard (with --dashboard): Dask's usual port, on
# this machine only; Dask takes another free port when it is in use.
DASHBOARD_ADDRESS = "127.0.0.1:8787"
# A task running this long past its wall_time_limit [s] has its worker restarted.
TIMEOUT_MARGIN = 30.0
# Statuses of a task's result besides the run's own ("ok", "failed",
# "timeout"): its worker died twice, or it never ran (interrupted sweep).
CRASHED, NOT_RUN = "crashed", "not run"


@dataclass
class Task:
    """One run: ``key`` is unique within a :meth:`Executor.map` call."""

    key: str
    name: str
    text: str
    wall_time_limit: float | None = None
    figures: bool = False
    # The files of a user's arm the task carries (see run_task).
    robot_files: dict | None = field(default=None, repr=False)
    # A batch: the (key, text) of every member, run as one ensemble by
    # run_batch_task (``text`` unused); ``wall_time_limit`` is per member.
    members: list[tuple[str, str]] | None = field(default=None, repr=False)
    # Test hook: run this module-level callable with these arguments instead.
    function: Callable | None = field(default=None, repr=False)
    args: tuple = ()


def task_time_limit(task: Task) -> float:
    """The task's wall-clock limit [s]: a batch's is its members' sum."""
    return task.wall_time_limit * (len(task.members) if task.members else 1)


class ClusterError(ValueError):
    """The cluster cannot be used: a scheduler that does not answer, a bad
    scheduler file, a dashboard that cannot start (bad input: exit 2)."""


class Interrupted(Exception):
    """Ctrl-C or SIGTERM stopped :meth:`Executor.map`; ``results`` holds the
    tasks that finished (key -> result)."""

    def __init__(self, results: dict[str, dict], signum: int):
        super().__init__("interrupted")
        self.results = results
        self.signum = signum


class _Stop(BaseException):
    def __init__(self, signum: int):
        self.signum = signum


@contextlib.contextmanager
def _stop_on_signals():
    """SIGINT and SIGTERM raise _Stop in the main thread while active."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise _Stop(signum)

    previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


def check_dashboard_available() -> None:
    """ClusterError unless Dask's dashboard can start (it needs bokeh)."""
    import importlib.util

    if importlib.util.find_spec("bokeh") is None:
        raise ClusterError("--dashboard: needs bokeh; install it with "
                           "pip install 'drake_admittance[dashboard]'")


def scheduler_file_address(path: str) -> str:
    """The scheduler address a Dask scheduler file records; ClusterError if
    the file is missing, unreadable or holds no address."""
    import json

    where = f"--scheduler-file {path}"
    try:
        with open(path, "rb") as f:
            data = f.read(1 << 20)
    except OSError as e:
        raise ClusterError(f"{where}: cannot read it: {e.strerror or e}") from None
    try:
        address = json.loads(data.decode("utf-8")).get("address")
    except (UnicodeDecodeError, ValueError, AttributeError):
        address = None
    if not isinstance(address, str) or not address:
        raise ClusterError(f"{where}: holds no scheduler address (a JSON object with "
                           "\"address\", as dask scheduler --scheduler-file writes)")
    return address


def _serves_dashboard(dask_scheduler) -> bool:
    """Runs on the scheduler: whether it runs Dask's (bokeh) dashboard."""
    import sys

    return "distributed.dashboard.scheduler" in sys.modules


def _kill_worker_process(dask_worker) -> None:
    """Runs on a nanny (``dask_worker`` is the Nanny): SIGKILL to its worker
    process, which the nanny then restarts, however hung the worker is."""
    os.kill(dask_worker.process.process.pid, signal.SIGKILL)


def _processing_on(dask_scheduler) -> dict[str, str]:
    """Runs on the scheduler: task key -> address of the worker running it."""
    return {str(key): ts.processing_on.address
            for key, ts in dask_scheduler.tasks.items()
            if ts.processing_on is not None}


class Executor:
    """A Dask client on a local cluster (default) or a running scheduler.

    ``workers``: local worker processes (default: the number of cores);
    ``scheduler``: a scheduler address (``tcp://host:8786``);
    ``scheduler_file``: a scheduler file; ``dashboard``: start the local
    cluster's dashboard (needs ``bokeh``); ``on_dashboard(url)`` is called
    once connected where the cluster has a dashboard. Use as a context
    manager."""

    def __init__(self, workers: int | None = None, *, scheduler: str | None = None,
                 scheduler_file: str | None = None, timeout_margin: float = TIMEOUT_MARGIN,
                 poll_interval: float = 0.2, dashboard: bool = False,
                 connect_timeout: float = CONNECT_TIMEOUT,
                 on_dashboard: Callable[[str], None] | None = None):
        if scheduler and scheduler_file:
            raise ValueError("scheduler: give a scheduler address or a scheduler file, not both")
        if workers is not None and workers < 1:
            raise ValueError(f"workers: must be >= 1, got {workers}")
        self.workers = workers or os.cpu_count() or 1
        self.scheduler = scheduler
        self.scheduler_file = scheduler_file
        self.timeout_margin = timeout_margin
        self.poll_interval = poll_interval
        self.dashboard = dashboard
        self.connect_timeout = connect_timeout
        self.on_dashboard = on_dashboard
        self.client = None
        self.cluster = None
        self.start_time = float("nan")  # seconds to start the cluster and connect
        self._config = None

    # -------------------------------------------------------------- set-up

    def __enter__(self) -> Executor:
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def start(self) -> None:
        import dask
        import distributed  # noqa: F401  (its config defaults, before ours are set)

        start = time.perf_counter()
        for name in ("distributed", "tornado", "asyncio", "bokeh"):
            logging.getLogger(name).setLevel(logging.CRITICAL)
        if self.dashboard:
            check_dashboard_available()
        self._config = dask.config.set(DASK_CONFIG)
        try:
            if self.scheduler or self.scheduler_file:
                self._connect()
            else:
                self._start_local()
        except BaseException:
            self.close()
            raise
        self.start_time = time.perf_counter() - start
        link = self.dashboard_link if self.on_dashboard is not None else None
        if link:
            self.on_dashboard(link)

    def _start_local(self) -> None:
        from distributed import Client, LocalCluster

        with warnings.catch_warnings():  # "Port 8787 is already in use"
            warnings.simplefilter("ignore", UserWarning)
            self.cluster = LocalCluster(
                n_workers=self.workers, threads_per_worker=1, processes=True,
                dashboard_address=DASHBOARD_ADDRESS if self.dashboard else None,
                env=dict(THREAD_ENV), silence_logs=logging.CRITICAL,
            )
        self.client = Client(self.cluster)

    def _connect(self) -> None:
        from distributed import Client

        address = self.scheduler or scheduler_file_address(self.scheduler_file)
        where = f"--scheduler {self.scheduler}" if self.scheduler else \
            f"--scheduler-file {self.scheduler_file}"
        try:
            self.client = Client(address, timeout=f"{self.connect_timeout}s")
        except (OSError, TimeoutError, ValueError) as e:
            raise ClusterError(
                f"{where}: no scheduler answered at {address} within "
                f"{self.connect_timeout:g} s ({one_line(e) or type(e).__name__})") from None

    @property
    def dashboard_link(self) -> str | None:
        """The dashboard's URL, where the cluster runs one: the local cluster
        with ``dashboard``; a running scheduler whose dashboard is on (every
        scheduler serves HTTP, only one with bokeh the dashboard)."""
        if self.client is None or (self.cluster is not None and not self.dashboard):
            return None
        try:
            if self.cluster is None and not self.client.run_on_scheduler(_serves_dashboard):
                return None
            return self.client.dashboard_link
        except Exception:
            return None

    def close(self) -> None:
        with contextlib.suppress(Exception):
            if self.client is not None:
                self.client.close(timeout=10)
        with contextlib.suppress(Exception):
            if self.cluster is not None:
                self.cluster.close(timeout=10)
        self.client = self.cluster = None
        if self._config is not None:
            self._config.__exit__(None, None, None)
            self._config = None

    def num_threads(self) -> int:
        try:
            return max(1, sum(self.client.nthreads().values()))
        except Exception:
            return 1

    # ----------------------------------------------------------------- run

    def map(self, tasks: Iterable[Task],
            on_done: Callable[[Task, dict], None] | None = None,
            on_start: Callable[[Task], None] | None = None) -> dict[str, dict]:
        """Runs ``tasks``, at most one per worker thread at a time, in order
        of submission; calls ``on_done(task, result)`` in this thread as each
        ends. Returns key -> result (see :func:`run_task`; statuses also
        "crashed"). Raises :class:`Interrupted` on Ctrl-C or SIGTERM after
        cancelling what did not finish."""
        from distributed import wait

        pending = deque(tasks)
        running: dict = {}  # future -> task
        results: dict[str, dict] = {}
        seen: dict[str, tuple[str, float]] = {}  # key -> (worker, first seen running)
        try:
            with _stop_on_signals():
                while pending or running:
                    capacity = self.num_threads()
                    while pending and len(running) < capacity:
                        task = pending.popleft()
                        running[self._submit(task)] = task
                        if on_start is not None:
                            on_start(task)
                    try:
                        done, _ = wait(list(running), timeout=self.poll_interval,
                                       return_when="FIRST_COMPLETED")
                    except TimeoutError:
                        done = []
                    for future in done:
                        task = running.pop(future)
                        results[task.key] = self._collect(future)
                        if on_done is not None:
                            on_done(task, results[task.key])
                    for future, task, worker in self._overdue(running, seen):
                        running.pop(future)
                        results[task.key] = self._timeout(future, task, worker)
                        if on_done is not None:
                            on_done(task, results[task.key])
        except (_Stop, KeyboardInterrupt) as e:
            with contextlib.suppress(Exception):
                self.client.cancel(list(running), force=True)
            raise Interrupted(results, getattr(e, "signum", signal.SIGINT)) from None
        return results

    def _submit(self, task: Task):
        key = f"{task.key}-{uuid.uuid4().hex[:8]}"
        if task.function is not None:
            return self.client.submit(task.function, *task.args, key=key, pure=False)
        if task.members is not None:
            return self.client.submit(run_batch_task, task.members, task.name,
                                      task.wall_time_limit, task.figures, task.robot_files,
                                      key=key, pure=False)
        return self.client.submit(run_task, task.text, task.name, task.wall_time_limit,
                                  task.figures, task.robot_files, key=key, pure=False)

    @staticmethod
    def _collect(future) -> dict:
        from distributed import KilledWorker

        try:
            return future.result()
        except KilledWorker:
            return {"status": CRASHED, "metrics": {}, "wall_time": float("nan"),
                    "error": "the worker process died while running it (twice)",
                    "warnings": []}
        except Exception as e:
            return {"status": "failed", "metrics": {}, "wall_time": float("nan"),
                    "error": one_line(f"{type(e).__name__}: {e}"), "warnings": []}

    def _overdue(self, running: dict, seen: dict):
        """The running tasks past their wall_time_limit + margin, with their
        worker. A task's clock starts when the scheduler is first seen to
        run it on a worker, and restarts when it moves to another one."""
        limited = {f.key: (f, t) for f, t in running.items() if t.wall_time_limit is not None}
        if not limited:
            return []
        try:
            where = self.client.run_on_scheduler(_processing_on)
        except Exception:
            return []
        now = time.monotonic()
        overdue = []
        for key, (future, task) in limited.items():
            worker = where.get(str(key))
            if worker is None:
                continue
            if key not in seen or seen[key][0] != worker:
                seen[key] = (worker, now)
            if now - seen[key][1] > task_time_limit(task) + self.timeout_margin:
                overdue.append((future, task, worker))
        return overdue

    def _timeout(self, future, task: Task, worker: str) -> dict:
        with contextlib.suppress(Exception):
            self.client.cancel([future], force=True)
        try:  # the nanny kills its worker process and starts a new one
            self.client.run(_kill_worker_process, workers=[worker], nanny=True)
        except Exception:
            with contextlib.suppress(Exception):
                self.client.restart_workers([worker], timeout=60)
        return {"status": "timeout", "metrics": {}, "wall_time": float("nan"),
                "error": (f"still running {task_time_limit(task) + self.timeout_margin:g} s "
                          "after it started; its worker was restarted"),
                "warnings": []}
