"""The results directory as a store that never loses data.

A run (or a comparison) writes its results into a temporary directory beside
the target and moves it into place at the end (:class:`PendingDir`):

- The temporary directory is named ``.<name>.<pid>.<start>.<random>.tmp``:
  it records its owner's process id and the process's start time (clock
  ticks since boot, from ``/proc/<pid>/stat``), so a later run into the same
  target removes the leftovers of a killed or crashed one, and only those:
  a directory whose owner still runs (same pid *and* start time) is left
  alone (:func:`clean_stale`).
- Every results directory holds ``manifest.json``: the files the run wrote,
  with their sizes and SHA-256 checksums. ``overwrite`` replaces only a
  directory that holds exactly those files, unmodified; a directory with
  any other file (or none of ours) is refused, naming the foreign files
  (:func:`check_target`).
- The final move never replaces a directory that appeared in the meantime:
  ``renameat2(RENAME_NOREPLACE)`` for a new target, ``RENAME_EXCHANGE`` to
  swap in a replacement atomically (with two plain renames under a lock as
  the fallback where the kernel or filesystem lacks them). Publishing holds
  an exclusive ``flock`` on the parent directory, so two of our processes
  publish into one parent one at a time. A run that loses the race keeps
  its result beside the target (:class:`PublishConflict` names where).
- A run that did not complete (failed, timed out, interrupted) never
  replaces a complete earlier result: it is kept beside it, as
  ``<name>.<status>-<date>-<time>``.
- A symlinked target is written through: the results go into the
  directory the link points to, and the link stays.
- :func:`check_target` also checks, before any simulation, that the target
  can be written (a probe directory and file in its nearest existing
  ancestor), so a read-only or full filesystem, a path below a file or
  under ``/proc`` is refused at once.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import fcntl
import hashlib
import json
import os
import re
import shutil
import time
import uuid
from pathlib import Path

from drake_admittance.common.interrupt import deferred

MANIFEST_FILE = "manifest.json"
MANIFEST_FORMAT = "drake-admittance results"
# Kinds of the entries a run creates beside its target.
_TEMP_KINDS = ("tmp", "old", "probe")
_TEMP_RE = re.compile(r"(\d+)\.(\d+)\.([0-9a-f]{8})\.(tmp|old|probe)")
# How long publishing waits for another process's lock on the parent [s].
LOCK_TIMEOUT = 60.0
# How many foreign files an error message names.
_NAMED = 5


class OutputDirError(ValueError):
    """The output directory cannot be used (bad input: exit 2)."""


class PublishConflict(OutputDirError):
    """The target changed while the run was simulating; ``kept`` is where
    this run's result was kept instead."""

    def __init__(self, message: str, kept: Path):
        super().__init__(message)
        self.kept = kept


class ResultsWriteError(RuntimeError):
    """Writing the results failed (e.g. the disk filled up); the target is
    as it was."""


# ------------------------------------------------------------------ owners


