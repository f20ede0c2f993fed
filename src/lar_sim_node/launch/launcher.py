"""Launcher of the LAR graph: one OS process per node, handshake, run, clean stop.

What ``lar run`` does, in order:

1. :func:`~lar_sim_node.launch.plan.prepare` validates the scenario, the controller
   and its parameters before any process starts and writes ``params.yaml``.
2. :func:`launch` starts every node as its own process
   (:class:`~lar_sim_node.launch.processes.Children`) with
   ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and a fresh ``ROS_DOMAIN_ID`` (unless a
   network setup is asked for), one log per node in the run folder; waits until every
   node has published its role on ``/lar/graph/ready``; publishes ``/lar/graph/start``
   (:class:`~lar_sim_node.launch.handshake.LauncherNode`); watches ``/diagnostics`` and
   the children. With ``--controller external`` no controller process is started: the
   handshake waits (``controller_timeout_s``) for a node of the user's that announces the
   ``controller`` role (docs/controller_contract.md); on timeout
   :class:`ExternalControllerTimeoutError` (exit 2) names what is missing.
3. The run ends when the plant exits (it stops at the duration), or when a node dies
   (after ``grace_s`` of wall time, so that the consequences, e.g. a tripped winch
   watchdog, are reported), or on Ctrl-C, or — lockstep — once the drives report
   commands from a publisher other than the registered controller (an error naming it).
   Children are stopped like ``ros2 launch`` does: SIGINT, wait, SIGTERM, wait, SIGKILL.
4. The run folder becomes a :class:`~lar_sim_node.sim.loop.RunResult` and the summary
   (:mod:`lar_sim_node.launch.results`).
"""

from __future__ import annotations

import logging
import os
import signal
import time
from dataclasses import dataclass

from lar_msgs.errors import UserError
from lar_sim_node.errors import LarError
from lar_sim_node.launch.handshake import LauncherNode
from lar_sim_node.launch.plan import LaunchOptions, Plan, prepare
from lar_sim_node.launch.processes import Children, node_commands
from lar_sim_node.launch.results import collect, graph_summary
from lar_sim_node.ros.env import graph_env
from lar_sim_node.sim.authority import AUTHORITY_CHECK
from lar_sim_node.sim.loop import RunResult
from lar_sim_node.sim.summary import Event, EventLevel

__all__ = ["ExternalControllerTimeoutError", "ForeignCommandError", "GraphRun", "NodeDiedError",
           "launch", "run_graph"]

log = logging.getLogger(__name__)

CONTRACT = "docs/controller_contract.md"


class NodeDiedError(LarError, RuntimeError):
    """A node process ended before the run did."""


class ExternalControllerTimeoutError(LarError, UserError, TimeoutError):
    """``--controller external``: no node took the controller role in time (the user's
    side of the contract: exit 2, one line naming the missing node or topic)."""


