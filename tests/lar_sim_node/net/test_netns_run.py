"""Whole ``lar run --network --peers`` runs inside network namespaces (so that
``--network`` reaches no real network): on one host it completes and every process of the
graph sends discovery to the peer; with the controller on a second host it completes with
the same trajectory; nothing leaves on a real interface."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from netns_hosts import NetnsHosts, no_leak

from lar_sim_node.sim.chunks import load_histories

pytestmark = pytest.mark.ros

DOMAIN = "63"
EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "my_controller.py"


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


def _run_with_controller_on(net: NetnsHosts, where: str, run_dir: Path,
                            domain: str) -> tuple[dict, dict[str, object]]:
    """``lar run calm --controller external`` on host a, ``examples/my_controller.py`` on
    host ``where``; on different hosts each names the other as its static peer (by
    hostname), on the same one the controller has the graph's environment."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("ROS_")}
    with no_leak(net) as seen:
        run = net.popen("a", [sys.executable, "-m", "lar_sim_node.cli", "run", "calm",
                              "--duration", "3", "--network", "--peers", "host-b",
                              "--controller", "external", "--controller-timeout", "300",
                              "--domain-id", domain, "--json", "--no-plot",
                              "--run-dir", str(run_dir)],
                        env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        params = run_dir / "params.yaml"
        while not params.exists() and run.poll() is None:
            time.sleep(0.1)
        ctrl = net.popen(where, [sys.executable, str(EXAMPLE), "--ros-args",
                                 "--params-file", str(params)],
                         env={**env, "ROS_DOMAIN_ID": domain,
                              "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET",
                              "ROS_STATIC_PEERS": "host-b" if where == "a" else "host-a"},
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        out, err = run.communicate(timeout=600)
        ctrl.terminate()
        ctrl.wait(timeout=30)
    assert run.returncode == 0, err.decode()[-3000:]
    return json.loads(out), seen


def test_controller_on_another_host(netns: Callable[..., NetnsHosts], tmp_path: Path) -> None:
    """The field rig's split: the graph on PC a, the controller on PC b (a switch without
    multicast, static peers by hostname). Every tick is answered across the switch (no
    stall warning) and the trajectory is bit for bit that of the same controller on PC a."""
    net = netns(2, multicast=False)
    apart, seen = _run_with_controller_on(net, "b", tmp_path / "apart", "66")
    assert apart["warnings"] == [], apart["warnings"]  # a late tick would warn
    assert apart["discovery"] == "static peers [host-b]"
    assert seen["switch"]["senders_to_198.18.0.1"] >= 1  # type: ignore[index]  # b → a
    together, _ = _run_with_controller_on(net, "a", tmp_path / "together", "67")
    assert together["warnings"] == [], together["warnings"]
    h1, h2 = load_histories(tmp_path / "apart"), load_histories(tmp_path / "together")
    assert h1 is not None and h2 is not None and len(h1["t"]) == 3000
    for key in h1:
        np.testing.assert_array_equal(h1[key], h2[key], err_msg=key)


def test_a_peer_that_does_not_resolve_is_refused(netns: Callable[..., NetnsHosts],
                                                 tmp_path: Path) -> None:
    """Exit 2 naming the host, before any node (rmw_fastrtps would refuse to create every
    node: "Unable to resolve peer"). Inside a namespace: the lookup reaches no real DNS."""
    net = netns(2)
    env = {k: v for k, v in os.environ.items() if not k.startswith("ROS_")}
    run_dir = tmp_path / "run"
    p = net.popen("a", [sys.executable, "-m", "lar_sim_node.cli", "run", "calm", "--network",
                        "--peers", "host-b,nosuchhost", "--domain-id", DOMAIN,
                        "--run-dir", str(run_dir)],
                  env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 2 and out == b""
    assert err.decode().strip() == (
        "lar run: configuration error: --peers: 'nosuchhost' does not resolve to an IPv4 "
        "address on this host (a typo? add it to /etc/hosts or give its address)")
    assert not run_dir.exists()
