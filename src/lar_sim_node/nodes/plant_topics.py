"""What the plant node publishes from a window's outputs (the topic rows it owns).

Kept out of :mod:`lar_sim_node.nodes.plant_node` so the node stays a thin shell. The GPS
input is one :data:`~lar_msgs.topics.TRUTH_BATCH` per window; the per-sample truth, twist
and anemometer topics have no subscriber in a bare graph (the recorder, a viewer or
``lar topic echo`` subscribe to them), so they are built and sent only while someone
listens (profile in docs/graph.md: they were 20 of the plant's 24 messages per window).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from lar_msgs import convert as cv
from lar_msgs import topics as tp
from lar_sim_node.devices.sensors import sample_sensors
from lar_sim_node.plant import PlantOutputs

__all__ = ["publish_sensors", "publish_truth"]


def publish_truth(pubs: Mapping[str, Any], out: PlantOutputs, rows: list[int]) -> None:
    """The truth of window rows ``rows``: the GPS batch, and each row while subscribed."""
    if not rows:
        return
    pubs[tp.TRUTH_BATCH].publish(cv.truth_batch_to_msg(
        float(out.t[rows[0]]), out.platform_position[rows], out.aerostat_position[rows],
        out.aerostat_euler[rows]))
    pose = pubs[tp.TRUTH_PLATFORM].get_subscription_count() > 0
    twist = pubs[tp.TRUTH_PLATFORM_TWIST].get_subscription_count() > 0
    for i in rows if pose or twist else ():
        t = float(out.t[i])
        if pose:
            pubs[tp.TRUTH_PLATFORM].publish(cv.pose_to_msg(t, out.platform_position[i]))
            pubs[tp.TRUTH_AEROSTAT].publish(cv.pose_to_msg(t, out.aerostat_position[i],
                                                           out.aerostat_euler[i]))
        if twist:
            pubs[tp.TRUTH_PLATFORM_TWIST].publish(cv.twist_to_msg(t, out.platform_velocity[i]))
            pubs[tp.TRUTH_AEROSTAT_TWIST].publish(cv.twist_to_msg(t, out.aerostat_velocity[i]))


def publish_sensors(pubs: Mapping[str, Any], out: PlantOutputs, i: int) -> None:
    """Load cells, eq. 4.2 leash force and (while subscribed) the anemometer at row ``i``."""
    s = sample_sensors(out, i)
    pubs[tp.LOAD_CELLS].publish(cv.load_cells_to_msg(s.t, s.tether_tension, s.leash_tension))
    pubs[tp.LEASH_FORCE].publish(cv.vector3_to_msg(s.t, s.leash_force))
    if pubs[tp.WIND_PLATFORM].get_subscription_count():
        pubs[tp.WIND_PLATFORM].publish(cv.vector3_to_msg(s.t, s.wind))