@dataclass
class GraphRun:
    """Outcome of a graph run."""

    plan: Plan
    result: RunResult | None
    summary: dict[str, object]
    exit_codes: dict[str, int | None]
    dead: list[tuple[str, int | None]]
    diagnostics: list[Event]
    message: str | None = None

    @property
    def ok(self) -> bool:
        """True when the run completed and no node died."""
        return self.message is None


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def launch(plan: Plan) -> GraphRun:
    """Start the graph of ``plan``, run it to the end and collect the result.

    SIGINT and SIGTERM end the run cleanly (children stopped, partial results kept).
    """
    previous = {sig: signal.signal(sig, _interrupt) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        return _launch(plan)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _external_missing(graph: LauncherNode) -> str:
    """What keeps the user's controller out of the handshake, in a few words."""
    from lar_msgs import topics as tp

    pubs = graph.publishers(tp.COMMANDS)
    want = tp.TOPIC_BY_NAME[tp.COMMANDS].msg_type
    if not pubs:
        return (f"no node publishes {tp.COMMANDS} and none announced 'controller' on "
                f"{tp.GRAPH_READY}")
    for node, msg_type, reliable in pubs:
        if msg_type != want:
            return f"node {node!r} publishes {tp.COMMANDS} as {msg_type}, expected {want}"
        if not reliable:
            return (f"node {node!r} publishes {tp.COMMANDS} best-effort; the contract is "
                    "reliable (QoS profile 'lockstep')")
    node = pubs[0][0]
    unheard = [t.name for t in tp.subscribed_by("controller")
               if t.name != tp.GRAPH_START and node not in graph.subscribers(t.name)]
    why = f" (it does not subscribe to {', '.join(unheard)})" if unheard else ""
    return (f"node {node!r} publishes {tp.COMMANDS} but did not announce 'controller' on "
            f"{tp.GRAPH_READY}{why}")


def _wait_ready(plan: Plan, graph: LauncherNode, children: Children) -> None:
    """Spin until every child (and the external role) announced its role; raise if one
    died or time ran out."""
    wanted = set(children.procs) | set(plan.external)
    timeout = plan.options.controller_timeout_s if plan.external \
        else plan.options.ready_timeout_s
    if plan.external:
        log.info("lar run: waiting up to %g s for an external controller node (role "
                 "'controller', %s): start it with ROS_DOMAIN_ID=%s and its parameters "
                 "'--ros-args --params-file %s'", timeout, CONTRACT,
                 os.environ.get("ROS_DOMAIN_ID", "0"), plan.run_dir / "params.yaml")
    t_end = time.perf_counter() + timeout
    while not wanted <= graph.ready:
        graph.spin(0.05)
        if gone := children.dead():
            role, rc = gone[0]
            raise NodeDiedError(f"node {role!r} exited with status {rc} before the graph "
                                f"was ready (log: {plan.run_dir / (role + '.log')})")
        if time.perf_counter() > t_end:
            if plan.external and "controller" not in graph.ready:
                raise ExternalControllerTimeoutError(
                    f"no external controller after {timeout:g} s: "
                    f"{_external_missing(graph)} (see {CONTRACT})")
            missing = ", ".join(sorted(wanted - graph.ready))
            raise NodeDiedError(f"graph not ready after {timeout} s: "
                                f"waiting for {missing}")


class ForeignCommandError(LarError, RuntimeError):
    """Lockstep: the drives received commands from a publisher other than the
    registered controller (``winch: authority`` error on ``/diagnostics``)."""


def _foreign_command(graph: LauncherNode) -> Event | None:
    """The drives' first command-authority error, if any."""
    return next((e for e in graph.diagnostics if e.level is EventLevel.ERROR
                 and e.name == f"winch: {AUTHORITY_CHECK}"), None)


def _watch(plan: Plan, graph: LauncherNode, children: Children,
           dead: list[tuple[str, int | None]], respawns: dict[str, int]) -> None:
    """Run until the plant exits, or ``grace_s`` after another node died (respawning
    dead nodes other than the plant while ``respawn`` allows); raise
    :class:`ForeignCommandError` once the drives report a foreign command."""
    opts = plan.options
    died_at: float | None = None
    while True:
        graph.spin(0.05)
        if (e := _foreign_command(graph)) is not None:
            raise ForeignCommandError(f"foreign commands at t = {e.t:.3f} s: {e.message}")
        plant = children.poll("plant")
        if plant is not None:
            if plant != 0 and not dead:
                dead.append(("plant", plant))
            return
        gone = [(r, rc) for r, rc in children.dead() if (r, rc) not in dead]
        for role, rc in list(gone):
            if opts.respawn and role != "plant" and respawns.get(role, 0) < opts.respawn:
                respawns[role] = respawns.get(role, 0) + 1
                graph.diagnostics.append(Event(
                    graph.sim_t, EventLevel.WARN, "launcher: respawn",
                    f"node {role!r} died (exit {rc}): respawned "
                    f"({respawns[role]}/{opts.respawn})"))
                children.spawn(role)
                gone.remove((role, rc))
        if gone and died_at is None:
            died_at = time.perf_counter()
        dead += gone
        if died_at is not None and time.perf_counter() - died_at > opts.grace_s:
            return


def _launch(plan: Plan) -> GraphRun:
    opts = plan.options
    env = graph_env(opts.domain_id, network=opts.network)
    for key in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "RMW_IMPLEMENTATION"):
        if key in env:
            os.environ[key] = env[key]
    progress = opts.progress
    graph = LauncherNode(env, None if progress is None
                         else (lambda t: progress(t, plan.duration)))
    children = Children(node_commands(plan), env, plan.run_dir)
    respawns: dict[str, int] = {}
    dead: list[tuple[str, int | None]] = []
    message: str | None = None
    try:
        _wait_ready(plan, graph, children)
        graph.start(plan.run_dir.name)
        _watch(plan, graph, children, dead, respawns)
        graph.spin(0.5)  # last diagnostics; the GPS fix of T reaches the recorder
    except KeyboardInterrupt:
        message = "interrupted"
    except ForeignCommandError as exc:
        message = str(exc)
    finally:
        codes = children.stop_all()
        graph.close()
    if dead and message is None:
        names = ", ".join(f"{r!r} (exit {rc})" for r, rc in dead)
        message = f"node {names} died during the run (logs in {plan.run_dir})"
    result = collect(plan, graph.diagnostics)
    summary = graph_summary(plan, result, graph.diagnostics, codes, dead, env)
    summary["respawns"] = respawns
    return GraphRun(plan, result, summary, codes, dead, graph.diagnostics, message)


def run_graph(opts: LaunchOptions) -> GraphRun:
    """:func:`~lar_sim_node.launch.plan.prepare` then :func:`launch`."""
    return launch(prepare(opts))
