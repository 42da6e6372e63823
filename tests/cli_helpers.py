"""Helpers of the command-line tests: the one-line error contract and
``main`` run in-process with its output captured."""

import contextlib
import io

from drake_admittance.cli import main


def one_line(proc_or_err, prefix: str = "drake-admittance: error: ") -> str:
    """The single stderr line (of a CompletedProcess or a string), which
    starts with ``prefix``, with no traceback anywhere."""
    err = proc_or_err if isinstance(proc_or_err, str) else proc_or_err.stderr
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(prefix), err
    assert "Traceback" not in err
    return lines[0]


def run_main(args):
    """main(args) with stdout and stderr captured: (exit code, stderr)."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main([str(a) for a in args])
    return code, err.getvalue()
