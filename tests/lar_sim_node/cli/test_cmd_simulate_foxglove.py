"""``lar simulate --foxglove``: a real client receives every topic at its rate and changes
the running PID controller's K_P, which shows in the commands it then receives."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "io" / "live"))
from foxglove_ws import (
    FoxgloveClient,
    command_jitter,
    expected_rates,
    rates,
    set_kp_during_run,
)

from lar_sim_node.io.live.server import LIVE_TOPICS, SCENE_TOPICS

SRC = Path(__file__).resolve().parents[3] / "src"
TOPICS = [*LIVE_TOPICS, *SCENE_TOPICS]


def test_live_view_of_an_in_process_run() -> None:
    env = dict(os.environ, PYTHONPATH=str(SRC))
    proc = subprocess.Popen(
        [sys.executable, "-m", "lar_sim_node.cli", "simulate", "calm", "--controller", "pid",
         "--duration", "6", "--foxglove", "--foxglove-port", "0", "--pace", "3", "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        line = proc.stderr.readline()
        port = int(re.search(r"ws://127\.0\.0\.1:(\d+)", line).group(1))
        c = FoxgloveClient(f"ws://127.0.0.1:{port}")
        back, got, t_set = set_kp_during_run(c, int(3e9), 3.0)  # ×10 Table 5.2's K_P
        c.pump(30.0)  # to the end of the run (the server closes)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    assert json.loads(out)["controller"] == "pid"
    assert back[0]["value"] == 3.0 and got[0]["value"] == 3.0
    want = expected_rates(TOPICS)
    for topic, r in rates(c, TOPICS, int(1e9), int(5e9)).items():
        assert r == pytest.approx(want[topic], rel=0.05), topic
    # the command's tick-to-tick jitter is K_P times the GPS noise (eq. 3.24); ×10 K_P
    # gives several times the jitter (the K_D and integral terms do not change)
    j_before = command_jitter(c, int(1e9), t_set)
    j_after = command_jitter(c, t_set + int(0.5e9), int(1e12))
    assert j_after > 3.0 * j_before, (j_before, j_after)
