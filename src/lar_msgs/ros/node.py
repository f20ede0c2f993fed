"""rclpy side of the contract: the base classes of every LAR node and its ``main()`` runner.

This is the only :mod:`lar_msgs` module that imports rclpy; only node processes import
it (``lar_msgs`` core — topics, qos, convert, inbox — stays rclpy-free), so that the
controller package can build its node on it without depending on :mod:`lar_sim_node`.

Readiness (discovery takes 0.1–3 s on loopback, and the first messages are lost when one
side matches before the other): every node knows from :mod:`lar_msgs.topics` which roles
publish and subscribe each topic and, from its ``graph_roles`` parameter, which roles
are present. It publishes its role on ``/lar/graph/ready`` (latched) only once each of
its publishers sees all expected subscribers and each of its subscriptions sees its
publisher. The launcher waits for every role's "ready", then publishes
``/lar/graph/start``. Both carry the run's graph id (parameter ``graph_id``): a node
ignores the handshake of any other graph on the domain and counts only its own graph's
nodes as peers (:mod:`lar_msgs.handshake`). :class:`GraphNode` is that announcement and
the list of peers ready, for nodes outside the topic table (recorder, player);
:class:`LarNode` adds the table's endpoints, the start signal and ``/diagnostics``.

Shutdown: on SIGINT/SIGTERM rclpy raises ``ExternalShutdownException`` (or
``KeyboardInterrupt``) from spin; :func:`run_node` ends quietly, calls the node's
``close()`` (a second SIGINT ignored meanwhile) and ``rclpy.try_shutdown()``. A node ends
the run itself with ``done = True``. A node the launcher started gets SIGINT when the
launcher dies, even by SIGKILL (:func:`lar_msgs.lifetime.die_with_parent`).

Inputs (:mod:`lar_msgs.validate`): every subscription made with :meth:`LarNode.sub`, and
the handshake's, passes through the node's :class:`~lar_msgs.validate.Door`; a malformed
message never reaches the callback. It is counted, logged and reported on
``/diagnostics`` as ``"<role>: input"`` (WARN; the first drop per topic at once, then at
most once a second with the count) and in the heartbeat (level WARN and the counts in
its values once anything was dropped). An exception out of a callback is a bug, not an
input: it is reported as ``"<role>: callback error"`` (ERROR) and re-raised, so the
node ends with its traceback in its log and the launcher names it.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.subscription import Subscription
from rclpy.timer import Timer

from lar_msgs import convert as cv
from lar_msgs import handshake as hs
from lar_msgs.inbox import ClockMode
from lar_msgs.lifetime import die_with_parent
from lar_msgs.ros.qos import to_rclpy
from lar_msgs.topics import (
    CALLBACK_ERROR_CHECK,
    CLOCK,
    DIAGNOSTICS,
    GRAPH_READY,
    GRAPH_START,
    HEARTBEAT_CHECK,
    INPUT_CHECK,
    TOPIC_BY_NAME,
)
from lar_msgs.validate import Door

__all__ = ["DEFAULT_ROLES", "HEARTBEAT_S", "GraphNode", "LarNode", "make_executor", "run_node"]

DEFAULT_ROLES = ("plant", "gps", "winch", "controller")
_STEADY = Clock(clock_type=ClockType.STEADY_TIME)
#: Period of every node's heartbeat on ``/diagnostics`` [s of wall time].
HEARTBEAT_S = 1.0


class GraphNode(Node):
    """A process of the graph with a role it announces on ``/lar/graph/ready``.

    Parameters
    ----------
    role : str
        Role announced (``"plant"``, ``"recorder"``, …).
    node_name : str, optional
        ROS node name (default ``lar_<role>``).
    describe : callable, optional
        ``name -> ParameterDescriptor`` for parameters declared without a descriptor
        (units, ranges and descriptions for ``lar param describe`` and parameter panels).
    **kwargs
        Passed to ``rclpy.node.Node``.

    Timers are on the steady clock (:meth:`wall_timer`): with ``use_sim_time`` (set in
    ``params.yaml``) ROS time follows ``/clock``, which does not advance before the start.
    """

    def __init__(self, role: str, node_name: str | None = None,
                 describe: Callable[[str], Any] | None = None, **kwargs: Any) -> None:
        self._describe = describe
        super().__init__(node_name or f"lar_{role}", **kwargs)
        self.role = role
        self._ready = False
        self.peers_ready: set[str] = set()
        #: the checks of every input (set ``door.expect.n_winches`` before subscribing)
        self.door = Door(now=lambda: self.get_clock().now().nanoseconds * 1e-9,
                         on_drop=self._on_drop)
        self._guard_time_source()
        #: This graph's id (parameter ``graph_id``; "" outside a launched graph)
        self.graph_id = str(self.declare_parameter("graph_id", "").value or "")
        ready = TOPIC_BY_NAME[GRAPH_READY]
        self._ready_pub = self.create_publisher(cv.msg_class(ready.msg_type), GRAPH_READY,
                                                to_rclpy(ready.qos))
        self.create_subscription(cv.msg_class(ready.msg_type), GRAPH_READY,
                                 self.door.wrap(GRAPH_READY, self._on_ready),
                                 to_rclpy(ready.qos))

    @property
    def ready(self) -> bool:
        """True once this node announced its role."""
        return self._ready

    def announce_ready(self, what: str = "all endpoints matched") -> None:
        """Publish the role on ``/lar/graph/ready`` (once)."""
        if self._ready:
            return
        self._ready = True
        self._ready_pub.publish(cv.string_to_msg(hs.ready_text(self.role, self.graph_id)))
        self.get_logger().info(f"ready: {what}")

    def _on_ready(self, msg: Any) -> None:
        role, gid = hs.parse_ready(cv.string_from_msg(msg))
        if hs.accepts(self.graph_id, gid):
            self.peers_ready.add(role)

    def _guard_time_source(self) -> None:
        """Put rclpy's own ``/clock`` subscription (``use_sim_time``) behind the door.

        rclpy's time source converts every ``/clock`` unchecked and raises on a negative
        one, which ends the node; here it is re-created, same QoS, behind the ``/clock``
        check (the one node attribute of rclpy this touches: ``_time_source``)."""
        ts = getattr(self, "_time_source", None)
        old = getattr(ts, "_clock_sub", None)
        if ts is None or old is None:
            return
        qos = old.qos_profile
        self.destroy_subscription(old)
        self._time_sub: Subscription | None = self.create_subscription(
            cv.msg_class(TOPIC_BY_NAME[CLOCK].msg_type), CLOCK,
            self.door.wrap(CLOCK, ts.clock_callback), qos)
        ts._clock_sub = self._time_sub

    def _on_drop(self, topic: str) -> None:
        """A malformed message of ``topic`` was dropped: log it (rate-limited)."""
        if self.door.counter.due(topic):
            self.get_logger().warning(self.door.counter.line(topic))

    def declare_parameter(self, name: str, value: Any = None, descriptor: Any = None,
                          ignore_override: bool = False) -> Any:
        """``Node.declare_parameter`` with the node's descriptor for ``name`` by default."""
        describe = getattr(self, "_describe", None)
        if descriptor is None and describe is not None and name != "use_sim_time":
            descriptor = describe(name)
        return super().declare_parameter(name, value, descriptor, ignore_override)

    def wall_timer(self, period_s: float, callback: Callable[[], None]) -> Timer:
        """A timer on the steady clock (wall time, whatever ``use_sim_time`` says)."""
        return self.create_timer(period_s, callback, clock=_STEADY)

    def declare_clock(self) -> ClockMode:
        """Declare the ``clock`` parameter (``lockstep`` | ``realtime``) and return it."""
        return ClockMode(str(self.declare_parameter("clock", ClockMode.LOCKSTEP.value).value))


