"""Launcher of the LAR graph: one OS process per node, handshake, run, clean stop.

What ``lar run`` does, in order:

1. :func:`~lar_sim_node.launch.plan.prepare` validates the scenario, the controller
   and its parameters before any process starts and writes ``params.yaml``.
2. :func:`launch` starts every node as its own process
   (:class:`~lar_sim_node.launch.processes.Children`) with
   ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and a ``ROS_DOMAIN_ID`` of its own (unless
   a network setup is asked for: then the environment's discovery settings, plus
   ``ROS_STATIC_PEERS`` from ``peers``), one log per node in the run folder; waits until every
   node has published its role on ``/lar/graph/ready``; publishes ``/lar/graph/start``
   (:class:`~lar_sim_node.launch.handshake.LauncherNode`); watches ``/diagnostics`` and
   the children. With ``--controller external`` no controller process is started: the
   handshake waits (``controller_timeout_s``) for a node of the user's that announces the
   ``controller`` role (docs/controller_contract.md); on timeout
   :class:`ExternalControllerTimeoutError` (exit 2) names what is missing.
   The domain is the graph's alone (:func:`_claim_domain`): the launcher holds its lock
   (:mod:`lar_sim_node.ros.domain_lock`) and, before any node starts, listens
   ``probe_s`` for ROS nodes already there. A taken ``--domain-id`` is refused
   (:class:`~lar_sim_node.ros.domain_lock.DomainTakenError`, exit 2, naming the holder);
   without one, another free domain is picked. The handshake carries the run's graph id
   (:mod:`lar_msgs.handshake`); a second node of one of our names on the domain (another
   graph, whoever started it) ends the handshake or the run with an error naming it.
3. The run ends when the plant exits (it stops at the duration), or when a node dies
   (after ``grace_s`` of wall time, so that the consequences, e.g. a tripped winch
   watchdog, are reported), when the sim time has not advanced for ``stall_timeout_s`` of
   wall time (the error names the nodes that look stuck), or on Ctrl-C, or — lockstep —
   once the drives report commands from a publisher other than the registered
   controller (an error naming it). Children are stopped like ``ros2 launch`` does:
   SIGINT, wait, SIGTERM, wait, SIGKILL.
4. The run folder becomes a :class:`~lar_sim_node.sim.loop.RunResult` and the summary
   (:mod:`lar_sim_node.launch.results`).

Over several hosts (``--nodes``, :mod:`lar_sim_node.launch.split`) this host starts only
its roles; the lead waits for every role of the plan on any host and gives the go, a
follower waits for it; a follower joins the domain's lock of its graph id
(:func:`~lar_sim_node.ros.domain_lock.join_domain`) instead of claiming it; the run ends
here when it ends on the plant's host.
"""

from __future__ import annotations

import logging
import os
import signal
import time
from dataclasses import dataclass

from lar_msgs import handshake as hs
from lar_msgs.errors import UserError
from lar_sim_node.errors import LarError
from lar_sim_node.io.run_folder import clear_stale_results
from lar_sim_node.launch import split
from lar_sim_node.launch.handshake import LauncherNode
from lar_sim_node.launch.hosts import host_node_name
from lar_sim_node.launch.plan import LaunchOptions, Plan, prepare
from lar_sim_node.launch.processes import Children, node_commands
from lar_sim_node.launch.results import collect, graph_summary, split_summary
from lar_sim_node.ros.domain_lock import (
    DomainLock,
    DomainTakenError,
    claim_domain,
    join_domain,
    try_claim,
)
from lar_sim_node.ros.env import fresh_domain_id, graph_env
from lar_sim_node.sim.authority import AUTHORITY_CHECK
from lar_sim_node.sim.loop import RunResult
from lar_sim_node.sim.summary import Event, EventLevel

__all__ = ["ExternalControllerTimeoutError", "ForeignCommandError", "GraphRun", "NodeDiedError",
           "launch", "run_graph"]

#: Domains tried for a graph without ``--domain-id`` before giving up.
DOMAIN_TRIES = 8

log = logging.getLogger(__name__)

