"""The launcher's own rclpy node: readiness handshake, start signal, diagnostics, clock.

Every node publishes its role on ``/lar/graph/ready`` once its endpoints have matched
(:mod:`lar_msgs.ros.node`); :class:`LauncherNode` collects the roles, publishes
``/lar/graph/start`` and, during the run, records ``/diagnostics`` as
:class:`~lar_sim_node.sim.summary.Event` records and follows ``/clock``. It runs in a
context of its own (Ctrl-C stays with the launcher). Its inputs pass the same checks as
the nodes' (:mod:`lar_msgs.validate`); what the nodes report as dropped input
(``"<role>: input"``, heartbeat counts) becomes :attr:`LauncherNode.dropped`.

Isolation: the launcher counts only announcements of its own graph id and its go carries
that id (:mod:`lar_msgs.handshake`); other graphs' announcements are kept apart in
:attr:`LauncherNode.foreign` (for the error messages). Before any node starts,
:meth:`LauncherNode.foreign_nodes` probes the domain for ROS nodes that are not ours.

Over several hosts (:mod:`lar_sim_node.launch.hosts`) every host's launcher publishes its
host record on ``/lar/graph/ready`` (:meth:`LauncherNode.announce`) and collects the
others' of its graph id in :attr:`LauncherNode.hosts`; a follower's launcher notes the
lead's go (:attr:`LauncherNode.go`). The launchers of the graph's other hosts and the
nodes of roles started there are not foreign (:attr:`LauncherNode.allowed`).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from lar_msgs import handshake as hs
from lar_msgs.topics import HEARTBEAT_CHECK, INPUT_CHECK
from lar_msgs.validate import Door
from lar_sim_node.launch.hosts import HOST_NODE_PREFIX, HostRecord, host_text, parse_host
from lar_sim_node.sim.summary import Event, EventLevel

__all__ = ["LauncherNode"]

log = logging.getLogger(__name__)


class LauncherNode:
    """The launcher on the graph's domain.

    Parameters
    ----------
    env : mapping  The graph's environment (its ``ROS_DOMAIN_ID``).
    on_clock : callable, optional  ``on_clock(t)`` on every ``/clock`` [s].
    graph_id : str  This graph's id (:func:`lar_msgs.handshake.new_graph_id`).
    name : str  The node name (a follower host's launcher has its own,
        :func:`lar_sim_node.launch.hosts.host_node_name`).
    """

    def __init__(self, env: Mapping[str, str],
                 on_clock: Callable[[float], None] | None = None,
                 graph_id: str = "", name: str = "lar_launcher") -> None:
        import rclpy
        from rclpy.node import Node
        from rclpy.signals import SignalHandlerOptions

        from lar_msgs import convert as cv
        from lar_msgs import topics as tp
        from lar_msgs.ros.node import make_executor
        from lar_msgs.ros.qos import to_rclpy

        self.cv = cv
        self._on_clock_cb = on_clock
        self.ctx = rclpy.Context()
        rclpy.init(args=["lar_launcher"], context=self.ctx,
                   domain_id=int(env["ROS_DOMAIN_ID"]) if "ROS_DOMAIN_ID" in env else None,
                   signal_handler_options=SignalHandlerOptions.NO)  # Ctrl-C is ours
        self.node = Node(name, context=self.ctx, start_parameter_services=False)
        self.executor = make_executor(context=self.ctx)
        self.executor.add_node(self.node)
        self.graph_id = graph_id
        self.ready: set[str] = set()
        #: announcements of other graph ids seen: ``"<role>@<graph id>"``
        self.foreign: set[str] = set()
        self.diagnostics: list[Event] = []
        self.heartbeats: dict[str, tuple[float, str]] = {}  # role → (monotonic s, state)
        #: malformed messages dropped, per role and topic (the nodes' reports; the
        #: launcher's own inputs under ``"launcher"``)
        self.dropped: dict[str, dict[str, int]] = {}
        self._input_events: set[tuple[str, str]] = set()  # (role, topic) in diagnostics
        self.sim_t = 0.0
        #: monotonic time [s] at which /clock last advanced (None before the first one)
        self.clock_moved: float | None = None
        self.door = Door(now=lambda: self.sim_t, on_drop=self._on_drop)
        #: host records of this graph id, by host label (newest of each)
        self.hosts: dict[str, HostRecord] = {}
        #: node names that are this graph's though started elsewhere (other hosts)
        self.allowed: set[str] = set()
        self.go = False  # the go of this graph id was seen (a follower's wait)
        self.split = False  # one graph over several hosts: hosts judged by their records
        self.host = ""  # this host's label, once announced
        self.clash: HostRecord | None = None  # a record of another host with our label

        def sub(name: str, cb: Callable[[Any], None]) -> None:
            row = tp.TOPIC_BY_NAME[name]
            self.node.create_subscription(cv.msg_class(row.msg_type), name,
                                          self.door.wrap(name, cb), to_rclpy(row.qos))

        sub(tp.GRAPH_READY, self._on_ready)
        sub(tp.DIAGNOSTICS, self._on_diag)
        sub(tp.CLOCK, self._on_clock)
        self._sub = sub
        start = tp.TOPIC_BY_NAME[tp.GRAPH_START]
        self.start_pub = self.node.create_publisher(cv.msg_class(start.msg_type),
                                                    tp.GRAPH_START, to_rclpy(start.qos))
        ready = tp.TOPIC_BY_NAME[tp.GRAPH_READY]
        self.ready_pub = self.node.create_publisher(cv.msg_class(ready.msg_type),
                                                    tp.GRAPH_READY, to_rclpy(ready.qos))

    def _on_ready(self, msg: Any) -> None:
        text = self.cv.string_from_msg(msg)
        rec = parse_host(text)
        if rec is not None:
            mine = self.hosts.get(rec.host) if rec.host == self.host else None
            if mine is not None and rec.graph_id == self.graph_id and not rec.same_host(mine):
                self.clash = rec  # another host of our name (split.py refuses it)
            elif rec.graph_id == self.graph_id:
                self.hosts[rec.host] = rec
                self.allowed.add(rec.node)
            else:
                self.foreign.add(text.partition("#")[0])
            return
        role, gid = hs.parse_ready(text)
        if gid == self.graph_id:
            self.ready.add(role)
        else:
            self.foreign.add(text)

    def follow_start(self) -> None:
        """Note the go of this graph id (:attr:`go`): a follower host's wait."""
        from lar_msgs import topics as tp

        self._sub(tp.GRAPH_START, self._on_start)

    def _on_start(self, msg: Any) -> None:
        if self.cv.string_from_msg(msg) == self.graph_id:
            self.go = True

    def announce(self, rec: HostRecord) -> None:
        """Publish this host's record (latched; a newer one, e.g. ``done``, supersedes)."""
        self.host = rec.host
        self.hosts[rec.host] = rec
        self.ready_pub.publish(self.cv.string_to_msg(host_text(rec)))

    def _on_drop(self, topic: str) -> None:
        """One of the launcher's own inputs was malformed: counted; the first per topic
        is also an event (logged once)."""
        mine = self.dropped.setdefault("launcher", {})
        if topic not in mine:
            line = self.door.counter.line(topic)
            log.warning("lar run: %s", line)
            self.diagnostics.append(Event(self.sim_t, EventLevel.WARN,
                                          f"launcher: {INPUT_CHECK}", line))
        mine[topic] = self.door.counter.counts()[topic]

    def _count_dropped(self, role: str, topic: str, count: str) -> None:
        """Note a node's drop count of ``topic`` (the largest seen)."""
        try:
            n = int(count)
        except ValueError:
            return
        seen = self.dropped.setdefault(role, {})
        seen[topic] = max(seen.get(topic, 0), n)

    def _on_diag(self, msg: Any) -> None:
        """Events into :attr:`diagnostics`; the nodes' 1 Hz heartbeats
        (``"<role>: status"``) only into :attr:`heartbeats` (newest per node); dropped
        input (``"<role>: input"`` and the heartbeats' counts) into :attr:`dropped`, the
        first report per node and topic also into :attr:`diagnostics`."""
        t, statuses = self.cv.diagnostics_from_msg(msg)
        for s in statuses:
            role = s.name.split(":", 1)[0]
            values = dict(s.values)
            if s.name.endswith(f": {HEARTBEAT_CHECK}"):
                self.heartbeats[role] = (time.monotonic(), s.message)
                for key, v in values.items():
                    if key.startswith("dropped "):
                        self._count_dropped(role, key.removeprefix("dropped "), v)
            elif s.name.endswith(f": {INPUT_CHECK}") and "topic" in values:
                self._count_dropped(role, values["topic"], values.get("dropped", ""))
                if (role, values["topic"]) not in self._input_events:
                    self._input_events.add((role, values["topic"]))
                    self.diagnostics.append(Event(t, EventLevel(int(s.level)), s.name,
                                                  s.message))
            else:
                self.diagnostics.append(Event(t, EventLevel(int(s.level)), s.name, s.message))

    def _on_clock(self, msg: Any) -> None:
        t = self.cv.clock_from_msg(msg)
        if self.clock_moved is None or t > self.sim_t:
            self.clock_moved = time.monotonic()
        self.sim_t = t
        if self._on_clock_cb is not None:
            self._on_clock_cb(self.sim_t)

    def spin(self, seconds: float) -> None:
        """Handle callbacks for ``seconds`` of wall time."""
        end = time.perf_counter() + seconds
        while (left := end - time.perf_counter()) > 0:
            self.executor.spin_once(timeout_sec=left)

    def publishers(self, topic: str) -> list[tuple[str, str, bool]]:
        """``(node name, message type, reliable)`` of every publisher of ``topic``."""
        from rclpy.qos import ReliabilityPolicy

        return [(i.node_name, i.topic_type,
                 i.qos_profile.reliability == ReliabilityPolicy.RELIABLE)
                for i in self.node.get_publishers_info_by_topic(topic)]

    def subscribers(self, topic: str) -> list[str]:
        """Node names of every subscription to ``topic``."""
        return [i.node_name for i in self.node.get_subscriptions_info_by_topic(topic)]

    def node_names(self) -> list[str]:
        """Names of every ROS node on the domain but this one (one entry per node)."""
        me = self.node.get_name()
        return [n for n, _ns in self.node.get_node_names_and_namespaces() if n != me]

    def foreign_now(self, roles: Iterable[str]) -> tuple[list[str], bool]:
        """The foreign ROS nodes on the domain as discovery knows them now (sorted), and
        whether a node is there whose endpoints are not known yet.

        Foreign is a node that carries the name of one of ``roles`` (``lar_<role>``)
        while none of the graph's nodes runs, or, of any other name, publishes a topic of
        the graph (the topic table's, ``/clock`` and the handshake included). Observers,
        which only subscribe (``lar topic echo``, ``ros2 topic echo``, a plotting tool)
        or only serve parameters, cannot change the run and are left alone, as are
        hidden nodes (names starting with ``_``, e.g. the ``ros2`` CLI daemon).
        """
        from lar_msgs import topics as tp

        ours = {hs.node_name(r) for r in roles}
        me = self.node.get_name()
        found: set[str] = set()
        pending = False
        for name, ns in self.node.get_node_names_and_namespaces():
            if name == me or name.startswith("_") or name in self.allowed or (
                    self.split and (name.startswith(HOST_NODE_PREFIX)
                                    or name == hs.node_name("launcher"))):
                continue  # a host of a split graph: its record tells whose (split.py)
            if name in ours:
                found.add(name)
                continue
            try:
                pubs = self.node.get_publisher_names_and_types_by_node(name, ns)
            except Exception:  # the node left meanwhile
                continue
            pending = pending or not pubs  # every rclpy node publishes /rosout
            if any(topic in tp.TOPIC_BY_NAME for topic, _types in pubs):
                found.add(name)
        return sorted(found), pending

    def foreign_nodes(self, probe_s: float, roles: Iterable[str]) -> list[str]:
        """Spin ``probe_s`` of wall time (longer, up to 4 ``probe_s``, while a node's
        endpoints are still unknown), then the foreign nodes (:meth:`foreign_now`).

        Called before any node of the graph starts, so every ``lar_<role>`` is foreign.
        Discovery on a loaded machine can take longer than the probe; the launcher
        keeps watching through the handshake (``lar_sim_node.launch.launcher``).
        """
        roles = list(roles)
        end, last = time.perf_counter() + probe_s, time.perf_counter() + 4.0 * probe_s
        while True:
            self.spin(max(0.05, min(0.1, end - time.perf_counter())))
            if time.perf_counter() < end:
                continue
            found, pending = self.foreign_now(roles)
            if found or not pending or time.perf_counter() > last:
                return found

    def start(self) -> None:
        """Publish the go (``/lar/graph/start``, data = this graph's id)."""
        self.start_pub.publish(self.cv.string_to_msg(self.graph_id))

    def close(self) -> None:
        """Leave the graph."""
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.ctx)