class LarNode(GraphNode):
    """A node of the rig with one role (``plant``, ``gps``, ``winch``, ``controller``).

    Subclasses create endpoints with :meth:`pub` and :meth:`sub` (names from the topic
    table) and override :meth:`on_start`, called once when the launcher's go arrives (or,
    started by hand with ``autostart``, once the node is ready).
    """

    #: True for a node with :meth:`sub_info` subscriptions (see there).
    message_info = False

    def __init__(self, role: str, **kwargs: Any) -> None:
        super().__init__(role, **kwargs)
        self.graph_roles: tuple[str, ...] = tuple(
            self.declare_parameter("graph_roles", list(DEFAULT_ROLES)).value)
        self.autostart = bool(self.declare_parameter("autostart", True).value)
        self._pubs: dict[str, Publisher] = {}
        self._subs: dict[str, Subscription] = {}
        self.started = False
        self._diag_pub = self.create_publisher(
            cv.msg_class(TOPIC_BY_NAME[DIAGNOSTICS].msg_type), DIAGNOSTICS,
            to_rclpy(TOPIC_BY_NAME[DIAGNOSTICS].qos))
        start = TOPIC_BY_NAME[GRAPH_START]
        self.create_subscription(cv.msg_class(start.msg_type), GRAPH_START,
                                 self.door.wrap(GRAPH_START, self._on_start),
                                 to_rclpy(start.qos))
        self._ready_timer = self.wall_timer(0.05, self._check_ready)
        self.wall_timer(HEARTBEAT_S, self._heartbeat)

    # ------------------------------------------------------------ endpoints
    def pub(self, name: str) -> Publisher:
        """Publisher of table topic ``name`` with its QoS."""
        row = TOPIC_BY_NAME[name]
        p = self.create_publisher(cv.msg_class(row.msg_type), name, to_rclpy(row.qos))
        self._pubs[name] = p
        return p

    def sub(self, name: str, callback: Callable[[Any], None]) -> Subscription:
        """Subscription to table topic ``name`` with its QoS; ``callback`` gets only the
        messages that pass the door's check (see the module docstring)."""
        row = TOPIC_BY_NAME[name]
        time_sub = getattr(self, "_time_sub", None)
        if name == CLOCK and time_sub is not None:
            # one /clock subscription: ours also feeds rclpy's time source (each drop
            # counted once)
            feed, own = self._time_source.clock_callback, callback

            def callback(msg: Any) -> None:
                feed(msg)
                own(msg)
        guarded = self.door.wrap(name, callback)

        def call(msg: Any) -> None:
            try:
                guarded(msg)
            except Exception as exc:  # a bug: reported, then the node ends with it
                self._report(cv.DiagLevel.ERROR, CALLBACK_ERROR_CHECK,
                             f"{type(exc).__name__} in the {name} callback: {exc}"[:500])
                raise

        s = self.create_subscription(cv.msg_class(row.msg_type), name, call,
                                     to_rclpy(row.qos))
        if name == CLOCK and time_sub is not None:
            self.destroy_subscription(time_sub)
            self._time_sub = self._time_source._clock_sub = s
        self._subs[name] = s
        return s

    def sub_info(self, name: str, callback: Callable[[Any, Any], None]) -> Subscription:
        """:meth:`sub` whose callback also gets the rclpy message info (``publisher_gid``:
        who sent it). A node that uses it sets :attr:`message_info` (rclpy's events
        executor delivers no message info: :func:`run_node` spins it with the
        ``SingleThreadedExecutor``). Messages pass the same door as :meth:`sub`'s."""
        row = TOPIC_BY_NAME[name]

        def call(msg: Any, info: Any) -> None:
            if not self.door.admit(name, msg):
                return
            try:
                callback(msg, info)
            except Exception as exc:  # a bug: reported, then the node ends with it
                self._report(cv.DiagLevel.ERROR, CALLBACK_ERROR_CHECK,
                             f"{type(exc).__name__} in the {name} callback: {exc}"[:500])
                raise

        s = self.create_subscription(cv.msg_class(row.msg_type), name, call,
                                     to_rclpy(row.qos))
        self._subs[name] = s
        return s

    def diag(self, t: float, level: cv.DiagLevel, check: str, message: str,
             values: Sequence[tuple[str, str]] = ()) -> None:
        """Publish one status ``"<role>: <check>"`` on ``/diagnostics``."""
        status = cv.DiagStatus(level, f"{self.role}: {check}", message, self.get_name(),
                               tuple(values))
        self._diag_pub.publish(cv.diagnostics_to_msg(t, [status]))

    def _report(self, level: cv.DiagLevel, check: str, message: str,
                values: Sequence[tuple[str, str]] = ()) -> None:
        """A status at the node's time (best effort: the context may be shutting down)."""
        try:
            self.diag(self.get_clock().now().nanoseconds * 1e-9, level, check, message,
                      values)
        except Exception:  # reporting must not hide the original error
            self.get_logger().error(f"{check}: {message}")

    def _on_drop(self, topic: str) -> None:
        """A malformed message was dropped: ``"<role>: input"`` (rate-limited)."""
        if self.door.counter.due(topic):
            self._report_drops(topic)

    def _report_drops(self, topic: str) -> None:
        counter = self.door.counter
        line = counter.line(topic)
        self.get_logger().warning(line)
        self._report(cv.DiagLevel.WARN, INPUT_CHECK, line[:1000],
                     [("topic", topic), ("dropped", str(counter.counts()[topic])),
                      ("reason", counter.topics[topic].reason[:500])])

    def _heartbeat(self) -> None:
        """``/diagnostics`` at 1 Hz: ``"<role>: status"`` with the node's state; WARN and
        the counts once malformed messages were dropped (unreported drops reported)."""
        state = "running" if self.started else ("ready" if self.ready else "waiting for peers")
        t = self.get_clock().now().nanoseconds * 1e-9  # sim time with use_sim_time
        for topic in self.door.counter.pending():
            self._report_drops(topic)
        dropped = self.door.counter.counts()
        level = cv.DiagLevel.WARN if dropped else cv.DiagLevel.OK
        if dropped:
            state += f", {sum(dropped.values())} malformed messages dropped"
        self.diag(t, level, HEARTBEAT_CHECK, state,
                  [("started", str(self.started)), ("sim_time_s", f"{t:.3f}"),
                   ("dropped", str(sum(dropped.values()))),
                   *((f"dropped {k}", str(v)) for k, v in dropped.items())])

    # ------------------------------------------------------------ handshake
    def _expected(self) -> tuple[dict[str, list[str]], dict[str, list[str]]]:
        """Peer roles per topic: subscriber roles of each publisher, the publisher role
        of each subscription (roles present in ``graph_roles`` only)."""
        roles = set(self.graph_roles)
        pubs = {n: [r for r in TOPIC_BY_NAME[n].subscribers if r in roles and r != self.role]
                for n in self._pubs}
        subs = {n: [r for r in (TOPIC_BY_NAME[n].publisher,) if r in roles]
                for n in self._subs}
        return pubs, subs

    def matched(self) -> bool:
        """True when every endpoint has matched as many peers as it expects and each
        expected peer role is there as an endpoint of its graph node (by node name,
        :func:`lar_msgs.handshake.peers_matched`: foreign endpoints do not count), and no
        node name of the graph is on the domain twice (another graph's node)."""
        if hs.duplicate_nodes(self.get_node_names(), self.graph_roles):
            return False
        pubs, subs = self._expected()
        for n, want in pubs.items():
            if self._pubs[n].get_subscription_count() < len(want) or not hs.peers_matched(
                    (i.node_name for i in self.get_subscriptions_info_by_topic(n)), want):
                return False
        for n, want in subs.items():
            if self._subs[n].get_publisher_count() < len(want) or not hs.peers_matched(
                    (i.node_name for i in self.get_publishers_info_by_topic(n)), want):
                return False
        return True

    def _check_ready(self) -> None:
        if self._ready or not self.matched():
            return
        self.announce_ready()
        self._maybe_autostart()

    def _on_ready(self, msg: Any) -> None:
        super()._on_ready(msg)
        self._maybe_autostart()

    def _maybe_autostart(self) -> None:
        """Without a launcher, start once this node and every peer role are ready."""
        if not (self._ready and self.autostart and "launcher" not in self.graph_roles):
            return
        if set(self.graph_roles) <= self.peers_ready | {self.role}:
            self._start()

    def _on_start(self, msg: Any) -> None:
        """The launcher's go (data = graph id); another graph's go is ignored."""
        if hs.accepts(self.graph_id, cv.string_from_msg(msg)):
            self._start()

    def _start(self) -> None:
        if self.started:
            return
        self.started = True
        self._ready_timer.cancel()
        self.on_start()

    def on_start(self) -> None:
        """Called once when the run starts (override)."""