CONTRACT = "docs/controller_contract.md"
INTERRUPTED = "interrupted"  # GraphRun.message of a run ended by Ctrl-C or SIGTERM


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

    @property
    def interrupted(self) -> bool:
        """True when Ctrl-C (SIGINT) or SIGTERM ended the run (partial results kept)."""
        return self.message == INTERRUPTED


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
    other = sorted(t for t in graph.foreign if hs.parse_ready(t)[0] == "controller")
    if other:
        return (f"a node announced {other[0]!r} on {tp.GRAPH_READY}, but this graph's id is "
                f"{graph.graph_id!r} (announce 'controller@<graph_id>', the graph_id "
                "parameter of params.yaml)")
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
    next_check = 0.0
    while not wanted <= graph.ready:
        graph.spin(0.05)
        if time.perf_counter() > next_check:
            next_check = time.perf_counter() + 0.5
            _refuse_intruders(plan, graph, wanted, "before the graph was ready",
                              publishers=True)
        _check_alive(plan, children)
        if time.perf_counter() > t_end:
            if plan.external and "controller" not in graph.ready:
                raise ExternalControllerTimeoutError(
                    f"no external controller after {timeout:g} s: "
                    f"{_external_missing(graph)} (see {CONTRACT})")
            missing = ", ".join(sorted(wanted - graph.ready))
            raise NodeDiedError(f"graph not ready after {timeout} s: "
                                f"waiting for {missing}")


def _check_alive(plan: Plan, children: Children) -> None:
    """Raise :class:`NodeDiedError` for a node that ended before the start."""
    if gone := children.dead():
        role, rc = gone[0]
        raise NodeDiedError(f"node {role!r} exited with status {rc} before the graph "
                            f"was ready (log: {plan.run_dir / (role + '.log')})"
                            f"{children.reason(role)}")


def _refuse_intruders(plan: Plan, graph: LauncherNode, roles: set[str] | list[str],
                      when: str, publishers: bool = False) -> None:
    """Raise :class:`DomainTakenError` when a second node of one of our names is on the
    domain (another graph's: its endpoints would count and its data mix), or, with
    ``publishers`` (during the handshake, which the pre-start probe may not have covered
    on a slow machine), a node of another name that publishes a topic of the graph.
    Nothing has run yet then: the refusal mixes nothing. Not with an external controller
    (the user's node may be misnamed: the handshake timeout diagnoses it), nor with
    ``--network``, nor with the probe off (``probe_s`` 0)."""
    domain = os.environ.get("ROS_DOMAIN_ID", "0")
    if dup := hs.duplicate_nodes(graph.node_names(), roles):
        raise DomainTakenError(
            f"another graph's node {', '.join(map(repr, dup))} joined ROS domain "
            f"{domain} {when}: refused, nothing mixed")
    if publishers and not plan.external and not plan.options.network and \
            plan.options.probe_s > 0:
        ours = {*roles, "launcher", "recorder", "foxglove"}
        foreign = [n for n in graph.foreign_now([])[0]
                   if n not in {hs.node_name(r) for r in ours}]
        if foreign:
            raise DomainTakenError(
                f"ROS domain {domain} has ROS nodes that are not this graph's "
                f"({', '.join(foreign[:4])}) {when}: refused, nothing mixed; pick another "
                "--domain-id or leave it out for a free one")


def _stalled(plan: Plan, graph: LauncherNode, wanted: set[str], idle_s: float) -> str:
    """The stall error: sim time, and per node its last heartbeat."""
    now = time.monotonic()
    stuck, seen = [], []
    for role in sorted(wanted):
        beat = graph.heartbeats.get(role)
        if beat is None:
            stuck.append(f"{role} (never heard)")
        elif now - beat[0] > 3.0:
            stuck.append(f"{role} (no heartbeat for {now - beat[0]:.1f} s, last {beat[1]!r})")
        else:
            seen.append(f"{role} {beat[1]!r} {now - beat[0]:.1f} s ago")
    return (f"stalled: no progress for {idle_s:.0f} s of wall time (--stall-timeout "
            f"{plan.options.stall_timeout_s:g}): sim time stuck at {graph.sim_t:.3f} s of "
            f"{plan.duration:g} s; looks stuck: "
            f"{', '.join(stuck) or 'no node (all heartbeats fresh)'}; "
            f"last seen: {', '.join(seen) or 'nothing'}")


class ForeignCommandError(LarError, RuntimeError):
    """Lockstep: the drives received commands from a publisher other than the
    registered controller (``winch: authority`` error on ``/diagnostics``)."""


