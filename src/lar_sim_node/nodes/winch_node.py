"""Winch drive node: every drive of the rig (the PPC), 500 Hz, watchdog on /diagnostics.

Thin shell over :class:`~lar_sim_node.sim.drive_stepper.DriveStepper`: publishes the
drive samples as batches on ``/lar/winch/state``. ``clock`` = ``lockstep``: batch m once
the plant reached t_m and the command of tick m arrived (after ``command_timeout_s`` of
wall time without it, the drives run on without commands; ``expect_controller`` false:
freewheel until the first command). ``realtime``: a wall timer (``realtime_batch_s``,
10 ms) steps the bank up to the current sim time; commands apply from the next tick;
``SCHED_FIFO`` ``realtime_priority`` (default 20, 0 = off) where permitted.

Command authority (:mod:`lar_sim_node.sim.authority`): only the registered controller is
obeyed; other publishers' commands are dropped and reported (``winch: authority``).
"""

from __future__ import annotations

import time
from typing import Any

from lar_msgs import convert as cv
from lar_msgs import handshake as hs
from lar_msgs import topics as tp
from lar_msgs.inbox import ClockMode
from lar_msgs.ros.node import LarNode, run_node
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.sim.authority import AUTHORITY_CHECK, CommandAuthority, Endpoint, Verdict
from lar_sim_node.sim.drive_stepper import DriveBatch, DriveStepper
from lar_sim_node.sim.realtime import DEFAULT_PRIORITY, setup_realtime

__all__ = ["WinchNode", "main"]


class WinchNode(LarNode):
    """The drive bank process."""

    message_info = True  # the commands' publisher identity (command authority)

    def __init__(self) -> None:
        super().__init__("winch")
        p = self.declare_parameter
        sc = load_scenario(str(p("scenario", "symmetric").value),
                           [o for o in p("overrides", [""]).value if o])
        self.clock = self.declare_clock()
        self.core = DriveStepper(sc, expect_controller=bool(p("expect_controller", True).value),
                                 timeout_s=float(p("command_timeout_s", 2.0).value),
                                 resume_timeout_s=float(p("command_resume_timeout_s", 10.0).value))
        batch_s = float(p("realtime_batch_s", 0.01).value)
        if self.clock is ClockMode.REALTIME:  # SCHED_FIFO where permitted, not pinned
            rt = setup_realtime(int(p("realtime_priority", DEFAULT_PRIORITY).value))
            (self.get_logger().warning if rt.notice else self.get_logger().info)(rt.line())
        self.pub(tp.WINCH_STATE)
        self.pub(tp.JOINT_STATES)
        self.drive_rate = float(sc.winch.rate_hz)
        self.js_rate = float(tp.TOPIC_BY_NAME[tp.JOINT_STATES].rate_hz or 100.0)
        self.door.expect.n_winches = sc.geometry.n_tethers  # commands: one per drive
        self.authority = CommandAuthority()
        self.sub_info(tp.COMMANDS, self._on_command)
        self.sub(tp.CLOCK, self._on_clock)
        self.wall_timer(0.05 if self.clock is ClockMode.LOCKSTEP else batch_s, self._on_timer)

    def on_start(self) -> None:
        self.get_logger().info(f"started ({self.clock.value})")
        self._step()

    def _on_ready(self, msg: Any) -> None:
        super()._on_ready(msg)
        role, gid = hs.parse_ready(cv.string_from_msg(msg))
        if role == "controller" and hs.accepts(self.graph_id, gid):  # (re)took its role
            self.authority.announce()

    def _on_command(self, msg: Any, info: Any) -> None:
        gid = (info or {}).get("publisher_gid") or {}
        verdict = self.authority.decide(bytes(gid["data"]) if "data" in gid else None,
                                        self._command_publishers)
        if not verdict.accepted:
            self._foreign(verdict)
            return
        if verdict.registered:
            self.get_logger().info(f"obeying {verdict.node} (the registered controller)")
        c = cv.commands_from_msg(msg)
        if self.clock is ClockMode.REALTIME:
            self.core.bank.set_command(c)
        elif self.core.on_command(c, cv.command_tick(msg)):
            self.get_logger().info("commands again: back in lockstep with the controller")
        self._step()

    def _command_publishers(self) -> list[Endpoint]:
        """The commands topic's publishers in the graph (waits up to 0.2 s for one whose
        first message came before its discovery, or its node's name, reached the graph)."""
        for _ in range(20):
            eps = [Endpoint("?" if "_UNKNOWN_" in i.node_name else
                            f"{i.node_namespace.rstrip('/')}/{i.node_name}", bytes(i.endpoint_gid))
                   for i in self.get_publishers_info_by_topic(tp.COMMANDS)]
            if len(eps) >= self._subs[tp.COMMANDS].get_publisher_count() and \
                    all(e.node != "?" for e in eps):
                return eps
            time.sleep(0.01)
        return eps

    def _foreign(self, v: Verdict) -> None:
        """Report a dropped command's publisher once (lockstep, another node: error)."""
        if v.first:
            fatal = v.fatal and self.clock is ClockMode.LOCKSTEP
            self.diag(self.core.bank.t, cv.DiagLevel.ERROR if fatal else cv.DiagLevel.WARN,
                      AUTHORITY_CHECK, self.authority.message(v),
                      [("publisher", v.node), ("dropped", str(self.authority.dropped))])

    def _on_clock(self, msg: Any) -> None:
        self.core.on_clock(cv.clock_from_msg(msg))
        self._step()

    def _on_timer(self) -> None:
        if self.started and self.clock is ClockMode.REALTIME:
            if (batch := self.core.realtime()) is not None:
                self._send(batch)
        else:
            self._step()

    def _step(self) -> None:
        """Lockstep: publish every batch now due."""
        if self.started and self.clock is ClockMode.LOCKSTEP:
            for batch in self.core.lockstep():
                self._send(batch)

    def _send(self, batch: DriveBatch) -> None:
        for e in batch.events:  # the controller lost, before its batch
            if e.name == "controller":
                self.diag(e.t, cv.DiagLevel(int(e.level)), e.name, e.message, e.values)
        self._pubs[tp.WINCH_STATE].publish(cv.winch_state_to_msg(batch.t0, batch.payout,
                                                                 batch.payout_rate))
        self._joint_states(batch)
        for e in batch.events:
            if e.name != "controller":
                self.diag(e.t, cv.DiagLevel(int(e.level)), e.name, e.message, e.values)

    def _joint_states(self, batch: DriveBatch) -> None:
        """Single-instant ``JointState`` at 100 Hz of sim time, when anyone listens."""
        if (pub := self._pubs[tp.JOINT_STATES]).get_subscription_count():
            for msg in cv.joint_states_of_batch(batch.t0, batch.payout, batch.payout_rate,
                                                self.drive_rate, self.js_rate):
                pub.publish(msg)


def main(args: list[str] | None = None) -> int:
    """Console script ``lar-winch-node``."""
    return run_node(WinchNode, args)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
