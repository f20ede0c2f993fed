"""The winch drives' side of a graph run, without rclpy: which batch to send, and when.

The winch node (:mod:`lar_sim_node.nodes.winch_node`) publishes what
:class:`DriveStepper` computes with the :class:`~lar_sim_node.devices.winch.WinchBank`
(eq. 6.3; the drive model does not depend on the load, so a whole control period is
integrated at once):

``lockstep``
    Batch 0 (the freewheel before the controller's first tick) is due at t = 0; batch
    m ≥ 1 once the plant reached ``t_m`` and the command of tick m is in (commands are
    filed in an :class:`~lar_msgs.inbox.Inbox` under the tick they answer, or in arrival
    order when unstamped). If no command arrives within ``timeout_s`` of wall time after
    the plant reached ``t_m`` (the controller died, stalled or never started), the drives
    report it and run on without commands — the watchdog trips after 0.5 s of sim time —
    paced at real time (``lost_pace``: a controller away for 3 s of wall time misses
    about 3 s of ticks, as on the rig, not what the plant computes in 3 s) until the
    controller answers again: its first command (even one for a tick already
    sent, which is dropped) ends the spell, the drives wait for it again from the tick
    then due (up to ``resume_timeout_s`` for that first tick: the controller skips the
    ticks it missed but still reads its backlog of inputs), and report the spell. With
    ``expect_controller`` false they freewheel until the first command.
``realtime``
    :meth:`DriveStepper.realtime` steps the bank up to the current sim time; a command
    applies from the next tick after it arrives.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from lar_msgs.inbox import Inbox
from lar_sim_node.devices.winch import WinchBank
from lar_sim_node.model.scenario import Scenario
from lar_sim_node.sim.loop import loop_timing
from lar_sim_node.sim.summary import Event, EventLevel

__all__ = ["DriveBatch", "DriveStepper"]


@dataclass(frozen=True)
class DriveBatch:
    """Drive samples to publish, and what happened while computing them.

    Attributes
    ----------
    t0 : float  Time of the first sample [s].
    payout : numpy.ndarray, shape (k, n)  Payout ``u`` [m].
    payout_rate : numpy.ndarray, shape (k, n)  Payout rate ``u̇`` [m/s].
    events : tuple[Event, ...]  Watchdog tripped / cleared, controller lost.
    """

    t0: float
    payout: np.ndarray
    payout_rate: np.ndarray
    events: tuple[Event, ...] = ()


class DriveStepper:
    """The drive bank of a graph run.

    Parameters
    ----------
    scenario : Scenario
    expect_controller : bool  Wait for commands (False: freewheel until the first).
    timeout_s : float  Lockstep: wall time a batch waits for its command [s].
    resume_timeout_s : float  Lockstep: the same for the first tick after a lost spell
        ended [s] (the controller is back but works through the inputs it missed).
    lost_pace : float  Lockstep, controller lost: sim seconds per wall second the drives
        let the plant run (1: real time; 0: as fast as it goes).
    """

    def __init__(self, scenario: Scenario, *, expect_controller: bool = True,
                 timeout_s: float = 2.0, resume_timeout_s: float = 10.0,
                 lost_pace: float = 1.0) -> None:
        self.tm = loop_timing(scenario)
        self.bank = WinchBank(scenario.geometry.n_tethers, scenario.winch)
        self.timeout = float(timeout_s)
        self.resume_timeout = max(float(resume_timeout_s), self.timeout)
        self.resuming = False  # a spell ended; the controller has not answered a tick yet
        self.inbox = Inbox(lambda m: {} if m == 0 else {"command": m})
        self.clock_t = -1.0  # newest plant time [s] (-1: none yet)
        self.clock_wall = 0.0  # wall time it arrived [s]
        self.wait_since: float | None = None  # wall time the plant reached t_m
        self.controller_lost = not expect_controller
        self.stale = 0  # stamped commands dropped: their tick was already sent
        self.lost_since: float | None = None  # sim time the drives last lost the controller
        self.lost_tick = 0  # the tick they lost it at
        self.lost_wall = 0.0  # the wall time they lost it at [s]
        self.lost_pace = float(lost_pace)
        self.stalls = 0  # lost-controller spells that ended with the controller back
        self._events: list[Event] = []  # to report with the next batch

    def on_clock(self, t: float, wall: float | None = None) -> None:
        """The plant reached ``t`` [s] (at wall time ``wall``, default now)."""
        self.clock_t, self.clock_wall = t, time.perf_counter() if wall is None else wall

    def on_command(self, command: np.ndarray, tick: int | None = None) -> bool:
        """File a command; True if it ends a lost-controller spell.

        ``tick`` (lockstep): the control tick it answers — filed under it; a command for
        a tick already sent is stale and dropped (:attr:`stale`). Unstamped (None):
        filed for the next tick in arrival order. Any command after a spell ends it: the
        drives wait for the controller again from the tick now due (stale unstamped
        commands held are dropped: they would be paired with the wrong tick).
        """
        back = self.controller_lost
        if back:
            self.controller_lost = False
            self.inbox.clear("command")
            if self.lost_since is not None:  # not the freewheel before a first command
                self._events.append(self._back_event())
                self.resuming = True
        if tick is None:
            self.inbox.append("command", command)
        elif tick < self.inbox.window:
            self.stale += 1
        else:
            self.inbox.put("command", int(tick), command)
        return back

    def _back_event(self) -> Event:
        lost = float(self.lost_since or 0.0)
        self.lost_since, self.stalls = None, self.stalls + 1
        n = self.inbox.window - self.lost_tick
        return Event(self.bank.t, EventLevel.WARN, "controller",
                     f"commands again after a stall: the drives ran {n} ticks without "
                     f"commands (t = {lost:.3f} … {self.bank.t:.3f} s) and wait for the "
                     f"controller again from tick {self.inbox.window}; the run is not "
                     "deterministic any more",
                     (("lost_at_s", f"{lost:.3f}"), ("back_at_s", f"{self.bank.t:.3f}"),
                      ("ticks_without_commands", str(n)),
                      ("resume_tick", str(self.inbox.window))))

    def _plant_at(self, m: int) -> bool:
        return self.clock_t >= m / self.tm.control_rate_hz - 1e-9

    def lockstep(self, now: float | None = None) -> Iterator[DriveBatch]:
        """Every batch now due (``now``: wall time [s], default the current one)."""
        box, rate = self.inbox, self.tm.control_rate_hz
        while self._plant_at(m := box.window):
            events, self._events = self._events, []
            if box.ready():
                cmd = box.take().get("command")
                self.wait_since, self.resuming = None, False
            elif self.controller_lost:
                now = time.perf_counter() if now is None else now
                if self.lost_since is not None and self.lost_pace > 0.0 and \
                        m - self.lost_tick > (now - self.lost_wall) * self.lost_pace * rate:
                    self._events = events  # paced: not yet on the wall clock
                    return
                cmd = None
                box.skip_to(m + 1)
            else:
                now = time.perf_counter() if now is None else now
                if self.wait_since is None:
                    self.wait_since = now
                if now - self.wait_since < (self.resume_timeout if self.resuming
                                            else self.timeout):
                    self._events = events
                    return
                self.controller_lost, self.wait_since, self.resuming = True, None, False
                self.lost_since, self.lost_tick, self.lost_wall = self.bank.t, m, now
                events.append(Event(self.bank.t, EventLevel.WARN, "controller",
                                    f"no command for tick t = {self.bank.t:.3f} s within "
                                    f"{self.timeout} s of wall time: running on without "
                                    "commands until the controller answers again",
                                    (("tick", str(m)),)))
                cmd = None
                box.skip_to(m + 1)
            yield self.step(cmd, self.tm.ticks_per_period, events)

    def realtime(self, now: float | None = None) -> DriveBatch | None:
        """The samples from the last batch up to the current sim time (None: none due)."""
        if self.clock_t < 0.0:
            return None
        wall = time.perf_counter() if now is None else now
        n = int((self.clock_t + wall - self.clock_wall) / self.bank.period + 1e-9) - self.bank.j
        return self.step(None, n) if n > 0 else None

    def step(self, cmd: np.ndarray | None, n: int,
             events: list[Event] | None = None) -> DriveBatch:
        """Step the bank ``n`` drive ticks under ``cmd`` (None: the last command)."""
        events = events if events is not None else []
        t0, was = self.bank.t, self.bank.tripped
        u, ud = self.bank.step_many(t0, cmd, n)
        if self.bank.tripped and not was:
            t = float(self.bank.tripped_at or t0)
            events.append(Event(t, EventLevel.WARN, "watchdog",
                                f"no command for {self.bank.params.watchdog_s} s: drives ramp "
                                "to zero speed", (("tripped_at_s", f"{t:.3f}"),)))
        elif was and not self.bank.tripped:
            events.append(Event(t0, EventLevel.OK, "watchdog", "commands again: watchdog cleared"))
        return DriveBatch(t0 + self.bank.period, u, ud, tuple(events))