def make_executor(context: Any = None) -> Any:
    """The executor of the rig's nodes and the launcher: rclpy's C++ ``EventsExecutor``.

    Measured on the lockstep graph (docs/graph.md, "Profile"): the Python
    ``SingleThreadedExecutor`` rebuilds its wait set on every ``spin_once``, about half of
    the GPS, controller and drive processes' CPU time; the events executor dispatches
    each message from the middleware's listener without that. Falls back to the
    ``SingleThreadedExecutor`` where rclpy has no events executor (``LAR_EXECUTOR=single``
    forces it, to compare).
    """
    import os

    if os.environ.get("LAR_EXECUTOR", "events") != "single":
        # rclpy's module calls faulthandler.enable() on sys.stderr when it is imported: a
        # stderr without a file descriptor (a captured one, in a test or an embedding
        # program) must not make that fail, so the process' real stderr stands in
        saved = sys.stderr
        try:
            saved.fileno()
        except (OSError, ValueError, AttributeError):
            sys.stderr = sys.__stderr__
        try:
            from rclpy.experimental import EventsExecutor
        except ImportError:  # pragma: no cover - rclpy before Kilted
            pass
        else:
            return EventsExecutor(context=context)
        finally:
            sys.stderr = saved
    return SingleThreadedExecutor(context=context)


