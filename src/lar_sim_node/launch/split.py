"""The launcher's part of a graph over several hosts (``lar run --nodes ...``).

Each host's launcher announces its host record (:mod:`lar_sim_node.launch.hosts`) before
its nodes start. The **lead** (:func:`wait_lead`) waits until every role of the plan has
announced itself ready, on whichever host, and a record of a matching host lists it, then
gives the go; a **follower** (:func:`wait_follower`) waits for that go. Both refuse a
conflict of the records at once (another scenario hash, a role twice, two leads:
:class:`~lar_sim_node.launch.hosts.HostConflictError`, exit 2). During the run a host
ends when the plant's host has ended (:func:`remote_end`) or another host ended early.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable

from lar_msgs import handshake as hs
from lar_sim_node.errors import LarError
from lar_sim_node.launch.handshake import LauncherNode
from lar_sim_node.launch.hosts import (
    HostConflictError,
    HostRecord,
    conflict,
    host_node_name,
)
from lar_sim_node.launch.hosts import missing as missing_text
from lar_sim_node.launch.plan import Plan
from lar_sim_node.ros.domain_lock import DomainTakenError

__all__ = ["HostEndedError", "SplitTimeoutError", "all_roles", "record", "refuse_others",
           "remote_end", "wait_follower", "wait_lead"]


def all_roles(plan: Plan) -> tuple[str, ...]:
    """Every role of the graph, this host's and the others'."""
    return (*plan.roles, *plan.remote)


def record(plan: Plan, state: str = "up", message: str = "") -> HostRecord:
    """This host's record."""
    return HostRecord(plan.host, plan.graph_id, plan.scenario_hash, plan.roles, plan.lead,
                      host_node_name(plan.host, plan.lead), str(plan.run_dir), state,
                      message)


def _check(plan: Plan, graph: LauncherNode) -> None:
    """Raise on a conflict of the host records, or when another host ended already."""
    mine = record(plan)
    if graph.clash is not None:
        raise HostConflictError(f"graph {plan.graph_id}: two hosts named {plan.host!r}, "
                                f"{graph.clash.line()} and this {mine.line()}; give each "
                                "host its own --host-name")
    if (why := conflict(mine, graph.hosts)) is not None:
        raise HostConflictError(why)
    refuse_others(plan, graph)
    for rec in graph.hosts.values():
        if rec.host != plan.host and rec.state == "done":
            raise HostEndedError(f"{rec.line()} ended before the start"
                                 f"{': ' + rec.message if rec.message else ''}")


def refuse_others(plan: Plan, graph: LauncherNode) -> None:
    """Raise :class:`DomainTakenError` once the handshake of another graph id (a host
    record or a node's announcement) is seen on the domain: a graph over several hosts
    has the domain to itself, as a single-host one does."""
    if other := sorted(graph.foreign):
        raise DomainTakenError(
            f"ROS domain {os.environ.get('ROS_DOMAIN_ID', '0')} has the handshake of another "
            f"graph ({', '.join(other[:4])}), not graph {plan.graph_id}: refused, nothing "
            "mixed; pick another --domain-id (or check --graph-id on every host)")


class HostEndedError(LarError, RuntimeError):
    """Another host of the graph ended before the start (exit 1)."""


class SplitTimeoutError(LarError, TimeoutError):
    """The lead's roles were not all ready, or a follower saw no go, in time (exit 1)."""


def _wait(plan: Plan, graph: LauncherNode, done: Callable[[], bool],
          timeout_s: float, on_timeout: Callable[[], str],
          watch: Callable[[], None]) -> None:
    t_end = time.perf_counter() + timeout_s
    next_check = 0.0
    while not done():
        graph.spin(0.05)
        _check(plan, graph)
        if time.perf_counter() > next_check:
            next_check = time.perf_counter() + 0.5
            watch()
        if time.perf_counter() > t_end:
            raise SplitTimeoutError(on_timeout())


def wait_lead(plan: Plan, graph: LauncherNode, watch: Callable[[], None]) -> None:
    """Lead: until every role is ready and placed on a host of matching hash.

    Raises :class:`SplitTimeoutError` naming what is missing after ``ready_timeout_s``."""
    roles = all_roles(plan)

    def done() -> bool:
        placed = {r for rec in graph.hosts.values() for r in rec.roles}
        return set(roles) <= graph.ready and set(roles) <= placed

    def why() -> str:
        return (f"graph not ready after {plan.options.ready_timeout_s:g} s: "
                f"{missing_text(roles, graph.hosts, graph.ready)}"
                + _foreign(graph, set(roles) - graph.ready))

    _wait(plan, graph, done, plan.options.ready_timeout_s, why, watch)


def wait_follower(plan: Plan, graph: LauncherNode, watch: Callable[[], None]) -> None:
    """Follower: until the lead's go; :class:`SplitTimeoutError` after ``ready_timeout_s``."""
    def why() -> str:
        lead = next((r for r in graph.hosts.values() if r.lead), None)
        seen = "no lead seen" if lead is None else f"lead {lead.line()} seen, no go"
        return (f"no start from the lead of graph {plan.graph_id} after "
                f"{plan.options.ready_timeout_s:g} s ({seen}; "
                f"{missing_text(all_roles(plan), graph.hosts, graph.ready)})"
                + _foreign(graph, set(all_roles(plan)) - graph.ready))

    _wait(plan, graph, lambda: graph.go, plan.options.ready_timeout_s, why, watch)


def _foreign(graph: LauncherNode, roles: set[str]) -> str:
    """``; announced by another graph: ...`` for the missing roles (a wrong --graph-id)."""
    other = sorted(t for t in graph.foreign if hs.parse_ready(t)[0] in roles)
    return f"; announced by another graph: {', '.join(other[:4])}" if other else ""


def remote_end(plan: Plan, graph: LauncherNode) -> tuple[bool, str | None]:
    """``(ended, error)``: whether this host's run is over because of another host — the
    plant's host ended (an error if it says why), or another host ended early."""
    for rec in graph.hosts.values():
        if rec.host == plan.host or rec.state != "done":
            continue
        if "plant" in rec.roles:
            return True, (f"{rec.line()} ended: {rec.message}" if rec.message else None)
        why = f": {rec.message}" if rec.message else ""
        return True, f"{rec.line()} ended during the run{why}"
    return False, None
