"""The examples run as a user runs them."""

import re
import subprocess
import sys
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_swap_observer_example(tmp_path):
    out = tmp_path / "swap.png"
    result = subprocess.run(
        [sys.executable, str(EXAMPLES / "swap_observer.py"), "--out", str(out),
         "--final-time", "6"],
        capture_output=True, text=True, timeout=300, check=True,
    )
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    errors = [float(x) for x in re.findall(r"RMS observer error ([0-9.]+)", result.stdout)]
    # Both observers follow the 1 N·m pulse: RMS error well below the pulse.
    assert len(errors) == 2
    assert all(0.0 < e < 0.25 for e in errors), errors
