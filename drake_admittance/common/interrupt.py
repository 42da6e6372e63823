"""SIGINT (Ctrl-C) and SIGTERM: both stop a run the same way.

While a run simulates and writes its results (:func:`stop_requests`), the
first SIGINT or SIGTERM only records the request: the simulation stops at
the end of its step, and the logs so far are written with status
"interrupted". A second signal raises KeyboardInterrupt (SIGINT) or
:class:`Interrupted` (SIGTERM) (the run then
writes nothing and removes its temporary directory). Outside a run,
:func:`terminate_raises` turns SIGTERM into :class:`Interrupted` as Python
turns SIGINT into KeyboardInterrupt, so temporary directories are removed
on the way out.

Exit status of the command line: 128 + the signal's number, i.e. 130 for
SIGINT and 143 for SIGTERM (:func:`exit_status`).
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable, Iterator

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(BaseException):
    """A signal ended the program; ``signum`` is which."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def exit_status(signum: int) -> int:
    return 128 + int(signum)


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextlib.contextmanager
def stop_requests() -> Iterator[Callable[[], int]]:
    """Yields a callable returning the number of the first SIGINT/SIGTERM
    received while active (0 if none). Outside the main thread (where
    signals cannot be handled) it always returns 0."""
    if not _main_thread():
        yield lambda: 0
        return
    received = {"signum": 0}

    def handler(signum, frame):
        if received["signum"]:
            raise KeyboardInterrupt if signum == signal.SIGINT else Interrupted(signum)
        received["signum"] = signum

    previous = {s: signal.signal(s, handler) for s in SIGNALS}
    try:
        yield lambda: received["signum"]
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


@contextlib.contextmanager
def terminate_raises() -> Iterator[None]:
    """While active, SIGTERM raises :class:`Interrupted` in the main thread."""
    if not _main_thread():
        yield
        return

    def handler(signum, frame):
        raise Interrupted(signum)

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """While active, SIGINT and SIGTERM are only recorded; on exit they are
    raised again, to the handlers that were in place. For short filesystem
    steps that must not be cut in half (create and remove a probe, move a
    results directory into place)."""
    if not _main_thread():
        yield
        return
    pending: list[int] = []
    previous = {s: signal.signal(s, lambda signum, frame: pending.append(signum))
                for s in SIGNALS}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
        for s in pending:
            signal.raise_signal(s)
