"""Process environment of a graph: DDS on loopback, a domain id of its own.

No rclpy import here: the launcher builds the children's environment before any
process starts.
"""

from __future__ import annotations

import ipaddress
import os
import random
import re
from collections.abc import Mapping, Sequence

__all__ = ["DOMAIN_RANGE", "PEERS_ENV", "RANGE_ENV", "discovery", "fresh_domain_id",
           "graph_env", "parse_peers", "unresolved"]

RANGE_ENV = "ROS_AUTOMATIC_DISCOVERY_RANGE"
PEERS_ENV = "ROS_STATIC_PEERS"
"""Semicolon-separated addresses or hostnames that discovery also contacts (unicast),
whatever the discovery range (except OFF)."""

_LABEL = re.compile(r"^[A-Za-z0-9](?:[A-Za-z0-9-]{0,61}[A-Za-z0-9])?$")


def _peer(text: str) -> str:
    """One peer: an IPv4 address or a hostname (RFC 1123 labels); else ValueError."""
    if not text:
        raise ValueError("an empty entry")
    if re.fullmatch(r"[0-9.]+", text):  # digits and dots: meant as an address
        try:
            return str(ipaddress.IPv4Address(text))
        except ValueError:
            raise ValueError(f"{text!r} is not an IPv4 address") from None
    if text.count(":") == 1:
        raise ValueError(f"{text!r}: give the host without a port (the DDS ports follow "
                         "from the domain id)")
    if ":" in text:
        raise ValueError(f"{text!r}: IPv6 peers are not supported (the graph's DDS "
                         "transport is UDP over IPv4); give an IPv4 address or a hostname")
    name = text[:-1] if text.endswith(".") else text
    if len(name) > 253 or not all(_LABEL.match(label) for label in name.split(".")):
        raise ValueError(f"{text!r} is neither an IPv4 address nor a valid hostname "
                         "(letters, digits and '-' in dot-separated labels)")
    return text


def parse_peers(text: str | Sequence[str]) -> tuple[str, ...]:
    """``"198.18.0.2,host-b"`` (commas or semicolons; or a list) → the peers, checked,
    in order, each once.

    Raises
    ------
    ValueError
        An empty list, or an entry that is neither an IPv4 address nor a hostname.
    """
    items = re.split(r"[,;]", text) if isinstance(text, str) else list(text)
    peers: list[str] = []
    for item in items:
        peer = _peer(item.strip())
        if peer not in peers:
            peers.append(peer)
    if not peers:
        raise ValueError("no host given")
    return tuple(peers)


def unresolved(peers: Sequence[str]) -> list[str]:
    """The hostnames of ``peers`` that do not resolve to an IPv4 address here (the
    system's resolver: ``/etc/hosts``, then DNS). Addresses are not looked up."""
    import socket

    bad = []
    for peer in peers:
        if re.fullmatch(r"[0-9.]+", peer):
            continue
        try:
            socket.getaddrinfo(peer, None, socket.AF_INET)
        except (socket.gaierror, UnicodeError):
            bad.append(peer)
    return bad


def discovery(env: Mapping[str, str]) -> str:
    """How the processes of ``env`` discover each other, in a few words (the run
    summary's ``discovery``): ``localhost``, ``multicast``, ``static peers [a, b]``
    (with SUBNET multicast discovery runs beside them), ``off``, ``system default``."""
    rng = env.get(RANGE_ENV, "").upper() or "SUBNET"
    peers = [p for p in env.get(PEERS_ENV, "").split(";") if p.strip()]
    if rng == "OFF":
        return "off"
    if peers:
        return f"static peers [{', '.join(p.strip() for p in peers)}]"
    return {"LOCALHOST": "localhost", "SUBNET": "multicast"}.get(rng, rng.lower()
                                                               .replace("_", " "))

#: Domain ids picked for a fresh graph (Linux-safe range 0-101; 0 is left to users).
DOMAIN_RANGE = (1, 101)


def fresh_domain_id(rng: random.Random | None = None) -> int:
    """A random ROS domain id in :data:`DOMAIN_RANGE`, one that no graph of this user
    holds (:mod:`lar_sim_node.ros.domain_lock`) when there is one.

    Only a pick: the launcher claims the domain (and probes it for foreign nodes) when
    its graph starts, and picks again if that fails.
    """
    from lar_sim_node.ros.domain_lock import holder

    r = rng or random.SystemRandom()
    ids = list(range(DOMAIN_RANGE[0], DOMAIN_RANGE[1] + 1))
    r.shuffle(ids)
    for d in ids:
        try:
            if holder(d) is None:
                return d
        except Exception:  # an unusable lock folder: the launcher reports it
            return d
    return ids[0]


def graph_env(domain_id: int | None = None, *, network: bool = False,
              peers: Sequence[str] = (),
              base: Mapping[str, str] | None = None) -> dict[str, str]:
    """Environment for the processes of one graph.

    Parameters
    ----------
    domain_id : int, optional
        ``ROS_DOMAIN_ID``; default: a fresh one (:func:`fresh_domain_id`).
    network : bool
        True only when the user asked for a network setup: then discovery range and
        domain id are left as the user's environment has them.
    peers : sequence of str
        With ``network``: ``ROS_STATIC_PEERS`` (:func:`parse_peers`), and the discovery
        range ``SUBNET`` unless the environment sets one.
    base : mapping, optional
        Environment to start from (default: ``os.environ``).

    Raises
    ------
    ValueError
        ``peers`` without ``network``, or a bad peer.
    """
    env = dict(os.environ if base is None else base)
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    env["PYTHONUNBUFFERED"] = "1"
    if network:
        if domain_id is not None:
            env["ROS_DOMAIN_ID"] = str(int(domain_id))
        if peers:
            env[PEERS_ENV] = ";".join(parse_peers(peers))
            if not env.get(RANGE_ENV):
                env[RANGE_ENV] = "SUBNET"
        return env
    if peers:
        raise ValueError("static peers need a network setup (network=True)")
    env.pop(PEERS_ENV, None)  # the user's peers would take a loopback graph off the host
    env[RANGE_ENV] = "LOCALHOST"
    env["ROS_DOMAIN_ID"] = str(int(domain_id) if domain_id is not None else fresh_domain_id())
    return env
