"""The bridge core's reading of truth poses straight from CDR bytes, and the live view's
bad input (a busy port) as a one-line user error."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lar_sim_node.io.bag.storage import default_typestore
from lar_sim_node.io.live import ros2msg as rm
from lar_sim_node.io.live.bridge import pose_from_cdr

SRC = Path(__file__).resolve().parents[4] / "src"


@pytest.mark.parametrize("frame_id", ["lar_world", "", "abc", "a" * 8])
def test_pose_read_from_bytes_matches_the_typestore(frame_id: str) -> None:
    data = rm.pose_cdr(12.345, np.array([1.5, -2.0, 175.25]), np.array([0.1, 0.2, 0.3]),
                       frame_id=frame_id)
    t, p, q = pose_from_cdr(data)
    m = default_typestore().deserialize_cdr(data, "geometry_msgs/msg/PoseStamped")
    assert t == m.header.stamp.sec * 10**9 + m.header.stamp.nanosec == 12_345_000_000
    assert list(p) == [1.5, -2.0, 175.25]
    o = m.pose.orientation
    assert list(q) == [o.x, o.y, o.z, o.w]


def test_busy_port_is_a_user_error() -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        r = subprocess.run([sys.executable, "-m", "lar_sim_node.cli", "simulate", "calm",
                            "--duration", "1", "--foxglove", "--foxglove-port", str(port)],
                           capture_output=True, text=True, timeout=120,
                           env=dict(os.environ, PYTHONPATH=str(SRC)))
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and f"cannot listen on 127.0.0.1:{port}" in lines[0]
