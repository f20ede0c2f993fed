"""Ctrl-C ends ``lar simulate`` and ``lar play`` with exit status 130, data kept."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lar_sim_node.ros.env import fresh_domain_id, graph_env

LAR = [sys.executable, "-m", "lar_sim_node.cli"]


def _interrupt_when(proc: subprocess.Popen[str], ready: Path | None, after_s: float,
                    timeout_s: float = 180.0) -> tuple[str, str]:
    """SIGINT ``proc`` ``after_s`` [s] after ``ready`` exists (or after start)."""
    end = time.perf_counter() + timeout_s
    while ready is not None and not ready.exists():
        assert proc.poll() is None, proc.communicate()[1][-2000:]
        assert time.perf_counter() < end, f"{ready} never appeared"
        time.sleep(0.1)
    time.sleep(after_s)
    assert proc.poll() is None, proc.communicate()[1][-2000:]
    proc.send_signal(signal.SIGINT)
    return proc.communicate(timeout=120)


@pytest.mark.ros
def test_ctrl_c_simulate_and_play_exit_130_and_keep_the_bag(tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader

    bag = tmp_path / "sim_bag"
    sim = subprocess.Popen([*LAR, "simulate", "calm", "--controller", "pid", "--duration",
                            "3000", "--record", str(bag), "--run-dir", str(tmp_path / "r"),
                            "--no-plot"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True, env=graph_env(fresh_domain_id()))
    _out, err = _interrupt_when(sim, bag / "sim_bag.mcap", 4.0)
    assert sim.returncode == 130, err
    assert err.strip().splitlines()[-1] == "lar simulate: interrupted"
    with AnyReader([bag]) as reader:  # finalised: an independent reader sees the messages
        n = sum(1 for _ in reader.messages())
        assert n > 100 and reader.duration > 0
    domain = fresh_domain_id()
    play = subprocess.Popen([*LAR, "play", str(bag), "--rate", "0.05", "--domain-id",
                             str(domain)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=graph_env(domain))
    out, err = _interrupt_when(play, None, 8.0)
    assert play.returncode == 130, err
    assert err.strip().splitlines()[-1] == "lar play: interrupted"
    assert "published" not in out or int(out.split()[1]) < n  # stopped before the end
