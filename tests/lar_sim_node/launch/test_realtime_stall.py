"""A realtime plant process stopped for seconds (a loaded machine) and let go again
(real processes): the run completes, the gap is reported, drive samples come back."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lar_sim_node.bench.soak import _nodes
from lar_sim_node.ros.env import fresh_domain_id, graph_env
from lar_sim_node.sim.chunks import load_histories

pytestmark = pytest.mark.ros

LAR = [sys.executable, "-m", "lar_sim_node.cli"]
STOP_S = 3.5  # longer than the door's 2 s and the drives' 0.5 s watchdog


def _started(run_dir: Path, proc: subprocess.Popen[str]) -> bool:
    log = run_dir / "plant.log"
    return proc.poll() is None and log.is_file() and "realtime: " in log.read_text()


def test_a_plant_stopped_for_seconds_gets_its_drive_samples_again(tmp_path: Path) -> None:
    domain = int(os.environ.get("ROS_DOMAIN_ID") or fresh_domain_id())
    env = graph_env(domain)
    env["PYTHONPATH"] = os.pathsep.join(
        p for p in (str(Path(__file__).resolve().parents[3] / "src"),
                    os.environ.get("PYTHONPATH", "")) if p)
    run_dir = tmp_path / "run"
    lar = subprocess.Popen(
        [*LAR, "run", "calm", "--controller", "pid", "--clock", "realtime", "--duration",
         "30", "--json", "--no-plot", "--domain-id", str(domain), "--run-dir", str(run_dir)],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 240.0  # start-up on a loaded machine (not asserted)
        while not _started(run_dir, lar) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert _started(run_dir, lar), "the realtime plant never started"
        time.sleep(8.0)
        plant = _nodes(lar.pid)["plant"]
        os.kill(plant, signal.SIGSTOP)  # the plant gets no CPU, as under heavy load
        time.sleep(STOP_S)
        os.kill(plant, signal.SIGCONT)
        out, err = lar.communicate(timeout=300)
    finally:
        if lar.poll() is None:
            lar.kill()
            lar.communicate()
    assert lar.returncode == 0, err[-3000:]
    summary = json.loads(out)
    assert summary["drive_sample_gaps"] >= 1
    assert summary["drive_sample_age_max_s"] >= STOP_S
    gaps = [w for w in summary["warnings"] if "plant: drive samples" in w]
    assert any("no drive sample newer than" in w for w in gaps), gaps
    assert any("drive samples again" in w for w in gaps), gaps
    # the plant followed the drives after the stall: before, its door dropped every later
    # drive batch (its /clock frozen) and the payout rate stayed the last sample's
    h = load_histories(run_dir)
    tail = h["payout_rate"][h["t"] > h["t"][-1] - 5.0]
    assert len(np.unique(tail[:, 0])) > 100
    assert summary["dropped_messages"].get("plant", {}).get("/lar/winch/state", 0) < 1000
