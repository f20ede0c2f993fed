"""``lar bench soak --minutes N``: does a long realtime graph run stay within its memory?

Runs the reference graph (``symmetric`` with PID, as ``lar bench graph``) with
``--clock realtime`` for N minutes of wall (= sim) time and samples the resident set
size (``VmRSS`` of ``/proc/<pid>/status``) of every node process and of the launcher
once a second. For each it reports the RSS at the start (the first sample once
:data:`WARMUP_S` of sim time have passed: start-up, numba loading and DDS discovery are
over), at the end (the first sample at the final sim time: the plant's last second) and
the peak, the growth (end − start) in MB and that growth per hour of run, and the last
sample (``final_mb``: for the launcher, after it read the histories for the summary).
Target: a 1-hour soak within +50 MB per node. ``record``: also record every topic into a
bag (the recorder's RSS).
"""

from __future__ import annotations

import math
import os
import tempfile
import threading
import time
from pathlib import Path

__all__ = ["WARMUP_S", "rss_lines", "rss_mb", "run"]

#: Sim time [s] after which the start sample is taken.
WARMUP_S = 10.0
_ROLES = {"plant_node": "plant", "gps_node": "gps", "winch_node": "winch",
          "controller_node": "controller", "recorder_node": "recorder",
          "foxglove_node": "foxglove"}


def rss_mb(pid: int) -> float | None:
    """Resident set size of ``pid`` [MB] (None once it has ended)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except (FileNotFoundError, ProcessLookupError, ValueError):
        return None
    return None


def _nodes(parent: int) -> dict[str, int]:
    """Role → pid of the node processes started by ``parent``."""
    out: dict[str, int] = {}
    for task in Path(f"/proc/{parent}/task").iterdir():
        try:
            kids = (task / "children").read_text().split()
        except OSError:
            continue
        for pid in kids:
            try:
                cmd = Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace")
            except OSError:
                continue
            role = next((r for m, r in _ROLES.items() if m in cmd), None)
            if role is not None:
                out[role] = int(pid)
    return out


class _Sampler(threading.Thread):
    """Samples the RSS of the launcher and its nodes every ``period_s`` [s] of wall time."""

    def __init__(self, period_s: float = 1.0) -> None:
        super().__init__(daemon=True, name="lar-soak-sampler")
        self.period_s, self.sim_t = period_s, 0.0
        self.samples: dict[str, list[tuple[float, float, float]]] = {}  # (wall, sim, MB)
        self.stop = threading.Event()

    def run(self) -> None:
        me = os.getpid()
        while not self.stop.wait(self.period_s):
            now, sim = time.perf_counter(), self.sim_t
            for role, pid in {"launcher": me, **_nodes(me)}.items():
                if (mb := rss_mb(pid)) is not None:
                    self.samples.setdefault(role, []).append((now, sim, mb))

    def figures(self) -> dict[str, dict[str, float]]:
        """Per role: ``start_mb``, ``end_mb``, ``peak_mb``, ``growth_mb``,
        ``growth_mb_per_h`` and ``hours`` between the start and end samples, and
        ``final_mb`` (the last sample: the launcher after it read the results)."""
        out: dict[str, dict[str, float]] = {}
        for role, rows in sorted(self.samples.items()):
            warm = [r for r in rows if r[1] >= WARMUP_S] or rows
            t_end = max(r[1] for r in warm)  # the sim time stops when the plant ends
            last = next(r for r in warm if r[1] >= t_end)
            (w0, _, start), (w1, _, end) = warm[0], last
            hours = (w1 - w0) / 3600.0
            growth = end - start
            out[role] = {"start_mb": round(start, 1), "end_mb": round(end, 1),
                         "peak_mb": round(max(r[2] for r in rows), 1),
                         "growth_mb": round(growth, 1),
                         "growth_mb_per_h": round(growth / hours, 1) if hours > 0
                         else math.nan, "hours": round(hours, 4),
                         "final_mb": round(rows[-1][2], 1)}
        return out


def run(minutes: float, *, record: bool = False) -> dict[str, object]:
    """The soak (see the module docstring); Ctrl-C ends it with ``KeyboardInterrupt``
    once the graph is stopped."""
    from lar_msgs.inbox import ClockMode
    from lar_sim_node.bench.graph import _scenario
    from lar_sim_node.bench.keep import failed
    from lar_sim_node.launch import LaunchOptions, run_graph

    name, overrides, label = _scenario()
    sampler = _Sampler()

    def progress(t: float, _duration: float) -> None:
        sampler.sim_t = t

    with tempfile.TemporaryDirectory(prefix="lar-bench-soak-") as tmp:
        sampler.start()
        try:
            out = run_graph(LaunchOptions(
                name, overrides=overrides, controller="pid", duration=minutes * 60.0,
                clock=ClockMode.REALTIME, run_dir=Path(tmp) / "run", progress=progress,
                record=Path(tmp) / "soak_bag" if record else None), reraise_interrupt=True)
        finally:
            sampler.stop.set()
            sampler.join()
        parts = len(list((Path(tmp) / "run" / "plant.parts").glob("part-*.npz")))
        if not out.ok:  # keep the evidence: the temporary folder goes when this ends
            raise failed("bench soak: the run", Path(tmp) / "run", out.message)
    rss = sampler.figures()
    return {"scenario": label, "controller": "pid", "clock": "realtime",
            "minutes": minutes, "rtf": out.summary.get("rtf"),
            "late_steps_fraction": out.summary.get("late_steps_fraction"),
            "plant_parts": parts, "rss": rss,
            "worst_growth_mb_per_h": max((v["growth_mb_per_h"] for v in rss.values()
                                          if v["hours"] > 0), default=math.nan),
            "target": "a 1-hour soak within +50 MB per node"}


def rss_lines(rss: dict[str, dict[str, float]]) -> dict[str, str]:
    """``rss_<role>`` → one line of figures, for the table ``lar bench soak`` prints."""
    return {f"rss_{role}": (f"start {v['start_mb']:.1f} MB, end {v['end_mb']:.1f}, peak "
                            f"{v['peak_mb']:.1f}, growth {v['growth_mb']:+.1f} MB "
                            f"({v['growth_mb_per_h']:+.1f} MB/h)") for role, v in rss.items()}
