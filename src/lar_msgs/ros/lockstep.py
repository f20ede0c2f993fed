"""Two helpers for a controller node of your own (docs/controller_contract.md).

:func:`announce_ready` is the readiness handshake: once each of your publishers sees the
subscribers the topic table expects (from the ``graph_roles`` parameter) and each of
your subscriptions sees its publisher, publish ``"controller@<graph id>"`` on
``/lar/graph/ready`` (latched; the graph id is the ``graph_id`` parameter of
``params.yaml``); ``lar run`` starts the graph when every role has announced. It also
subscribes (raw, ignored) to the topics of your role that you do not use, since the
other nodes wait to see a subscriber of your role on each.

:class:`LockstepTicks` is the lockstep tick rule: control tick ``m`` (``t_m = m /
rate_hz``, m ≥ 1) is announced by ``/lar/load_cells`` stamped ``t_m``; it is due once the
inputs you asked for, stamped for it, have arrived (GPS fixes measured ``t_m −
gps_lag_s``, load cells and leash force at ``t_m``, the drive sample at ``t_m``). Ticks
before the first fix (``t_m − gps_lag_s < 1/rate_hz``) are *holding* ticks: their value
is None, answer them with zeros. Answer every due tick with exactly one command, in
order; :meth:`LockstepTicks.command` stamps it with its tick, so that the drives pair it
by tick (an unstamped command is paired by order: the k-th with tick k, which holds as
long as nothing stalls). Arrival order between topics is not
guaranteed (they come from different processes), which is why the pairing is by stamp.
The same rule as :class:`lar_controller.manager.TickInputs`, without the controller
package. :meth:`LockstepTicks.put` checks each message first (:mod:`lar_msgs.validate`:
finite values, ``n_winches`` values per tether, sane stamps) and drops a malformed one
(returns False, counted in ``ticks.door.counter``), so your law never sees a NaN fix.

Examples
--------
In a node (``node`` an ``rclpy.node.Node``; see ``examples/my_controller.py``)::

    ticks = LockstepTicks(rate_hz=10.0, inputs=("/lar/gps/platform",))
    def on_message(topic, msg):
        ticks.put(topic, msg)
        for t, got in ticks.due():
            u = zeros if got is None else law(got["/lar/gps/platform"])
            pub.publish(ticks.command(t, u))
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Sequence
from typing import Any

import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.subscription import Subscription

from lar_msgs import convert as cv
from lar_msgs import handshake as hs
from lar_msgs import topics as tp
from lar_msgs.inbox import Inbox, stamp_key
from lar_msgs.ros.qos import to_rclpy
from lar_msgs.validate import Door, Expect

__all__ = ["LockstepTicks", "announce_ready"]

_FIXES = (tp.GPS_PLATFORM, tp.GPS_AEROSTAT)
_INPUTS = (*_FIXES, tp.LOAD_CELLS, tp.LEASH_FORCE, tp.WINCH_STATE)


class LockstepTicks:
    """Pairs the inputs of each control tick by stamp (see the module docstring).

    Parameters
    ----------
    rate_hz : float  Control rate [Hz] (parameter ``rate_hz``).
    inputs : sequence of str  Topics a tick needs besides ``/lar/load_cells``: any of
        ``/lar/gps/platform``, ``/lar/gps/aerostat``, ``/lar/leash_force``,
        ``/lar/winch/state``.
    fix_lag_s : float  Age of the fix a tick uses [s] (parameter ``gps_lag_s``).
    drive_rate_hz : float  Drive sample rate [Hz] (parameter ``drive_rate_hz``).
    n_winches : int, optional  Tethers of the rig (``len(winch_positions) // 3``): load
        cells and drive samples of another width are dropped (None: any width).

    Values handed out per topic: a fix or the leash force as a ``(3,)`` array [m] / [N];
    the load cells as ``(tether_tensions (n,), leash_tension)`` [N]; the drive sample as
    ``(payout (n,), payout_rate (n,))`` [m, m/s].
    """

    def __init__(self, rate_hz: float, inputs: Sequence[str] = (tp.GPS_PLATFORM,), *,
                 fix_lag_s: float = 0.0, drive_rate_hz: float = 500.0,
                 n_winches: int | None = None) -> None:
        unknown = [t for t in inputs if t not in _INPUTS]
        if unknown:
            raise ValueError(f"LockstepTicks: not a tick input: {unknown}; known: {_INPUTS}")
        self.rate, self.lag, self.drive_rate = float(rate_hz), float(fix_lag_s), drive_rate_hz
        self.inputs = tuple(t for t in inputs if t != tp.LOAD_CELLS)
        self.inbox = Inbox(self._expect, first=1)
        #: the checks of :meth:`put`; ``door.counter`` counts what was dropped, per topic
        self.door = Door(Expect(n_winches=n_winches), now=self._now)

    def _now(self) -> float:
        """The newest load-cell stamp (the plant's time as this node saw it) [s]; before
        the first one any stamp passes (a node started late joins a running graph)."""
        newest = self.inbox.newest(tp.LOAD_CELLS)
        return math.inf if newest is None else newest * 1e-9

    def holding(self, m: int) -> bool:
        """True for a tick before the first fix (answer it with zeros)."""
        return m / self.rate - self.lag < 1.0 / self.rate - 1e-9

    def _expect(self, m: int) -> dict[str, int]:
        t = m / self.rate
        want = {tp.LOAD_CELLS: stamp_key(t)}
        if not self.holding(m):
            for topic in self.inputs:
                want[topic] = (stamp_key(t - self.lag) if topic in _FIXES else
                               round(t * self.drive_rate) if topic == tp.WINCH_STATE
                               else stamp_key(t))
        return want

    def put(self, topic: str, msg: Any) -> bool:
        """File a message of ``topic`` under its stamp; False (and counted) if it was
        malformed and dropped."""
        if topic not in _INPUTS:
            raise ValueError(f"LockstepTicks: not a tick input: {topic!r}")
        if not self.door.admit(topic, msg):
            return False
        if topic == tp.WINCH_STATE:
            b = cv.winch_state_from_msg(msg)
            self.inbox.extend(topic, round(b.t0 * self.drive_rate),
                              zip(b.payout, b.payout_rate, strict=True))
            return True
        if topic in _FIXES:
            t, value = cv.point_from_msg(msg)
        elif topic == tp.LEASH_FORCE:
            t, value = cv.vector3_from_msg(msg)
        elif topic == tp.LOAD_CELLS:
            t, tensions, leash = cv.load_cells_from_msg(msg)
            value = (tensions, leash)
        else:  # pragma: no cover - excluded above
            raise ValueError(f"LockstepTicks: not a tick input: {topic!r}")
        self.inbox.put(topic, stamp_key(t), value)
        return True

    def due(self) -> Iterator[tuple[float, dict[str, Any] | None]]:
        """Ticks now complete, in order: ``(t_m [s], {topic: value})``, None when holding.

        A node that starts (or restarts, or stalled while the drives ran on) after the
        plant ran on joins at the newest load-cell stamp (ticks before it are skipped,
        even complete ones: the drives sent them already); from then on the run is not
        deterministic any more.
        """
        box = self.inbox
        while True:
            m = box.window
            newest = box.newest(tp.LOAD_CELLS)
            if newest is not None and newest > stamp_key(m / self.rate):
                box.skip_to(round(newest * 1e-9 * self.rate))  # the plant is past tick m
                continue
            if box.ready():
                got = box.take()
                yield m / self.rate, (None if self.holding(m) else got)
                continue
            return

    def command(self, t: float, u: Sequence[float] | np.ndarray) -> Any:
        """The ``Float64MultiArray`` answering the tick at ``t`` [s] with commands ``u``
        [m/s], stamped with its tick index (the drives pair it by tick, and drop it when
        that tick is past; :func:`lar_msgs.convert.commands_to_msg`)."""
        return cv.commands_to_msg(np.asarray(u, dtype=float), round(t * self.rate))


def announce_ready(node: Node, publishers: Iterable[Publisher],
                   subscriptions: Iterable[Subscription], role: str = "controller",
                   period_s: float = 0.05) -> list[Subscription]:
    """Take ``role``'s place in the handshake; publish it on ``/lar/graph/ready`` once
    every endpoint sees its peers.

    Our nodes announce only when each of their publishers sees every subscriber role of
    the topic table present in ``graph_roles`` — both ends of a link must have matched,
    or the first messages are lost. So ``role`` must subscribe to every topic the table
    lists it under (:func:`lar_msgs.topics.subscribed_by`); the ones not among
    ``subscriptions`` are created here (raw, ignored: nothing is deserialised) and
    returned. ``graph_roles`` and ``graph_id`` are the node's parameters (declared here if
    they have not been; ``lar run`` passes them in ``params.yaml``): the announcement is
    ``"<role>@<graph_id>"``, so that the launcher of this graph, and no other on the
    domain, counts it. Checked every ``period_s`` of wall time: each publisher must see
    its topic's subscriber roles, each subscription its publisher, counted by node name
    (``lar_<role>``, :func:`lar_msgs.handshake.peers_matched`: endpoints of other nodes
    do not count); the announcement is made once and logged.
    """
    if not node.has_parameter("graph_roles"):
        node.declare_parameter("graph_roles", ["plant", "gps", "winch", role])
    if not node.has_parameter("graph_id"):
        node.declare_parameter("graph_id", "")
    graph_id = str(node.get_parameter("graph_id").value or "")
    roles = set(node.get_parameter("graph_roles").value) - {role}
    subs = list(subscriptions)
    mine = {s.topic_name for s in subs}
    extra = [node.create_subscription(cv.msg_class(t.msg_type), t.name, lambda _m: None,
                                      to_rclpy(t.qos), raw=True)
             for t in tp.subscribed_by(role)
             if t.name not in mine and t.name != tp.GRAPH_START and t.publisher in roles]
    subs += extra
    def peers(topic: str, side: str) -> list[str]:
        row = tp.TOPIC_BY_NAME.get(topic)
        if row is None:
            return []
        return [r for r in (row.subscribers if side == "sub" else (row.publisher,))
                if r in roles]

    pubs = [(p, peers(p.topic_name, "sub")) for p in publishers]
    subs_want = [(s, peers(s.topic_name, "pub")) for s in subs]
    row = tp.TOPIC_BY_NAME[tp.GRAPH_READY]
    ready_pub = node.create_publisher(cv.msg_class(row.msg_type), tp.GRAPH_READY,
                                      to_rclpy(row.qos))

    def matched() -> bool:
        for p, want in pubs:
            if p.get_subscription_count() < max(1, len(want)) or not hs.peers_matched(
                    (i.node_name for i in node.get_subscriptions_info_by_topic(p.topic_name)),
                    want):
                return False
        for s, want in subs_want:
            if s.get_publisher_count() < 1 or not hs.peers_matched(
                    (i.node_name for i in node.get_publishers_info_by_topic(s.topic_name)),
                    want):
                return False
        return True

    def check() -> None:
        if matched():
            timer.cancel()
            ready_pub.publish(cv.string_to_msg(hs.ready_text(role, graph_id)))
            node.get_logger().info(f"ready: announced {role!r} on {tp.GRAPH_READY}")

    # wall time: with use_sim_time (params.yaml) the node's clock is /clock, which does
    # not move before the start the handshake leads to
    timer = node.create_timer(period_s, check, clock=Clock(clock_type=ClockType.STEADY_TIME))
    return extra
