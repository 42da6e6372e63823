"""Saving a figure without writing through anything: a stamped temporary
file in the figure's own directory, renamed over the target. A target that
is a symlink, or a directory that is one, is refused (OutputDirError, one
line), so a figure never lands outside the results directory."""

from __future__ import annotations

import os
from pathlib import Path

from drake_admittance.results.store import OutputDirError, temp_path


def save_figure(fig, path: str | Path, dpi: int = 100) -> Path:
    """Saves ``fig`` as the PNG ``path`` (see the module docstring)."""
    path = Path(path)
    if path.is_symlink():
        raise OutputDirError(f"{path}: is a symlink; refusing to write a figure through it")
    if path.parent.is_symlink():
        raise OutputDirError(f"{path.parent}: is a symlink; refusing to write figures into it")
    if os.path.lexists(path) and not path.is_file():
        raise OutputDirError(f"{path}: exists and is not a file; refusing to replace it")
    tmp = temp_path(path, "tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o644)
    try:
        with os.fdopen(fd, "wb") as f:
            fig.savefig(f, format="png", dpi=dpi)
        os.replace(tmp, path)
    finally:
        if os.path.lexists(tmp):
            os.unlink(tmp)
    return path
