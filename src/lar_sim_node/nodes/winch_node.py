"""Winch drive node: every drive of the rig (the PPC), 500 Hz, watchdog on /diagnostics.

Thin shell over :class:`~lar_sim_node.winch.WinchBank`. It publishes the drive samples as
batches on ``/lar/winch/state`` (the drive model, eq. 6.3, does not depend on the load,
so a whole control period is integrated at once).

``lockstep``
    Batch 0 (the freewheel before the controller's first tick) is sent at t = 0; batch
    m ≥ 1 is sent when the command of tick m arrives (commands are taken in order). If
    no command arrives within ``command_timeout_s`` of wall time after the plant reached
    ``t_m`` (the controller died or was never started), the node stops waiting and runs
    on without new commands, so the watchdog trips after 0.5 s of sim time, until a
    command arrives again. With ``expect_controller`` false it freewheels until the
    first command.
``realtime``
    A wall timer (``realtime_batch_s``, 10 ms) steps the bank up to the current sim time
    (the newest ``/clock`` plus the wall time since) and publishes the new samples;
    commands apply from the next tick after they arrive.
"""

from __future__ import annotations

import time
from collections import deque
from typing import Any

import numpy as np

from lar_msgs import convert as cv
from lar_msgs import topics as tp
from lar_msgs.ros.node import apply_realtime_priority
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.devices.winch import WinchBank
from lar_sim_node.ros.node import LarNode
from lar_sim_node.ros.run import run_node
from lar_sim_node.sim.loop import loop_timing

__all__ = ["WinchNode", "main"]


class WinchNode(LarNode):
    """The drive bank process."""

    def __init__(self) -> None:
        super().__init__("winch")
        p = self.declare_parameter
        sc = load_scenario(str(p("scenario", "symmetric").value),
                           [o for o in p("overrides", [""]).value if o])
        self.mode = str(p("clock", "lockstep").value)
        self.expect_controller = bool(p("expect_controller", True).value)
        self.timeout = float(p("command_timeout_s", 2.0).value)
        self.batch_s = float(p("realtime_batch_s", 0.01).value)
        if self.mode == "realtime":
            apply_realtime_priority(self, int(p("realtime_priority", 0).value))
        self.tm = loop_timing(sc)
        self.bank = WinchBank(sc.geometry.n_tethers, sc.winch)
        self.commands: deque[np.ndarray] = deque()
        self.m = 0  # next batch to send (lockstep)
        self.clock_t = -1.0
        self.clock_wall = 0.0
        self.wait_since: float | None = None  # wall time the plant reached t_m
        self.controller_lost = not self.expect_controller
        self.ever_commanded = False
        self._tripped_reported = False
        self.pub(tp.WINCH_STATE)
        self.sub(tp.COMMANDS, self._on_command)
        self.sub(tp.CLOCK, self._on_clock)
        self._timer = self.create_timer(0.05 if self.mode == "lockstep" else self.batch_s,
                                        self._on_timer)

    def on_start(self) -> None:
        self.get_logger().info(f"started ({self.mode})")
        if self.mode == "lockstep":
            self._lockstep()

    # ------------------------------------------------------------ callbacks
    def _on_command(self, msg: Any) -> None:
        c = cv.commands_from_msg(msg)
        self.ever_commanded = True
        if self.mode == "realtime":
            self.bank.set_command(c)
            return
        self.commands.append(c)
        if self.controller_lost:
            self.get_logger().info("commands again: back in lockstep with the controller")
            self.controller_lost = False
            self.commands.clear()  # a stale command would be paired with the wrong tick
            self.commands.append(c)
        self._lockstep()

    def _on_clock(self, msg: Any) -> None:
        self.clock_t = cv.clock_from_msg(msg)
        self.clock_wall = time.perf_counter()
        if self.mode == "lockstep":
            self._lockstep()

    def _on_timer(self) -> None:
        if not self.started:
            return
        if self.mode == "lockstep":
            self._lockstep()
        else:
            self._realtime()

    # ------------------------------------------------------------ lockstep
    def _plant_at(self, m: int) -> bool:
        return self.clock_t >= m / self.tm.control_rate_hz - 1e-9

    def _lockstep(self) -> None:
        while self.started and self._plant_at(self.m):
            if self.m == 0:
                cmd = None
            elif self.commands:
                cmd = self.commands.popleft()
                self.wait_since = None
            elif self.controller_lost:
                cmd = None
            else:
                now = time.perf_counter()
                if self.wait_since is None:
                    self.wait_since = now
                if now - self.wait_since < self.timeout:
                    return
                self.controller_lost = True
                self.wait_since = None
                self.diag(self.bank.t, cv.DiagLevel.ERROR, "controller",
                          f"no command for tick t = {self.bank.t:.3f} s within "
                          f"{self.timeout} s of wall time: running on without commands")
                cmd = None
            self._send_batch(cmd, self.tm.ticks_per_period)
            self.m += 1

    def _send_batch(self, cmd: np.ndarray | None, n: int) -> None:
        t0 = self.bank.t
        was = self.bank.tripped
        u, ud = self.bank.step_many(t0, cmd, n)
        self._pubs[tp.WINCH_STATE].publish(cv.winch_state_to_msg(t0 + self.bank.period, u, ud))
        if self.bank.tripped and not was:
            self.diag(float(self.bank.tripped_at or t0), cv.DiagLevel.WARN, "watchdog",
                      f"no command for {self.bank.params.watchdog_s} s: drives ramp to zero "
                      "speed", (("tripped_at_s", f"{self.bank.tripped_at:.3f}"),))
        elif was and not self.bank.tripped:
            self.diag(t0, cv.DiagLevel.OK, "watchdog", "commands again: watchdog cleared")

    # ------------------------------------------------------------ realtime
    def _realtime(self) -> None:
        if self.clock_t < 0.0:
            return
        t_now = self.clock_t + (time.perf_counter() - self.clock_wall)
        n = int(t_now / self.bank.period + 1e-9) - self.bank.j
        if n > 0:
            self._send_batch(None, n)


def main(args: list[str] | None = None) -> int:
    """Console script ``lar-winch-node``."""
    return run_node(WinchNode, args)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
