"""Process environment of a graph: DDS on loopback, a domain id of its own, and the
graph's Fast DDS profiles.

No rclpy import here: the launcher builds the children's environment before any
process starts.

Fast DDS profiles (:func:`fastdds_profiles_file`): the shipped file shortens the
reliable writers' heartbeat period from Fast DDS's 3 s to 20 ms, so that a node that
lost samples while stopped or starved (its shared-memory port overflowed) has them
repaired within one control period instead of up to 3 s later (docs/graph.md,
"Middleware profile"). It is set only when the user has no profiles of their own:
``FASTDDS_DEFAULT_PROFILES_FILE`` (or the older ``FASTRTPS_DEFAULT_PROFILES_FILE``)
set, or a ``DEFAULT_FASTDDS_PROFILES.xml`` in the working directory, keeps theirs.
"""

from __future__ import annotations

import os
import random
from collections.abc import Mapping
from pathlib import Path

__all__ = ["DOMAIN_RANGE", "PROFILES_ENV", "fastdds_profiles_file", "fresh_domain_id",
           "graph_env"]

#: Domain ids picked for a fresh graph (Linux-safe range 0-101; 0 is left to users).
DOMAIN_RANGE = (1, 101)
#: The environment variable Fast DDS reads its XML profiles file from.
PROFILES_ENV = "FASTDDS_DEFAULT_PROFILES_FILE"
#: Other ways a user gives Fast DDS profiles of their own (then the graph's are not set).
_USER_PROFILES_ENV = (PROFILES_ENV, "FASTRTPS_DEFAULT_PROFILES_FILE")
_CWD_PROFILES = "DEFAULT_FASTDDS_PROFILES.xml"
_FASTDDS_RMWS = ("rmw_fastrtps_cpp", "rmw_fastrtps_dynamic_cpp")


def fastdds_profiles_file() -> Path:
    """The graph's Fast DDS profiles (shipped with the package) [path]."""
    from lar_sim_node.config.search import shipped_resources_dir

    return shipped_resources_dir() / "fastdds" / "lar_fastdds_profiles.xml"


def _user_has_profiles(env: Mapping[str, str], cwd: Path | None = None) -> bool:
    if any(env.get(k) for k in _USER_PROFILES_ENV):
        return True
    if env.get("SKIP_DEFAULT_XML_FILE") == "1":
        return False
    return ((cwd or Path.cwd()) / _CWD_PROFILES).is_file()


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

    With Fast DDS (the default RMW) and no profiles of the user's, ``PROFILES_ENV``
    points at :func:`fastdds_profiles_file` (in both modes).
    """
    env = dict(os.environ if base is None else base)
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    env["PYTHONUNBUFFERED"] = "1"
    if env["RMW_IMPLEMENTATION"] in _FASTDDS_RMWS and not _user_has_profiles(env):
        env[PROFILES_ENV] = str(fastdds_profiles_file())
    if network:
        if domain_id is not None:
            env["ROS_DOMAIN_ID"] = str(int(domain_id))
        return env
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_DOMAIN_ID"] = str(int(domain_id) if domain_id is not None else fresh_domain_id())
    return env
