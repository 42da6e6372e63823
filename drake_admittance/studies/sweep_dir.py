"""The sweep directory as a store that never loses data, with the results
store's rules (:mod:`drake_admittance.results.store`) applied to the whole
tree.

- ``manifest.json`` (kind ``sweep``) lists what the sweep wrote at its top
  level (``sweep.yaml``, ``results.csv``, the figures), with sizes and
  SHA-256 checksums, and the run directories it published under
  ``runs/``; each run directory has its own manifest.
- :func:`foreign_entries` names everything else in the tree: a file the
  manifests do not list or that changed since, an unknown directory, any
  symlink (never followed). ``--overwrite`` removes only what the manifests
  list, and refuses, naming them, while anything foreign is there.
- :func:`holding_lock`: one driver per sweep directory, an exclusive
  ``flock`` on ``.sweep.lock`` for the whole sweep; a second driver is
  refused, naming the holder's pid.
- :func:`run_state`: a run counts as done only when its directory's
  manifest verifies (every listed file there, unchanged, nothing else) and
  its recorded scenario equals the expanded run's; a damaged directory is
  kept aside (``runs/<id>.damaged-<date>-<time>``), never deleted.
- Temporaries are removed only by the store's rules: stamped with their
  owner's pid and start time, and only when the owner is gone; a
  moved-aside previous result is restored.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import re
import shutil
from pathlib import Path

import yaml

from drake_admittance.results.store import (
    MANIFEST_FILE,
    MANIFEST_FORMAT,
    OutputDirError,
    _alive,
    _entry,
    _keep_aside,
    clean_stale,
    foreign_files,
    read_manifest,
    temp_path,
)
from drake_admittance.studies.checks import read_run_metrics

LOCK_FILE = ".sweep.lock"
SWEEP_KIND = "sweep"
# Temporaries the sweep writes at its top level: results.csv's and the
# manifest's atomic rewrites, stamped like the store's.
_TOP_TEMP_RE = re.compile(
    r"\.(results\.csv|manifest\.json|sweep\.yaml|[^/]+\.png)\.(\d+)\.(\d+)\.[0-9a-f]{8}\.tmp")
_RUN_ID_RE = re.compile(r"r\d{4,}")


def read_sweep_manifest(out: Path) -> dict | None:
    """The sweep manifest of ``out``, or None if it has no valid one."""
    path = out / MANIFEST_FILE
    if path.is_symlink() or not path.is_file():
        return None
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if (not isinstance(manifest, dict) or manifest.get("format") != MANIFEST_FORMAT
            or manifest.get("kind") != SWEEP_KIND or not isinstance(manifest.get("files"), dict)
            or not isinstance(manifest.get("runs"), list)):
        return None
    for rel, entry in manifest["files"].items():
        if (not isinstance(rel, str) or "/" in rel or rel in ("", ".", "..")
                or not isinstance(entry, dict)):
            return None
    if not all(isinstance(r, str) and _RUN_ID_RE.fullmatch(r) for r in manifest["runs"]):
        return None
    return manifest


def write_sweep_manifest(out: Path, files: list[str], runs: list[str]) -> None:
    """Records ``files`` (top-level names) and the published ``runs``."""
    manifest = {
        "format": MANIFEST_FORMAT, "kind": SWEEP_KIND,
        "files": {name: _entry(out / name) for name in sorted(files) if (out / name).is_file()},
        "runs": sorted(runs),
    }
    write_text_atomic(out, MANIFEST_FILE, json.dumps(manifest, indent=2) + "\n")


def _own_temporary(name: str) -> bool:
    return _TOP_TEMP_RE.fullmatch(name) is not None


def _run_entry_foreign(runs: Path, name: str, listed: set[str]) -> list[str]:
    path = runs / name
    if path.is_symlink():
        return [f"runs/{name} (a symlink)"]
    if name in listed and path.is_dir():
        manifest = read_manifest(path)
        if manifest is None:
            return [f"runs/{name}/{MANIFEST_FILE} (missing or damaged)"]
        return [f"runs/{name}/{rel}" for rel in foreign_files(path, manifest)]
    if name.startswith(".") and re.fullmatch(
            r"\.r\d{4,}\.\d+\.\d+\.[0-9a-f]{8}\.(tmp|old|probe)", name):
        return []  # the store's own temporaries (removed by its rules)
    return [f"runs/{name}" + ("/" if path.is_dir() else "")]


def foreign_entries(out: Path, manifest: dict | None) -> list[str]:
    """What in the sweep directory ``out`` this package did not write (see
    the module docstring); every entry of a directory without a manifest."""
    out = Path(out)
    files = (manifest or {}).get("files", {})
    listed_runs = set((manifest or {}).get("runs", []))
    found = []
    for name in sorted(os.listdir(out)):
        path = out / name
        if name in (MANIFEST_FILE, LOCK_FILE) and manifest is not None \
                and not path.is_symlink():
            continue
        if _own_temporary(name) and path.is_file() and not path.is_symlink():
            continue
        if path.is_symlink():
            found.append(f"{name} (a symlink)")
        elif name == "runs" and path.is_dir() and manifest is not None:
            for run in sorted(os.listdir(path)):
                found += _run_entry_foreign(path, run, listed_runs)
        elif name in files and path.is_file():
            entry = files[name]
            if _entry(path) != {"size": entry.get("size"), "sha256": entry.get("sha256")}:
                found.append(f"{name} (modified)")
        else:
            found.append(name + ("/" if path.is_dir() else ""))
    return found


def remove_previous(out: Path, manifest: dict) -> None:
    """Removes exactly what the manifests list (after :func:`foreign_entries`
    found nothing else)."""
    runs = out / "runs"
    for run in manifest["runs"]:
        path = runs / run
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
    for name in manifest["files"]:
        (out / name).unlink(missing_ok=True)
    (out / MANIFEST_FILE).unlink(missing_ok=True)


def clean_temporaries(out: Path, run_ids: list[str]) -> None:
    """The stale temporaries of dead owners, by the store's rules: each
    run's (a moved-aside result restored where its run is missing) and the
    top level's."""
    runs = out / "runs"
    if runs.is_dir() and not runs.is_symlink():
        for run in run_ids:
            clean_stale(runs / run)
    for name in os.listdir(out):
        match = _TOP_TEMP_RE.fullmatch(name)
        if match and not _alive(int(match.group(2)), match.group(3)):
            with contextlib.suppress(OSError):
                (out / name).unlink()


