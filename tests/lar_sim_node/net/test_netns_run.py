"""A whole ``lar run --network --peers`` inside one network namespace (so that
``--network`` reaches no real network): it completes, every process of the graph sends
discovery to the peer, and nothing leaves on a real interface."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest
from netns_hosts import NetnsHosts, no_leak

pytestmark = pytest.mark.ros

DOMAIN = "63"


def test_lar_run_with_static_peers_in_a_namespace(netns: Callable[..., NetnsHosts],
                                                  tmp_path: Path) -> None:
    net = netns(2, multicast=False)  # a switch without multicast: peers or nothing
    peer = net.host("b").ip
    env = {k: v for k, v in os.environ.items() if not k.startswith("ROS_")}
    run_dir = tmp_path / "run"
    with no_leak(net) as seen:
        p = net.popen("a", [sys.executable, "-m", "lar_sim_node.cli", "run", "calm",
                            "--duration", "2", "--network", "--peers", peer,
                            "--domain-id", DOMAIN, "--json", "--no-plot",
                            "--run-dir", str(run_dir)],
                      env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        out, err = p.communicate(timeout=600)
    assert p.returncode == 0, err.decode()[-3000:]
    summary = json.loads(out)
    assert summary["discovery"] == f"static peers [{peer}]"
    assert summary["domain_id"] == DOMAIN
    assert summary["exit_codes"] == {"plant": 0, "gps": 0, "winch": 0, "controller": 0}
    assert summary["duration_s"] == pytest.approx(2.0)
    # every participant (4 nodes + the launcher) announced itself to the peer: the
    # peer list reached every process, not just one
    assert seen["switch"][f"senders_to_{peer}"] >= 5, seen  # type: ignore[index]
