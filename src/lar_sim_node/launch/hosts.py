"""One graph over several hosts: host records, the scenario hash, the checks (no rclpy).

``lar run SCENARIO --nodes plant,gps,winch --graph-id ID --lead`` on one host and ``lar
run SCENARIO --nodes controller --graph-id ID`` on another start one graph between them,
like the field rig's PCs (thesis section 2.7). Each host's launcher publishes a
**host record** on ``/lar/graph/ready`` (:func:`host_text`): its label, the graph id, the
hash of what it resolved (:func:`scenario_hash`), the roles it starts, whether it leads,
its launcher's node name and run folder, and its state (``up``; ``done`` with the reason
when it ends). The rig's nodes ignore these texts (their graph-id part is not the graph
id: :func:`lar_msgs.handshake.accepts`), the launchers collect them.

From the records every host judges the split (:func:`conflict`): the same graph id with
another scenario hash, a role on two hosts, two leads are refused, naming both hosts and
both hashes. The lead starts the graph once every role of the plan has announced itself
ready and a record of a matching host lists it; :func:`missing` says what is lacking
when it times out.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import socket
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass

from lar_msgs.errors import UserError
from lar_sim_node.errors import LarConfigError, LarError

__all__ = ["HOST_NODE_PREFIX", "HOST_PREFIX", "HostConflictError", "HostRecord",
           "check_graph_id", "conflict", "default_host", "host_node_name", "host_text",
           "missing", "parse_host", "parse_nodes", "scenario_hash"]

HOST_PREFIX = "host:"
#: Node name prefix of a follower host's launcher (:func:`host_node_name`)
HOST_NODE_PREFIX = "lar_host_"
_GRAPH_ID = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,63}")


class HostConflictError(LarError, UserError, RuntimeError):
    """The hosts of one graph disagree: another scenario hash, a role twice, two leads
    (exit 2: the command lines differ)."""


@dataclass(frozen=True)
class HostRecord:
    """What one host's launcher tells the others (see the module docstring)."""

    host: str
    graph_id: str
    scenario_hash: str
    roles: tuple[str, ...]
    lead: bool
    node: str
    run_dir: str
    state: str = "up"
    message: str = ""

    def same_host(self, other: HostRecord) -> bool:
        """True when ``other`` is a record of the same host (its state aside)."""
        keys = ("graph_id", "scenario_hash", "roles", "lead", "node", "run_dir")
        return all(getattr(self, k) == getattr(other, k) for k in keys)

    def line(self) -> str:
        """``host 'a' (lead: plant, gps, winch)`` for messages."""
        return f"host {self.host!r} ({'lead: ' if self.lead else ''}{', '.join(self.roles)})"


def host_text(rec: HostRecord) -> str:
    """The ``/lar/graph/ready`` data of a host record: ``host:<label>@<graph id>#<json>``
    (at most 4096 characters: the message is cut to 500)."""
    body = {k: v for k, v in asdict(rec).items() if k not in ("host", "graph_id")}
    body["message"] = rec.message[:500]
    return f"{HOST_PREFIX}{rec.host}@{rec.graph_id}#{json.dumps(body, sort_keys=True)}"


def parse_host(text: str) -> HostRecord | None:
    """The record of a host text (None for a node's ``role@gid`` or anything malformed)."""
    if not text.startswith(HOST_PREFIX) or "@" not in text or "#" not in text:
        return None
    head, _, body = text.partition("#")
    host, _, gid = head[len(HOST_PREFIX):].partition("@")
    try:
        d = json.loads(body)
        return HostRecord(host, gid, str(d["scenario_hash"]),
                          tuple(str(r) for r in d["roles"]), bool(d["lead"]), str(d["node"]),
                          str(d["run_dir"]), str(d.get("state", "up")),
                          str(d.get("message", "")))
    except (ValueError, KeyError, TypeError):
        return None