def _start_time(pid: int) -> str | None:
    """The start time of process ``pid`` (clock ticks since boot), "0" where
    /proc is unavailable but the process exists, None if there is none."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        if Path("/proc/self/stat").exists():
            return None
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return None
        except PermissionError:
            pass
        return "0"
    except OSError:
        return None
    # The command name (field 2) is in parentheses and may hold spaces.
    return stat[stat.rindex(")") + 2:].split()[19]


def _owner() -> str:
    return f"{os.getpid()}.{_start_time(os.getpid())}"


def _alive(pid: int, start: str) -> bool:
    now = _start_time(pid)
    return now is not None and (now == start or now == "0")


def temp_path(target: Path, kind: str) -> Path:
    """A fresh ``.<name>.<pid>.<start>.<random>.<kind>`` beside ``target``."""
    assert kind in _TEMP_KINDS
    return target.with_name(f".{target.name}.{_owner()}.{uuid.uuid4().hex[:8]}.{kind}")


def clean_stale(target: Path) -> list[Path]:
    """Removes the temporary entries of ``target`` whose owner is gone; a
    ``.old`` (an earlier result moved aside) is moved back when the target
    is missing. Returns what was removed or restored."""
    parent, prefix = target.parent, f".{target.name}."
    done = []
    try:
        entries = list(os.scandir(parent))
    except OSError:
        return done
    for entry in entries:
        if not entry.name.startswith(prefix):
            continue
        match = _TEMP_RE.fullmatch(entry.name[len(prefix):])
        if match is None or not entry.is_dir(follow_symlinks=False):
            continue
        pid, start, _, kind = match.groups()
        if _alive(int(pid), start):
            continue
        path = Path(entry.path)
        if kind == "old" and not os.path.lexists(target):
            with contextlib.suppress(OSError):
                _rename_noreplace(path, target)
                done.append(path)
                continue
        shutil.rmtree(path, ignore_errors=True)
        done.append(path)
    return done


# ------------------------------------------------------------------ manifest


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _entry(path: Path) -> dict:
    return {"size": path.stat().st_size, "sha256": _sha256(path)}


def _files_under(directory: Path) -> list[str]:
    """Every file below ``directory`` (relative, '/'-separated), manifest
    excluded."""
    out = []
    for root, _, files in os.walk(directory):
        for f in files:
            rel = (Path(root) / f).relative_to(directory).as_posix()
            if rel != MANIFEST_FILE:
                out.append(rel)
    return sorted(out)


def write_manifest(directory: Path, kind: str, status: str) -> Path:
    """Records every file below ``directory`` in its manifest."""
    directory = Path(directory)
    manifest = {
        "format": MANIFEST_FORMAT,
        "kind": kind,
        "status": status,
        "files": {rel: _entry(directory / rel) for rel in _files_under(directory)},
    }
    path = directory / MANIFEST_FILE
    path.write_text(json.dumps(manifest, indent=2) + "\n", encoding="utf-8")
    return path


def read_manifest(directory: Path) -> dict | None:
    """The manifest of ``directory``, or None if it has no valid one."""
    path = Path(directory) / MANIFEST_FILE
    if path.is_symlink() or not path.is_file():
        return None
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(manifest, dict) or manifest.get("format") != MANIFEST_FORMAT:
        return None
    files = manifest.get("files")
    if not isinstance(files, dict):
        return None
    for rel, entry in files.items():
        parts = Path(rel).parts
        if (not parts or Path(rel).is_absolute() or ".." in parts or not isinstance(entry, dict)
                or not isinstance(entry.get("size"), int)
                or not isinstance(entry.get("sha256"), str)):
            return None
    return manifest


def record_files(directory: Path, paths) -> None:
    """Updates the manifest of ``directory`` (if it has one) for files this
    program has just (re)written there, e.g. remade figures."""
    directory = Path(directory)
    manifest = read_manifest(directory)
    if manifest is None:
        return
    for p in paths:
        rel = Path(p).resolve().relative_to(directory.resolve()).as_posix()
        manifest["files"][rel] = _entry(directory / rel)
    (directory / MANIFEST_FILE).write_text(json.dumps(manifest, indent=2) + "\n",
                                           encoding="utf-8")


def foreign_files(directory: Path, manifest: dict) -> list[str]:
    """The entries below ``directory`` that its manifest does not account
    for: files it does not list, listed files changed since, symlinks, and
    directories that hold no listed file ('/'-terminated)."""
    directory = Path(directory)
    listed = manifest["files"]
    prefixes = {Path(rel).parent.as_posix() for rel in listed}
    prefixes |= {p.as_posix() for rel in listed for p in Path(rel).parents}
    out = []
    for root, dirs, files in os.walk(directory):
        here = Path(root)
        for d in list(dirs):
            rel = (here / d).relative_to(directory).as_posix()
            if (here / d).is_symlink() or rel not in prefixes:
                out.append(rel + "/")
                dirs.remove(d)
        for f in files:
            path = here / f
            rel = path.relative_to(directory).as_posix()
            if rel == MANIFEST_FILE:
                continue
            if rel not in listed or path.is_symlink():
                out.append(rel)
            elif _entry(path) != {"size": listed[rel]["size"], "sha256": listed[rel]["sha256"]}:
                out.append(f"{rel} (modified)")
    return sorted(out)


def _name_some(names: list[str]) -> str:
    shown = ", ".join(names[:_NAMED])
    return shown + (f" and {len(names) - _NAMED} more" if len(names) > _NAMED else "")


# ------------------------------------------------------------------ target


def resolve_target(out: str | Path) -> Path:
    """The directory to write for ``--out``: the path itself, or where it
    points if it is a symlink. Refuses a path without a name of its own
    ('', '.', '..', '/')."""
    raw = os.fspath(out)
    if raw in ("", ".") or Path(raw).name in ("", ".", ".."):
        raise OutputDirError(f"--out: must name a directory to create or replace, got '{raw}'")
    path = Path(raw)
    if path.is_symlink():
        path = Path(os.path.realpath(path))
        if path.name in ("", ".", ".."):
            raise OutputDirError(f"{raw}: --out: a symlink to '{path}', which has no name")
    return path


def _refusal(target: Path, overwrite: bool) -> str | None:
    """Why the existing ``target`` must not be replaced, or None."""
    if not target.is_dir():
        return "exists and is not a directory"
    entries = sorted(os.listdir(target))
    if not entries:
        return None
    manifest = read_manifest(target)
    if manifest is None:
        names = [e + ("/" if (target / e).is_dir() else "") for e in entries]
        return (f"is a non-empty directory that does not hold a previous run "
                f"(no {MANIFEST_FILE}; holds {_name_some(names)}); refusing to replace it")
    foreign = foreign_files(target, manifest)
    if foreign:
        return (f"holds files that are not the previous run's ({_name_some(foreign)}); "
                "refusing to replace it")
    if not overwrite:
        return "holds a previous run; pass --overwrite to replace it"
    return None


def _probe(target: Path) -> None:
    """Creates and removes a directory and a small file where ``target``
    will be created; raises OutputDirError if that fails."""
    ancestor = target.parent
    while not os.path.lexists(ancestor) and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise OutputDirError(f"{target}: --out: {ancestor} is not a directory")
    probe = Path(ancestor) / temp_path(target, "probe").name
    try:
        with deferred():
            os.mkdir(probe)
            try:
                with open(probe / "probe", "wb") as f:
                    f.write(b"\0" * 4096)
                    f.flush()
                    os.fsync(f.fileno())
            finally:
                shutil.rmtree(probe, ignore_errors=True)
    except OSError as e:
        raise OutputDirError(
            f"{target}: --out: cannot write in {ancestor}: {e.strerror or e}") from None


def _non_empty(path: Path) -> bool:
    try:
        return path.is_dir() and bool(os.listdir(path))
    except OSError:
        return False


def check_target(out: str | Path, overwrite: bool = False) -> Path:
    """The directory ``--out`` names, checked: it is missing, empty, or holds
    exactly a previous run (then ``overwrite`` is needed), and its
    filesystem can be written. Raises OutputDirError (one line) otherwise."""
    target = resolve_target(out)
    if os.path.lexists(target):
        why = _refusal(target, overwrite)
        if why:
            raise OutputDirError(f"{target}: --out: {why}")
    _probe(target)
    return target


# ------------------------------------------------------------------ renames

_RENAME_NOREPLACE, _RENAME_EXCHANGE, _AT_FDCWD = 1, 2, -100
_renameat2 = None
with contextlib.suppress(OSError, AttributeError):
    _renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    _renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                           ctypes.c_uint]
_UNSUPPORTED = (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP)


def _renameat2_call(src: Path, dst: Path, flags: int) -> bool:
    """True if renameat2 did it; False if unsupported here; raises OSError."""
    if _renameat2 is None:
        return False
    if _renameat2(_AT_FDCWD, os.fsencode(src), _AT_FDCWD, os.fsencode(dst), flags) == 0:
        return True
    err = ctypes.get_errno()
    if err in _UNSUPPORTED:
        return False
    raise OSError(err, os.strerror(err), str(dst))


def _rename_noreplace(src: Path, dst: Path) -> None:
    """Renames ``src`` to ``dst``; FileExistsError if ``dst`` exists (even
    as an empty directory)."""
    if _renameat2_call(src, dst, _RENAME_NOREPLACE):
        return
    if os.path.lexists(dst):  # the fallback; the parent's lock covers our own processes
        raise FileExistsError(errno.EEXIST, os.strerror(errno.EEXIST), str(dst))
    os.rename(src, dst)


def _swap(new: Path, target: Path) -> Path:
    """Puts ``new`` in place of ``target``; returns where the old one went."""
    if _renameat2_call(new, target, _RENAME_EXCHANGE):
        return new
    old = temp_path(target, "old")
    os.rename(target, old)
    os.rename(new, target)
    return old


@contextlib.contextmanager
def _locked(directory: Path):
    fd = os.open(directory, os.O_RDONLY)
    try:
        deadline = time.monotonic() + LOCK_TIMEOUT
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() > deadline:
                    raise OutputDirError(
                        f"{directory}: another process holds its lock") from None
                time.sleep(0.05)
        yield
    finally:
        os.close(fd)


def _keep_aside(tmp: Path, target: Path, tag: str) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    for k in range(1, 1000):
        kept = target.with_name(f"{target.name}.{tag}-{stamp}" + (f"-{k}" if k > 1 else ""))
        try:
            _rename_noreplace(tmp, kept)
            return kept
        except FileExistsError:
            continue
    raise OutputDirError(f"{target}: --out: no free name to keep this run's result; it is in "
                         f"{tmp}")


# ------------------------------------------------------------------ pending


class PendingDir:
    """A results directory being written: ``path`` is the temporary
    directory to write into; :meth:`publish` moves it to the target,
    :meth:`discard` removes it.

    Creating one checks the target (:func:`check_target`), removes the
    stale temporary directories of the same target and creates the
    temporary one (mode from the umask)."""

    def __init__(self, out: str | Path, *, overwrite: bool = False, kind: str = "run"):
        # Whether a previous run is there, seen before the check passes it: a
        # target that appears after this is another run's, never replaced.
        self._existed = _non_empty(resolve_target(out))
        self.target = check_target(out, overwrite)
        self.overwrite = overwrite
        self.kind = kind
        try:
            self.target.parent.mkdir(parents=True, exist_ok=True)
            clean_stale(self.target)
            self.path = temp_path(self.target, "tmp")
            with deferred():
                os.mkdir(self.path)
        except OSError as e:
            raise OutputDirError(f"{self.target}: --out: cannot write: {e.strerror or e}"
                                 ) from None

    def discard(self) -> None:
        shutil.rmtree(self.path, ignore_errors=True)

    def publish(self, status: str) -> tuple[Path, str]:
        """Writes the manifest and moves the directory into place.

        Returns (where the results are, a note for the user or ""). A result
        with a status other than "ok" is kept beside a complete earlier one
        instead of replacing it (the note says so). Raises PublishConflict
        when the target changed since the check (the result is kept beside
        it), ResultsWriteError when the disk refuses the manifest.
        SIGINT and SIGTERM wait until it is done."""
        with deferred():
            return self._publish(status)

    def _publish(self, status: str) -> tuple[Path, str]:
        try:
            write_manifest(self.path, self.kind, status)
        except OSError as e:
            self.discard()
            raise ResultsWriteError(
                f"{self.target}: could not write the results: {e.strerror or e}") from None
        target = self.target
        with _locked(target.parent):
            if os.path.lexists(target) and target.is_dir() and not os.listdir(target):
                with contextlib.suppress(OSError):
                    os.rmdir(target)  # an empty directory is as good as none
            if not os.path.lexists(target):
                try:
                    _rename_noreplace(self.path, target)
                    return target, ""
                except FileExistsError:
                    pass
            why = (_refusal(target, self.overwrite) if self._existed
                   else "appeared while this run was simulating")
            if why:
                kept = _keep_aside(self.path, target, "conflict")
                raise PublishConflict(
                    f"{target}: --out: {why}; this run's result was kept in {kept}", kept)
            earlier = read_manifest(target) or {}
            if status != "ok" and earlier.get("status") == "ok":
                kept = _keep_aside(self.path, target, status)
                return kept, f"the complete earlier result in {target} was kept"
            old = _swap(self.path, target)
            # Files that another program put there after the check are kept.
            previous = read_manifest(old)
            if previous is None or foreign_files(old, previous):
                kept = _keep_aside(old, target, "previous")
                return target, f"files added to {target} during the run were kept in {kept}"
        shutil.rmtree(old, ignore_errors=True)
        return target, ""
