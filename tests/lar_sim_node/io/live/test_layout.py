"""The shipped Foxglove layout (docs/foxglove/lar.json) plots fields that exist: every
plot path resolves in a message of its topic, as the live view serializes it."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
from foxglove_ws import decode_cdr

from lar_sim_node.io.live import ros2msg as rm
from lar_sim_node.io.live.server import LIVE_TOPICS, SCENE_TOPICS
from lar_sim_node.io.scene_msgs import MARKERS_TOPIC

LAYOUT = Path(__file__).resolve().parents[4] / "docs" / "foxglove" / "lar.json"

SAMPLES = {  # one message per plotted topic, built as lar simulate --foxglove builds it
    "/lar/truth/platform": rm.pose_cdr(1.0, np.array([0.0, 0.0, 175.0])),
    "/lar/load_cells": rm.joint_state_cdr(1.0, ["tether_1", "tether_2", "tether_3", "leash"],
                                          effort=np.ones(4)),
    "/lar/winch/state": rm.joint_state_cdr(1.0, ["winch_1", "winch_2", "winch_3"] * 50,
                                           position=np.ones(150), velocity=np.ones(150)),
    "/lar/winch/commands": rm.commands_cdr(np.zeros(3)),
    "/lar/wind/platform": rm.vector3_cdr(1.0, np.zeros(3)),
}


def _resolve(msg: object, path: str) -> object:
    for part in re.findall(r"\.?([a-z_]+)(?:\[(\d+)\])?", path):
        msg = getattr(msg, part[0])
        if part[1]:
            msg = msg[int(part[1])]
    return msg


def test_layout_plots_real_fields_and_has_the_3d_map_and_parameter_panels() -> None:
    layout = json.loads(LAYOUT.read_text())
    panels = layout["configById"]
    kinds = {k.split("!")[0] for k in panels}
    assert {"Plot", "3D", "map", "Parameters"} <= kinds
    paths = [p["value"] for k, c in panels.items() if k.startswith("Plot!") for p in c["paths"]]
    assert len(paths) >= 16
    for path in paths:
        topic = next(t for t in LIVE_TOPICS if path.startswith(t + "."))
        ch = {"encoding": "cdr", "schemaEncoding": "ros2msg", "schemaName": LIVE_TOPICS[topic],
              "schema": rm.ros2msg_schema(LIVE_TOPICS[topic]).decode()}
        value = _resolve(decode_cdr(ch, SAMPLES[topic]), path[len(topic) + 1:])
        assert isinstance(value, float | np.floating), path
    # live: the SceneUpdate channel; a replayed bag: the recorder's MarkerArray
    assert set(panels["3D!rig"]["topics"]) <= {*SCENE_TOPICS, MARKERS_TOPIC}
    assert panels["3D!rig"]["followTf"] == "map"
    assert panels["map!drao"]["followTopic"] in SCENE_TOPICS

    def leaves(node: object) -> list[str]:
        return [node] if isinstance(node, str) else leaves(node["first"]) + leaves(node["second"])

    assert sorted(leaves(layout["layout"])) == sorted(panels)
