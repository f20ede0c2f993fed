"""What a realtime graph process does to keep its deadlines: scheduling, CPU, waiting.

Used by the realtime plant and drive nodes (``lar run --clock realtime``); no rclpy.

* :func:`setup_realtime` asks the OS for ``SCHED_FIFO`` (as the ROS 2 real-time demos
  do) for every thread of the process and pins the calling (step-loop) thread to one
  CPU. Both are best effort: on a machine that does not
  permit them (no ``CAP_SYS_NICE``, no ``rtprio`` limit, a container) the process keeps
  the default scheduler and :attr:`RealtimeSetup.notice` is the one line saying so.
* :func:`wait_until` waits for a wall-clock deadline without oversleeping: it sleeps
  (handling messages) until :data:`SPIN_MARGIN_S` before the deadline, then spins. A
  sleep's wake-up comes late by the timer slack plus the scheduler's latency (50 µs–
  several ms on a loaded machine), a spin does not.

The garbage collector is handled by the loop itself
(:meth:`lar_sim_node.sim.plant_stepper.PlantStepper.run_realtime`: frozen, disabled in
the loop, young collections in the slack before a window).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field

__all__ = ["DEFAULT_PRIORITY", "SPIN_MARGIN_S", "RealtimeSetup", "setup_realtime", "wait_until"]

DEFAULT_PRIORITY = 20
"""``SCHED_FIFO`` priority asked for by default (1–99; the ROS 2 demos use 98 for a
single control thread, 20 leaves room above for the kernel's own threads)."""

SPIN_MARGIN_S = 0.0005
"""Time before a deadline [s] from which :func:`wait_until` spins instead of sleeping."""


@dataclass(frozen=True)
class RealtimeSetup:
    """What is in effect for this process.

    Attributes
    ----------
    scheduler : str  ``"SCHED_FIFO"`` or ``"default"`` (``SCHED_OTHER``).
    priority : int  ``SCHED_FIFO`` priority (0 under the default scheduler).
    cpus : tuple[int, ...]  CPUs the process may run on.
    notices : tuple[str, ...]  Why something asked for is not in effect.
    """

    scheduler: str
    priority: int
    cpus: tuple[int, ...]
    notices: tuple[str, ...] = field(default=())

    @property
    def notice(self) -> str | None:
        """One line naming what could not be applied (None: all of it is in effect)."""
        return "; ".join(self.notices) or None

    def line(self) -> str:
        """The log line: what is in effect, and the notice if something is not."""
        what = f"realtime: {self.scheduler}" + (f" {self.priority}" if self.priority else "")
        return f"{what} on CPUs {list(self.cpus)}" + (f" ({self.notice})" if self.notice else "")

    def as_dict(self) -> dict[str, object]:
        """The record written into ``plant_timing.json`` and the run summary."""
        return {"scheduler": self.scheduler, "priority": self.priority,
                "cpus": list(self.cpus), "gc": "frozen, disabled in the step loop",
                "wait": f"sleep, then spin the last {SPIN_MARGIN_S * 1e3:g} ms",
                "notice": self.notice}


def _cpus() -> tuple[int, ...]:
    try:
        return tuple(sorted(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # not Linux
        return tuple(range(os.cpu_count() or 1))


def _other_threads_fifo(priority: int) -> None:
    """The process' other threads (the middleware's, started with the node) under
    ``SCHED_FIFO`` too: the step loop takes locks they hold (a publish takes its
    writer's), and a holder of default priority waiting for a CPU on a loaded machine
    would stall the loop for milliseconds (priority inversion). Best effort, Linux only."""
    try:
        tids = [int(t) for t in os.listdir("/proc/self/task")]
    except OSError:
        return
    for tid in tids:
        try:
            os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(priority))
        except OSError:  # the thread ended meanwhile
            continue


def setup_realtime(priority: int, cpu: int | None = None) -> RealtimeSetup:
    """Put this process under ``SCHED_FIFO`` at ``priority`` and on CPU ``cpu``.

    Parameters
    ----------
    priority : int  ``SCHED_FIFO`` priority 1–99; 0 leaves the default scheduler.
    cpu : int | None  Pin to this CPU (an index into the allowed CPUs, negative from the
        end; None: leave the affinity alone). Only under ``SCHED_FIFO`` (a pinned process
        of default priority could not move to an idle CPU) and with more than one CPU.
    """
    notices: list[str] = []
    scheduler, prio = "default", 0
    if priority > 0:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(int(priority)))
            scheduler, prio = "SCHED_FIFO", int(priority)
        except (PermissionError, OSError, AttributeError) as exc:
            notices.append(f"SCHED_FIFO {priority} not permitted ({exc}): default scheduler")
        else:
            _other_threads_fifo(prio)
    allowed = _cpus()
    if cpu is not None and len(allowed) > 1 and prio:  # pinned only where it cannot starve
        want = allowed[cpu % len(allowed)]
        try:
            os.sched_setaffinity(0, {want})
        except (PermissionError, OSError, AttributeError) as exc:
            notices.append(f"CPU affinity {want} not applied ({exc})")
    return RealtimeSetup(scheduler, prio, _cpus(), tuple(notices))


def wait_until(t_wall: float, sleep: Callable[[float], None],
               margin: float = SPIN_MARGIN_S) -> None:
    """Return at wall time ``t_wall`` [s] (``time.perf_counter``), not later than needed.

    ``sleep(seconds)`` may return early (a message was handled) and is called again;
    it is not called within ``margin`` [s] of the deadline, where this spins.
    """
    while (left := t_wall - time.perf_counter()) > margin:
        sleep(left - margin)
    while time.perf_counter() < t_wall:
        pass