@contextlib.contextmanager
def holding_lock(out: Path):
    """Holds ``out/.sweep.lock`` exclusively while the sweep runs, and
    removes it after; OutputDirError naming the holder's pid if another
    driver holds it."""
    path = out / LOCK_FILE
    if path.is_symlink():
        raise OutputDirError(f"{out}: --out: {LOCK_FILE} is a symlink; refusing to use it")
    fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip() or "unknown"
            raise OutputDirError(
                f"{out}: --out: another sweep (pid {holder}) is running in this directory"
            ) from None
        try:
            same = os.stat(path, follow_symlinks=False).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if not same:  # its holder removed it as we opened it: it finished just now
            raise OutputDirError(f"{out}: --out: another sweep finished in this directory "
                                 "just now; try again")
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        try:
            yield
        finally:
            with contextlib.suppress(OSError):
                os.unlink(path)
    finally:
        os.close(fd)


def _same_scenario(recorded: Path, expected_text: str) -> bool:
    try:
        with open(recorded, "rb") as f:
            data = f.read(1 << 20)
        return yaml.safe_load(data.decode("utf-8")) == yaml.safe_load(expected_text)
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return False


def run_state(run_dir: Path, scenario_text: str) -> dict | None:
    """The result a published run directory records, or None unless it
    verifies: its manifest lists only files that are there, unchanged,
    nothing else is there, and its scenario.yaml is ``scenario_text``."""
    if run_dir.is_symlink() or not run_dir.is_dir():
        return None
    manifest = read_manifest(run_dir)
    if manifest is None or foreign_files(run_dir, manifest):
        return None
    if any(not (run_dir / rel).is_file() for rel in manifest["files"]):
        return None
    if "scenario.yaml" not in manifest["files"] or "metrics.json" not in manifest["files"]:
        return None
    if not _same_scenario(run_dir / "scenario.yaml", scenario_text):
        return None
    metrics = read_run_metrics(run_dir)
    if metrics is None:
        return None
    run = metrics.get("run") if isinstance(metrics.get("run"), dict) else {}
    wall = run.get("total_wall_time") or run.get("wall_time")
    return {"status": str(manifest.get("status", "failed")), "metrics": metrics,
            "error": str(metrics.get("error", "") or ""),
            "wall_time": wall if isinstance(wall, (int, float)) else float("nan")}


def keep_aside(run_dir: Path) -> Path:
    """Moves a run directory that does not verify out of the way (kept
    whole), so the run can be published again."""
    return _keep_aside(run_dir, run_dir, "damaged")


def write_text_atomic(out: Path, name: str, text: str) -> Path:
    """Writes the top-level file ``name`` through a stamped temporary,
    renamed over it (never through a symlink); no temporary is left."""
    target = out / name
    if target.is_symlink():
        raise OutputDirError(f"{target}: is a symlink; refusing to write through it")
    tmp = temp_path(target, "tmp")
    try:
        with open(tmp, "x", encoding="utf-8", newline="") as f:
            f.write(text)
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)
    return target

