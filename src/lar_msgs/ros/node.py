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
``/lar/graph/start``. :class:`GraphNode` is that announcement and the list of peers
ready, for nodes outside the topic table (recorder, player); :class:`LarNode` adds the
table's endpoints, the start signal and ``/diagnostics``.

Shutdown: on SIGINT/SIGTERM rclpy raises ``ExternalShutdownException`` (or
``KeyboardInterrupt``) from spin; :func:`run_node` ends quietly, calls the node's
``close()`` and ``rclpy.try_shutdown()``. A node ends the run itself with ``done = True``.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.subscription import Subscription
from rclpy.timer import Timer

from lar_msgs import convert as cv
from lar_msgs.inbox import ClockMode
from lar_msgs.ros.qos import to_rclpy
from lar_msgs.topics import DIAGNOSTICS, GRAPH_READY, GRAPH_START, HEARTBEAT_CHECK, TOPIC_BY_NAME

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
        ready = TOPIC_BY_NAME[GRAPH_READY]
        self._ready_pub = self.create_publisher(cv.msg_class(ready.msg_type), GRAPH_READY,
                                                to_rclpy(ready.qos))
        self.create_subscription(cv.msg_class(ready.msg_type), GRAPH_READY, self._on_ready,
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
        self._ready_pub.publish(cv.string_to_msg(self.role))
        self.get_logger().info(f"ready: {what}")

    def _on_ready(self, msg: Any) -> None:
        self.peers_ready.add(cv.string_from_msg(msg))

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
        self.create_subscription(cv.msg_class(start.msg_type), GRAPH_START, self._on_start,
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
        """Subscription to table topic ``name`` with its QoS."""
        row = TOPIC_BY_NAME[name]
        s = self.create_subscription(cv.msg_class(row.msg_type), name, callback,
                                     to_rclpy(row.qos))
        self._subs[name] = s
        return s

    def sub_info(self, name: str, callback: Callable[[Any, Any], None]) -> Subscription:
        """:meth:`sub` whose callback also gets the rclpy message info (``publisher_gid``:
        who sent it). A node that uses it sets :attr:`message_info` (rclpy's events
        executor delivers no message info: :func:`run_node` spins it with the
        ``SingleThreadedExecutor``)."""
        row = TOPIC_BY_NAME[name]
        s = self.create_subscription(cv.msg_class(row.msg_type), name, callback,
                                     to_rclpy(row.qos))
        self._subs[name] = s
        return s

    def diag(self, t: float, level: cv.DiagLevel, check: str, message: str,
             values: Sequence[tuple[str, str]] = ()) -> None:
        """Publish one status ``"<role>: <check>"`` on ``/diagnostics``."""
        status = cv.DiagStatus(level, f"{self.role}: {check}", message, self.get_name(),
                               tuple(values))
        self._diag_pub.publish(cv.diagnostics_to_msg(t, [status]))

    def _heartbeat(self) -> None:
        """``/diagnostics`` at 1 Hz: ``"<role>: status"``, OK, with the node's state."""
        state = "running" if self.started else ("ready" if self.ready else "waiting for peers")
        t = self.get_clock().now().nanoseconds * 1e-9  # sim time with use_sim_time
        self.diag(t, cv.DiagLevel.OK, HEARTBEAT_CHECK, state,
                  [("started", str(self.started)), ("sim_time_s", f"{t:.3f}")])

    # ------------------------------------------------------------ handshake
    def _expected(self) -> tuple[dict[str, int], dict[str, int]]:
        roles = set(self.graph_roles)
        pubs = {n: sum(1 for r in TOPIC_BY_NAME[n].subscribers if r in roles and r != self.role)
                for n in self._pubs}
        subs = {n: (1 if TOPIC_BY_NAME[n].publisher in roles else 0) for n in self._subs}
        return pubs, subs

    def matched(self) -> bool:
        """True when every endpoint sees its expected peers."""
        pubs, subs = self._expected()
        return all(self._pubs[n].get_subscription_count() >= k for n, k in pubs.items()) and \
            all(self._subs[n].get_publisher_count() >= k for n, k in subs.items())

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


def run_node(factory: Callable[[], Node], args: Sequence[str] | None = None) -> int:
    """Create the node with ``factory`` inside ``rclpy.init``, spin it, shut down.

    The node may define ``spin(executor)`` (its own loop), ``done`` (bool, ends the
    default spin when True), ``close()`` (called on every exit path, after the spin) and
    ``exit_code`` (int, read after ``close``). A ``SystemExit`` raised in a callback ends
    the spin; its nonzero code is returned, else ``exit_code`` (0 when absent).
    """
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
                close()
        rclpy.try_shutdown()
    return code or int(getattr(node, "exit_code", 0))
