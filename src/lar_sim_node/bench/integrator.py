"""Accuracy and speed of the batch integrator (ROS2) against RK4 at 1 ms on one run.

Both runs are the complete in-process loop (:func:`lar_sim_node.sim.loop.run_in_process`:
controller, winch drives, GPS) of the same scenario and seed, one with
``simulation.integrator=rk4`` and one with ``simulation.integrator=ros2``; the table
compares the standard deviation σ of each recorded quantity after the first
:data:`SETTLE_S` seconds (the start from the static equilibrium) and the wall time.

Command (the table of docs/integrator.md)::

    python -m lar_sim_node.bench.integrator flight_2005_05_27 --duration 600
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lar_sim_node.config.loader import load_scenario
from lar_sim_node.sim.loop import RunResult, run_in_process

__all__ = ["QUANTITIES", "SETTLE_S", "Comparison", "compare", "main"]

#: seconds discarded at the start of both runs before σ is taken [s]
SETTLE_S = 10.0

#: (label, history key, column, floor) of the compared quantities; a σ below its floor
#: (1 µm, 1 mN, 1 µrad: round-off of a structure at rest, e.g. the calm scenario) is not
#: a motion to compare in per cent and is left out of the table
QUANTITIES = (
    ("platform x [m]", "platform_position", 0, 1e-6),
    ("platform y [m]", "platform_position", 1, 1e-6),
    ("platform z [m]", "platform_position", 2, 1e-6),
    ("tension top 1 [N]", "tether_tension_top", 0, 1e-3),
    ("tension top 2 [N]", "tether_tension_top", 1, 1e-3),
    ("tension top 3 [N]", "tether_tension_top", 2, 1e-3),
    ("tension bottom 1 [N]", "tether_tension_bottom", 0, 1e-3),
    ("tension bottom 2 [N]", "tether_tension_bottom", 1, 1e-3),
    ("tension bottom 3 [N]", "tether_tension_bottom", 2, 1e-3),
    ("leash tension [N]", "leash_tension", None, 1e-3),
    ("aerostat x [m]", "aerostat_position", 0, 1e-6),
    ("aerostat y [m]", "aerostat_position", 1, 1e-6),
    ("aerostat z [m]", "aerostat_position", 2, 1e-6),
    ("aerostat roll [rad]", "aerostat_euler", 0, 1e-6),
    ("aerostat pitch [rad]", "aerostat_euler", 1, 1e-6),
    ("aerostat yaw [rad]", "aerostat_euler", 2, 1e-6),
)


@dataclass(frozen=True)
class Comparison:
    """σ of every quantity under both integrators, and the runs' wall times.

    Attributes
    ----------
    rows : list of (label, σ RK4, σ ROS2, difference [%])
    wall_rk4, wall_ros2 : float [s]  Wall time of each run's loop.
    duration : float [s]  Simulated time of each run.
    """

    rows: list[tuple[str, float, float, float]]
    wall_rk4: float
    wall_ros2: float
    duration: float

    def worst_percent(self) -> float:
        """The largest |σ difference| [%] over the quantities (0 if none moved)."""
        return max((abs(r[3]) for r in self.rows), default=0.0)

    def markdown(self) -> str:
        """The table as Markdown."""
        lines = ["| quantity | σ RK4 1 ms | σ ROS2 | difference |", "|---|---|---|---|"]
        for label, a, b, d in self.rows:
            lines.append(f"| {label} | {a:.5g} | {b:.5g} | {d:+.3f} % |")
        lines.append(f"\nwall time of the loop: RK4 {self.wall_rk4:.2f} s "
                     f"(rtf {self.duration / self.wall_rk4:.0f}), ROS2 {self.wall_ros2:.2f} s "
                     f"(rtf {self.duration / self.wall_ros2:.0f}), ratio "
                     f"{self.wall_rk4 / self.wall_ros2:.2f}")
        return "\n".join(lines)


def _sigma(res: RunResult, key: str, col: int | None) -> float:
    t = res.histories["t"]
    v = res.histories[key]
    keep = t >= SETTLE_S
    x = v[keep] if col is None else v[keep, col]
    return float(np.std(x))


def compare(scenario: str, duration: float, overrides: Sequence[str] = (),
            seed: int | None = None) -> Comparison:
    """Run ``scenario`` for ``duration`` [s] under RK4 and ROS2 and compare σ."""
    runs = {}
    walls = {}
    for name in ("rk4", "ros2"):
        sc = load_scenario(scenario, [*overrides, f"simulation.integrator={name}"])
        t0 = time.perf_counter()
        runs[name] = run_in_process(sc, duration=duration, seed=seed)
        walls[name] = time.perf_counter() - t0
    rows = []
    for label, key, col, floor in QUANTITIES:
        a = _sigma(runs["rk4"], key, col)
        b = _sigma(runs["ros2"], key, col)
        if not (np.isfinite(a) and a > floor):
            continue  # no aerostat angles in a tether-only scenario, or at rest
        rows.append((label, a, b, 100.0 * (b - a) / a))
    return Comparison(rows, runs["rk4"].wall_time, runs["ros2"].wall_time, duration)


def main(argv: Sequence[str] | None = None) -> int:
    """Print the comparison table of one scenario (see the module docstring)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--set", action="append", default=[], dest="overrides")
    a = ap.parse_args(argv)
    c = compare(a.scenario, a.duration, a.overrides, a.seed)
    print(f"{a.scenario}, {a.duration:g} s, σ after {SETTLE_S:g} s")
    print(c.markdown())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