def default_host() -> str:
    """This host's label: ``<hostname>-<pid>`` (unique also for two network namespaces of
    one machine, which share the host name)."""
    name = re.sub(r"[^A-Za-z0-9_.-]", "_", socket.gethostname()) or "host"
    return f"{name}-{os.getpid()}"


def host_node_name(host: str, lead: bool) -> str:
    """The launcher's ROS node name: ``lar_launcher`` on the lead (the ``launcher`` role
    the nodes count), ``lar_host_<label>`` on a follower (a second ``lar_launcher`` would
    be another graph's to every node)."""
    return "lar_launcher" if lead else HOST_NODE_PREFIX + re.sub(r"[^A-Za-z0-9_]", "_", host)


def check_graph_id(text: str) -> str:
    """A user's ``--graph-id``: a letter, then letters, digits, ``_`` (at most 64)."""
    if not _GRAPH_ID.fullmatch(text):
        raise LarConfigError(f"--graph-id {text[:80]!r}: use a letter, then letters, digits "
                             "or '_' (at most 64), the same on every host")
    return text


def parse_nodes(text: str, roles: Iterable[str]) -> tuple[str, ...]:
    """``--nodes plant,gps,winch`` → the roles, in the plan's order; unknown or repeated
    names are refused."""
    known = tuple(roles)
    asked = [w.strip() for w in text.split(",") if w.strip()]
    bad = [w for w in asked if w not in known]
    if not asked or bad or len(set(asked)) != len(asked):
        why = f"unknown {', '.join(map(repr, bad))}" if bad else \
            ("nothing named" if not asked else "a role named twice")
        raise LarConfigError(f"--nodes {text[:80]!r}: {why}; a comma list of "
                             f"{', '.join(known)}")
    return tuple(r for r in known if r in asked)


def scenario_hash(scenario: Mapping[str, object], **inputs: object) -> str:
    """SHA-256 (16 hex) of the resolved scenario (``scenario_to_dict`` without its path)
    and the run's inputs (overrides, seed, duration, clock, controller, ...)."""
    doc = {"scenario": {k: v for k, v in scenario.items() if k != "source_path"},
           "inputs": inputs}
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def conflict(mine: HostRecord, hosts: Mapping[str, HostRecord]) -> str | None:
    """Why the hosts of ``mine``'s graph cannot run together (None when they can)."""
    for rec in hosts.values():
        if rec.host == mine.host or rec.graph_id != mine.graph_id:
            continue
        if rec.scenario_hash != mine.scenario_hash:
            return (f"graph {mine.graph_id}: {rec.line()} resolved scenario hash "
                    f"{rec.scenario_hash}, this {mine.line()} {mine.scenario_hash}: every "
                    "host must run the same scenario, --set overrides, --seed, --duration, "
                    "--clock, --controller and --gps-latency; refused")
        if both := sorted(set(rec.roles) & set(mine.roles)):
            return (f"graph {mine.graph_id}: {', '.join(both)} on two hosts, {rec.line()} "
                    f"and this {mine.line()}; refused")
        if rec.lead and mine.lead:
            return (f"graph {mine.graph_id}: two leads, {rec.line()} and this "
                    f"{mine.line()}; give --lead on one host only")
    return None


def missing(all_roles: Iterable[str], hosts: Mapping[str, HostRecord],
            ready: Iterable[str]) -> str:
    """What keeps the graph from its start: roles no host runs, roles not ready yet."""
    placed = {r for rec in hosts.values() for r in rec.roles}
    roles = list(all_roles)
    unplaced = [r for r in roles if r not in placed]
    waiting = [r for r in roles if r not in set(ready)]
    seen = "; ".join(rec.line() for rec in hosts.values()) or "none"
    parts = [f"no host runs {', '.join(unplaced)}"] if unplaced else []
    parts.append(f"not ready: {', '.join(waiting) or 'none'}")
    return f"{'; '.join(parts)} (hosts seen: {seen})"
