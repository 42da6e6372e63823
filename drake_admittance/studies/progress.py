"""A sweep's progress line on stderr: runs done, their statuses, the
estimated time left.
"""

from __future__ import annotations

import math
import sys
import time

from drake_admittance.common.messages import one_line


class Progress:
    """On a terminal, one line rewritten (done/total, failures, ETA);
    otherwise one line per finished run."""

    def __init__(self, total: int, stream=None, tty: bool | None = None):
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty() if tty is None else tty
        self.total = total
        self.done = 0
        self.failed = 0
        self.start = time.monotonic()

    def update(self, run_id: str, result: dict) -> None:
        self.done += 1
        if result["status"] != "ok":
            self.failed += 1
        elapsed = time.monotonic() - self.start
        eta = elapsed / self.done * (self.total - self.done)
        if self.tty:
            self.stream.write(f"\rsweep: {self.done}/{self.total} done, {self.failed} failed, "
                              f"ETA {_duration(eta)}   ")
            if self.done == self.total:
                self.stream.write("\n")
        else:
            wall = result.get("wall_time")
            wall = f"{wall:.1f} s" if isinstance(wall, float) and math.isfinite(wall) else "-"
            error = f": {one_line(result['error'])}" if result.get("error") else ""
            self.stream.write(f"sweep: [{self.done}/{self.total}] {run_id} {result['status']} "
                              f"({wall}){error}\n")
        self.stream.flush()


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    if seconds >= 3600:
        return f"{seconds // 3600}h{seconds % 3600 // 60:02d}m"
    if seconds >= 60:
        return f"{seconds // 60}m{seconds % 60:02d}s"
    return f"{seconds}s"
