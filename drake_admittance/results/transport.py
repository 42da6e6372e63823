"""A results directory moved between processes as bytes: a worker packs the
directory it wrote into its local temporary space, the task returns the
package through the engine, and the driver unpacks it into its own results
directory. The worker and the driver need no file system in common.

A package is plain data (it pickles as bytes, which Dask sends without a
copy)::

    {"format": PACKAGE_FORMAT, "manifest": <manifest.json's bytes>,
     "files": {"log.npz": b"...", "metrics.json": b"...", ...}}

:func:`pack` takes every file the directory's manifest lists, and refuses a
directory larger than :data:`MAX_PACKAGE_BYTES` in all (a run that big is
recorded ``failed`` with the size in its error, and nothing is sent).
:func:`unpack` writes a package into a new, empty directory and checks it:
every file the manifest lists is there with its size and SHA-256, no other
file is, and no name leaves the directory. Anything else raises
:class:`TransportError` and leaves the directory to be discarded.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from drake_admittance.results.store import MANIFEST_FILE, read_manifest

PACKAGE_FORMAT = "drake-admittance results package 1"
# The largest results directory a task sends back [bytes]: well inside what
# Dask moves in one message, about 32 times a 25 s Baxter run (2 MB).
MAX_PACKAGE_BYTES = 64 << 20


class TransportError(ValueError):
    """A results package that cannot be made or does not arrive intact."""


def _mb(size: int) -> str:
    return f"{size / (1 << 20):.1f} MiB"


def pack(directory: str | Path, limit: int | None = None) -> dict:
    """The package of the results directory ``directory`` (see the module
    docstring); TransportError if it has no valid manifest, a listed file
    is missing, or the files exceed ``limit`` (default
    :data:`MAX_PACKAGE_BYTES`) bytes in all."""
    directory = Path(directory)
    limit = MAX_PACKAGE_BYTES if limit is None else limit
    manifest = read_manifest(directory)
    if manifest is None:
        raise TransportError(f"{directory}: no valid {MANIFEST_FILE}; nothing to send")
    total = sum(entry["size"] for entry in manifest["files"].values())
    if total > limit:
        raise TransportError(
            f"the results directory is {_mb(total)}, over the {_mb(limit)} a task may send "
            "back; shorten final_time or log fewer signals")
    files = {}
    for rel in manifest["files"]:
        path = directory / rel
        if path.is_symlink() or not path.is_file():
            raise TransportError(f"{path}: listed in the manifest but not a file")
        files[rel] = path.read_bytes()
    return {"format": PACKAGE_FORMAT,
            "manifest": (directory / MANIFEST_FILE).read_bytes(), "files": files}


def package_size(package: dict) -> int:
    """The bytes a package carries (files and manifest)."""
    return len(package["manifest"]) + sum(len(b) for b in package["files"].values())


def _check_name(rel: str) -> None:
    parts = Path(rel).parts
    if (not isinstance(rel, str) or not parts or Path(rel).is_absolute() or ".." in parts
            or rel == MANIFEST_FILE or "\\" in rel or "\0" in rel):
        raise TransportError(f"the package names a file outside its directory: {rel!r}")


def _manifest_of(package) -> dict:
    if not isinstance(package, dict) or package.get("format") != PACKAGE_FORMAT:
        raise TransportError("the task's result holds no results package")
    raw, files = package.get("manifest"), package.get("files")
    if not isinstance(raw, bytes) or not isinstance(files, dict):
        raise TransportError("the results package is damaged (no manifest or file list)")
    try:
        manifest = json.loads(raw.decode("utf-8"))
        listed = manifest["files"]
    except (UnicodeDecodeError, ValueError, KeyError, TypeError):
        raise TransportError("the results package's manifest is damaged") from None
    if not isinstance(listed, dict):
        raise TransportError("the results package's manifest is damaged")
    return manifest


def unpack(package: dict, directory: str | Path) -> dict:
    """Writes ``package`` into ``directory`` (created, or an empty directory)
    and verifies it against its manifest. Returns the manifest;
    TransportError names the first file that is missing, extra, of another
    size or checksum."""
    manifest = _manifest_of(package)
    listed, files = manifest["files"], package["files"]
    extra = sorted(set(files) - set(listed))
    missing = sorted(set(listed) - set(files))
    if extra:
        raise TransportError(f"the results package holds a file its manifest does not list: "
                             f"{extra[0]}")
    if missing:
        raise TransportError(f"the results package lacks {missing[0]}, which its manifest "
                             "lists")
    directory = Path(directory)
    if not directory.is_dir() or directory.is_symlink() or any(directory.iterdir()):
        os.mkdir(directory)
    for rel, data in files.items():
        _check_name(rel)
        entry = listed[rel]
        if not isinstance(data, bytes) or not isinstance(entry, dict):
            raise TransportError(f"the results package's {rel} is damaged")
        if len(data) != entry.get("size") or \
                hashlib.sha256(data).hexdigest() != entry.get("sha256"):
            raise TransportError(f"{rel} arrived with another size or checksum than its "
                                 "manifest records")
        path = directory / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "xb") as f:
            f.write(data)
    (directory / MANIFEST_FILE).write_bytes(package["manifest"])
    if read_manifest(directory) is None:
        raise TransportError(f"the results package's {MANIFEST_FILE} is not a valid manifest")
    return manifest
