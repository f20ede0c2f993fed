"""Process environment of a graph: DDS on loopback, a domain id of its own.

No rclpy import here: the launcher builds the children's environment before any
process starts.
"""

from __future__ import annotations

import os
import random
from collections.abc import Mapping

__all__ = ["DOMAIN_RANGE", "fresh_domain_id", "graph_env"]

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
              base: Mapping[str, str] | None = None) -> dict[str, str]:
    """Environment for the processes of one graph.

    Parameters
    ----------
    domain_id : int, optional
        ``ROS_DOMAIN_ID``; default: a fresh one (:func:`fresh_domain_id`).
    network : bool
        True only when the user asked for a network setup: then discovery range and
        domain id are left as the user's environment has them.
    base : mapping, optional
        Environment to start from (default: ``os.environ``).
    """
    env = dict(os.environ if base is None else base)
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    env["PYTHONUNBUFFERED"] = "1"
    if network:
        if domain_id is not None:
            env["ROS_DOMAIN_ID"] = str(int(domain_id))
        return env
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_DOMAIN_ID"] = str(int(domain_id) if domain_id is not None else fresh_domain_id())
    return env
