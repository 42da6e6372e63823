"""The driver's half of a task: the results package a worker returned
(:mod:`drake_admittance.results.transport`) becomes a results directory on
the driver, published with the results store's rules (a temporary
directory, the manifest verified, an atomic move, never over foreign
files).

A result says ``ok`` only when its directory is on the driver, complete:
a run whose package is missing or does not match its manifest is
``failed``, the reason in its error. The package is dropped from the result
once written, so the driver holds the bytes of one finished task at a time.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from drake_admittance.results.store import OutputDirError, PendingDir, ResultsWriteError
from drake_admittance.results.transport import TransportError, package_size, unpack


def _undelivered(result: dict, why: str) -> dict:
    out = dict(result)
    out.update(status="failed", metrics=result.get("metrics") or {},
               error=f"its results did not reach the driver: {why}")
    return out


def _take_package(result: dict) -> tuple[dict, dict | None]:
    result = dict(result)
    package = result.pop("package", None)
    if package is not None:
        result["bytes"] = package_size(package)
    elif result.get("status") == "ok":
        result = _undelivered(result, "the task returned no files")
    return result, package


def deliver(result: dict, target: str | Path, *, overwrite: bool = False) -> dict:
    """Publishes ``result``'s package as the results directory ``target``
    (``overwrite``: it may replace a previous run's directory there).
    Returns the result without its package, its status ``failed`` if the
    files did not arrive intact or could not be written."""
    result, package = _take_package(result)
    if package is None:
        return result
    try:
        pending = PendingDir(target, overwrite=overwrite)
    except OutputDirError as e:
        return _undelivered(result, str(e))
    try:
        unpack(package, pending.path)
        pending.publish(result["status"])
    except (TransportError, OutputDirError, ResultsWriteError, OSError) as e:
        pending.discard()
        return _undelivered(result, str(e))
    except BaseException:
        pending.discard()
        raise
    return result


def deliver_into(result: dict, directory: str | Path) -> dict:
    """Writes ``result``'s package as the new directory ``directory`` (a
    member of a comparison being written); as :func:`deliver` for the
    result."""
    result, package = _take_package(result)
    if package is None:
        return result
    try:
        unpack(package, directory)
    except (TransportError, OSError) as e:
        shutil.rmtree(directory, ignore_errors=True)
        return _undelivered(result, str(e))
    return result

