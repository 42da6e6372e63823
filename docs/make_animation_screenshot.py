"""Draws docs/baxter_wall_animation.png: the replay page of the
``baxter_wall_admittance`` scenario (scenarios/baxter_wall_contact.yaml),
paused with the hand against the box, as headless Chromium shows it.

    python docs/make_animation_screenshot.py [RESULTS_DIR] [--time SECONDS] [--out PNG]

RESULTS_DIR is a results directory of that scenario (docs/regenerate.sh
leaves one at results/docs/baxter_wall/baxter_wall_admittance); without it,
or when it does not exist, the scenario is run first into
results/docs/baxter_wall_admittance (about 15 s). Needs Chromium on PATH
(Debian: ``apt-get install chromium``).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from drake_admittance import load_scenario, run_scenario
from drake_admittance.figures import animate

HERE = Path(__file__).resolve().parent
NAME = "baxter_wall_admittance"
DEFAULT_DIR = HERE.parent / "results" / "docs" / "baxter_wall" / NAME
# In contact: the hand meets the box at t = 3.7 s and leaves it at 4.5 s.
DEFAULT_TIME = 4.2


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("directory", nargs="?", type=Path, default=DEFAULT_DIR)
    parser.add_argument("--time", type=float, default=DEFAULT_TIME,
                        help=f"time shown [s] (default {DEFAULT_TIME})")
    parser.add_argument("--out", type=Path, default=HERE / "baxter_wall_animation.png")
    args = parser.parse_args(argv)
    directory = args.directory
    if not directory.is_dir():
        directory = HERE.parent / "results" / "docs" / NAME
        _, scenario = load_scenario("baxter_wall_contact", NAME)
        outcome = run_scenario(scenario, directory, name=NAME, overwrite=True, figures=False)
        if not outcome.ok:
            print(f"{NAME}: {outcome.status}: {outcome.error}", file=sys.stderr)
            return 1
    page, _ = animate.animation_html(directory, start_time=args.time)
    with tempfile.TemporaryDirectory() as tmp:
        html = Path(tmp) / "page.html"
        html.write_text(page, encoding="utf-8")
        animate.screenshot(html, args.out, size=(1280, 800), budget_ms=2000)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