def _foreign_command(graph: LauncherNode) -> Event | None:
    """The drives' first command-authority error, if any."""
    return next((e for e in graph.diagnostics if e.level is EventLevel.ERROR
                 and e.name == f"winch: {AUTHORITY_CHECK}"), None)


def _watch(plan: Plan, graph: LauncherNode, children: Children,
           dead: list[tuple[str, int | None]], respawns: dict[str, int]) -> str | None:
    """Run until the plant exits, or ``grace_s`` after another node died (respawning
    dead nodes other than the plant while ``respawn`` allows), or ``stall_timeout_s``
    without progress of the sim time (returns the stall error), or another graph's node
    joins (raises :class:`DomainTakenError`); raise :class:`ForeignCommandError` once the
    drives report a foreign command."""
    opts = plan.options
    died_at: float | None = None
    started = time.monotonic()
    wanted = set(children.procs) | set(plan.external) | set(plan.remote)
    next_check = 0.0
    while True:
        graph.spin(0.05)
        if (e := _foreign_command(graph)) is not None:
            raise ForeignCommandError(f"foreign commands at t = {e.t:.3f} s: {e.message}")
        plant = children.poll("plant") if "plant" in children.procs else None
        if plant is not None:
            if plant != 0 and not dead:
                dead.append(("plant", plant))
            return None
        if plan.remote and (end := split.remote_end(plan, graph))[0]:
            return end[1]
        now = time.monotonic()
        idle = now - max(started, graph.clock_moved or started)
        if idle > opts.stall_timeout_s:
            return _stalled(plan, graph, wanted, idle)
        if now > next_check:  # a respawned node's old self may linger in discovery
            next_check = now + 1.0
            _refuse_intruders(plan, graph, wanted - set(respawns), "during the run")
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
        if died_at is not None and not time.perf_counter() - died_at <= opts.grace_s:
            return None  # (written so that even a NaN grace ends the wait)


def _open_graph(plan: Plan, domain: int | None) -> tuple[dict[str, str], LauncherNode]:
    """The graph's environment on ``domain`` and the launcher node on it."""
    opts = plan.options
    env = graph_env(domain, network=opts.network, peers=opts.peers)
    for key in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_STATIC_PEERS",
                "RMW_IMPLEMENTATION"):
        if key in env:
            os.environ[key] = env[key]
        else:  # the launcher node discovers as its children do
            os.environ.pop(key, None)
    progress = opts.progress
    name = host_node_name(plan.host, plan.lead) if plan.split else "lar_launcher"
    graph = LauncherNode(env, None if progress is None
                         else (lambda t: progress(t, plan.duration)), graph_id=plan.graph_id,
                         name=name)
    graph.allowed |= {hs.node_name(r) for r in plan.remote}  # another host's nodes
    graph.split = plan.split
    if not plan.lead:
        graph.follow_start()
    return env, graph


def _claim_domain(plan: Plan) -> tuple[dict[str, str], LauncherNode, DomainLock]:
    """Claim a ROS domain for the graph: its lock, then a probe for foreign ROS nodes.

    ``--domain-id`` (or, with ``--network``, the environment's ``ROS_DOMAIN_ID``) taken
    by a lock or by nodes already on it: :class:`DomainTakenError`. No domain asked for:
    up to :data:`DOMAIN_TRIES` random free ones are tried. ``--network`` skips the probe
    (nodes of a real setup may be there on purpose); the lock still holds.
    """
    opts = plan.options
    asked = opts.domain_id
    if asked is None and opts.network:
        asked = int(os.environ.get("ROS_DOMAIN_ID") or 0)
    tries = 1 if asked is not None else DOMAIN_TRIES
    seen: list[str] = []
    for _ in range(tries):
        if asked is not None and not plan.lead:
            lock = join_domain(asked, plan.graph_id)  # the lead's claim is the graph's
        elif asked is not None:
            lock = claim_domain(asked, plan.graph_id)
        else:
            maybe = try_claim(fresh_domain_id())
            if maybe is None:
                continue
            lock = maybe
        try:
            env, graph = _open_graph(plan, lock.domain)
        except BaseException:
            lock.release()
            raise
        roles = [*plan.roles, *plan.external, "launcher", "recorder", "foxglove"] \
            if plan.lead else list(plan.roles)  # a follower expects the lead's launcher
        foreign = [] if opts.network or opts.probe_s <= 0 \
            else graph.foreign_nodes(opts.probe_s, roles)
        if not foreign and plan.split:
            try:
                graph.spin(0.5 if opts.network or opts.probe_s <= 0 else 0.0)  # no probe: a look
                split.refuse_others(plan, graph)  # before any node of ours starts
            except BaseException:
                graph.close()
                lock.release()
                raise
        if not foreign:
            return env, graph, lock
        graph.close()
        lock.release()
        if asked is not None:
            raise DomainTakenError(
                f"ROS domain {asked} has ROS nodes that are not this graph's "
                f"({', '.join(foreign[:4])}{', ...' if len(foreign) > 4 else ''}): refused; "
                "pick another --domain-id or leave it out for a free one")
        seen.append(f"domain {lock.domain}: {', '.join(foreign[:4])}")
        log.info("lar run: ROS domain %d has foreign nodes (%s); trying another",
                 lock.domain, ", ".join(foreign[:4]))
    raise DomainTakenError(f"no free ROS domain after {tries} tries "
                           f"({'; '.join(seen) or 'all locked by other graphs'})")