@contextlib.contextmanager
def _no_second_interrupt() -> Iterator[None]:
    """SIGINT ignored while a stopping node saves its data (main thread only; the
    launcher's stop sequence goes on with SIGTERM, then SIGKILL)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def run_node(factory: Callable[[], Node], args: Sequence[str] | None = None) -> int:
    """Create the node with ``factory`` inside ``rclpy.init``, spin it, shut down.

    The node may define ``spin(executor)`` (its own loop), ``done`` (bool, ends the
    default spin when True), ``close()`` (called on every exit path, after the spin) and
    ``exit_code`` (int, read after ``close``). A ``SystemExit`` raised in a callback ends
    the spin; its nonzero code is returned, else ``exit_code`` (0 when absent).
    """
    die_with_parent()  # a node started by the launcher ends with it (lar_msgs.lifetime)
    argv = list(sys.argv if args is None else args)
    code = 0
    node: Node | None = None
    try:
        with rclpy.init(args=argv):
            try:
                node = factory()
                # the rig's nodes: the events executor; the recorder and player keep the
                # Python one (their drain loops and futures are written against it)
                executor = make_executor() if isinstance(node, LarNode) \
                    and not node.message_info else SingleThreadedExecutor()
                executor.add_node(node)
                spin = getattr(node, "spin", None)
                if callable(spin):
                    spin(executor)
                else:
                    while rclpy.ok() and not getattr(node, "done", False):
                        executor.spin_once(timeout_sec=0.1)
            except (KeyboardInterrupt, ExternalShutdownException):
                pass
            except SystemExit as exc:
                code = int(exc.code or 0)
            except Exception:  # a signal during start-up invalidates the context mid-call
                if rclpy.ok():
                    raise
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            close = getattr(node, "close", None)
            if callable(close):
                with _no_second_interrupt():  # a second Ctrl-C must not cut a bag short
                    close()
        rclpy.try_shutdown()
    return code or int(getattr(node, "exit_code", 0))
