"""The readiness handshake's words and its peer-counting rule (no rclpy here).

Every graph run has a **graph id** (random, per run: :func:`new_graph_id`), handed to each
node as its ``graph_id`` parameter. A node announces itself on ``/lar/graph/ready`` with
``"<role>@<graph id>"`` (:func:`ready_text`) and the launcher's go on
``/lar/graph/start`` is the graph id itself. A node ignores announcements and goes of any
other graph id (:func:`accepts`), so the latched handshake of another graph on the same
ROS domain can neither start nor complete this one. A node without a graph id (started by
hand without a launcher, ``lar record`` + ``lar play``) announces the bare role and
accepts every announcement.

Endpoint counting (:func:`peers_matched`). A node is ready when each of its publishers
sees the subscriber roles the topic table expects, and each subscription its publisher.
Counting endpoints with ``get_subscription_count() >= k`` lets any foreign endpoint on the
domain (another graph's node, a ``ros2 topic echo``) stand in for a peer that has not
matched yet. Requiring *exact* counts instead would make every observer block the
handshake. The rule here counts an endpoint only by the **node name** that endpoint
information carries: role ``r`` is matched when an endpoint of the topic belongs to a
node named ``lar_<r>`` (every node of the graph is started under that name; an external
controller takes the ``lar_controller`` block of ``params.yaml`` and so the same name;
one node may hold several endpoints of a topic, e.g. its own ``/clock`` subscription and
the one of its sim-time source). Observers with other names are neither counted nor
blocking. A foreign graph's nodes carry the same names: two nodes named ``lar_<r>`` on
the domain (:func:`duplicate_nodes`) mean another graph is there; a node then does not
announce itself, and the launcher ends the handshake naming that node.
"""

from __future__ import annotations

import secrets
from collections.abc import Iterable

__all__ = ["accepts", "duplicate_nodes", "new_graph_id", "node_name", "parse_ready",
           "peers_matched", "ready_text"]


def new_graph_id() -> str:
    """A fresh graph id: ``g`` and 12 hex digits (48 random bits; the letter keeps a
    ``-p graph_id:=...`` on a command line a string, never a number)."""
    return f"g{secrets.token_hex(6)}"


def node_name(role: str) -> str:
    """The ROS node name of ``role`` in a graph (``lar_<role>``)."""
    return f"lar_{role}"


def ready_text(role: str, graph_id: str = "") -> str:
    """The ``/lar/graph/ready`` data of ``role``: ``"<role>@<graph id>"`` (bare role
    without a graph id)."""
    return f"{role}@{graph_id}" if graph_id else role


def parse_ready(text: str) -> tuple[str, str]:
    """``(role, graph id)`` of a ``/lar/graph/ready`` data (graph id ``""`` when none)."""
    role, _, gid = str(text).partition("@")
    return role, gid


def accepts(mine: str, theirs: str) -> bool:
    """True when a node of graph ``mine`` takes a handshake message of graph ``theirs``:
    the same id, or ``mine`` empty (a node outside any launched graph takes all)."""
    return not mine or mine == theirs


def peers_matched(endpoint_nodes: Iterable[str], roles: Iterable[str]) -> bool:
    """True when, for every role in ``roles``, one of ``endpoint_nodes`` (the node names
    of a topic's endpoints on the other side) is that role's node (:func:`node_name`).
    Endpoints of nodes with other names are not counted (see the module docstring for
    why neither a ``>=`` count of endpoints nor an exact one)."""
    names = set(endpoint_nodes)
    return all(node_name(r) in names for r in roles)


def duplicate_nodes(names: Iterable[str], roles: Iterable[str]) -> list[str]:
    """Node names of ``roles`` that appear more than once in ``names`` (the node names on
    the domain): another graph's nodes, sorted."""
    seen = list(names)
    return sorted({node_name(r) for r in roles if seen.count(node_name(r)) > 1})