def _wait_split(plan: Plan, graph: LauncherNode, children: Children) -> None:
    """Over several hosts: the lead waits for every role, a follower for the go."""
    def watch() -> None:
        _check_alive(plan, children)
        _refuse_intruders(plan, graph, list(split.all_roles(plan)), "before the graph was ready",
                          publishers=True)

    (split.wait_lead if plan.lead else split.wait_follower)(plan, graph, watch)


def _launch(plan: Plan) -> GraphRun:
    env, graph, lock = _claim_domain(plan)
    try:
        gone = clear_stale_results(plan.run_dir)  # a reused run folder never reports an earlier run
        if gone:
            kept = sorted(f.name for f in plan.run_dir.iterdir() if f.name != "params.yaml")
            log.warning("lar run: %s held an earlier run: removed its %s; left as they were: "
                        "%s (node logs are appended to)", plan.run_dir, ", ".join(gone),
                        ", ".join(kept) or "nothing")
        if plan.split:
            graph.announce(split.record(plan))  # before any node: the others check it
        children = Children(node_commands(plan), env, plan.run_dir)
    except BaseException:
        graph.close()
        lock.release()
        raise
    respawns: dict[str, int] = {}
    dead: list[tuple[str, int | None]] = []
    message: str | None = None
    ended = ""  # why this host ended early, for the other hosts
    try:
        if plan.split:
            _wait_split(plan, graph, children)
        else:
            _wait_ready(plan, graph, children)
        if plan.lead:
            graph.start()
        message = _watch(plan, graph, children, dead, respawns)
        graph.spin(0.5)  # last diagnostics; the GPS fix of T reaches the recorder
    except KeyboardInterrupt:
        message = INTERRUPTED
    except ForeignCommandError as exc:
        message = str(exc)
    except BaseException as exc:
        ended = str(exc) or type(exc).__name__
        raise
    finally:
        codes = children.stop_all()
        if dead and message is None:
            names = ", ".join(f"{r!r} (exit {rc})" for r, rc in dead)
            message = (f"node {names} died during the run (logs in {plan.run_dir})"
                       f"{children.reason(dead[0][0])}")
        if plan.split:  # the other hosts end with this one
            graph.announce(split.record(plan, "done", ended or message or ""))
            graph.spin(0.3)
        graph.close()
        lock.release()
    result = collect(plan, graph.diagnostics)
    summary = graph_summary(plan, result, graph.diagnostics, codes, dead, env)
    summary["respawns"] = respawns
    summary["dropped_messages"] = {r: dict(c) for r, c in sorted(graph.dropped.items())}
    summary["graph_id"] = plan.graph_id
    summary["foreign_handshakes"] = sorted(graph.foreign)  # seen, not counted
    if plan.split:
        summary = split_summary(plan, summary, graph.hosts, graph.sim_t)
    return GraphRun(plan, result, summary, codes, dead, graph.diagnostics, message)


def run_graph(opts: LaunchOptions, *, reraise_interrupt: bool = False) -> GraphRun:
    """:func:`~lar_sim_node.launch.plan.prepare` then :func:`launch`.

    ``reraise_interrupt``: a run ended by Ctrl-C raises ``KeyboardInterrupt`` once the
    graph is stopped and its folder complete (a benchmark's caller then exits 130)."""
    out = launch(prepare(opts))
    if reraise_interrupt and out.interrupted:
        raise KeyboardInterrupt
    return out
