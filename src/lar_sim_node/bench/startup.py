"""``lar bench cli``: wall time of short ``lar`` command lines (start-up cost of the CLI).

Each command line runs ``runs`` times as a fresh ``python -m lar_sim_node.cli`` process
(what a user's shell does); the figures are the minimum and the median wall time [s]
per command line, beside a bare ``python -c pass`` (the interpreter's own start-up) for
scale. The target is <= 0.3 s for ``--help``, ``<cmd> --help`` and
argument errors: those must not import NumPy, SciPy, numba, python-control, rclpy,
matplotlib, Ray or rosbags (``tests/lar_sim_node/cli/test_help_imports.py`` checks the
imports, this bench the time).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from collections.abc import Sequence

__all__ = ["COMMAND_LINES", "run", "time_command"]

#: Command lines timed by default: help, a subcommand's help, three argument errors, version.
COMMAND_LINES: tuple[tuple[str, ...], ...] = (
    ("--help",),
    ("simulate", "--help"),
    ("simulate", "--bogus"),
    ("simulate", "calm", "--seed", "-1"),
    ("simulate", "calm", "--controller", "pidd"),
    ("--version",),
)


def time_command(argv: Sequence[str], runs: int) -> list[float]:
    """Wall times [s] of ``runs`` fresh processes ``python argv`` (stdout, stderr dropped)."""
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, *argv], stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, env=env, check=False)
        times.append(time.perf_counter() - t0)
    return times


def run(runs: int = 10) -> dict[str, object]:
    """``{"python -c pass": {...}, "lar --help": {"min_s", "median_s"}, ...}`` over ``runs``."""
    out: dict[str, object] = {"runs": runs}
    lines = [("python -c pass", ["-c", "pass"])] + [
        ("lar " + " ".join(a), ["-m", "lar_sim_node.cli", *a]) for a in COMMAND_LINES]
    for name, argv in lines:
        t = time_command(argv, runs)
        out[name] = {"min_s": min(t), "median_s": statistics.median(t)}
    return out
