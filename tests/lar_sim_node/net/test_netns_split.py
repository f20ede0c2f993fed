"""One graph over two hosts by ``lar run --nodes``: plant, GPS and drives in one network
namespace, the controller in another, a switch without multicast between them (static
peers by hostname). Lockstep over the switch equals ``lar simulate`` of the same
scenario, seed and duration; the two hosts share the machine's file system, so this also
runs the domain lock of one graph held by two hosts; nothing leaves on a real interface."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from netns_hosts import NetnsHosts, no_leak

from lar_sim_node.config.loader import load_scenario
from lar_sim_node.sim.chunks import load_histories
from lar_sim_node.sim.loop import run_in_process

pytestmark = pytest.mark.ros

DOMAIN = "48"
TURB = ("wind.speed_mps=6.0", "wind.turbulence_intensity=0.2")


def _host_run(net: NetnsHosts, which: str, peer: str, run_dir: Path, *args: str
              ) -> subprocess.Popen[bytes]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("ROS_")}
    return net.popen(which, [sys.executable, "-m", "lar_sim_node.cli", "run", "calm",
                             "--controller", "pid", "--network", "--peers", peer,
                             "--domain-id", DOMAIN, "--graph-id", "gnetns",
                             "--host-name", f"host-{which}", "--json", "--no-plot",
                             "--run-dir", str(run_dir), *args],
                     env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def test_controller_host_apart_equals_in_process(netns: Callable[..., NetnsHosts],
                                                  tmp_path: Path) -> None:
    T = 10.0
    net = netns(2, multicast=False)
    common = ("--duration", str(T), "--seed", "4", *(a for o in TURB for a in ("--set", o)))
    with no_leak(net) as seen:
        follower = _host_run(net, "b", "host-a", tmp_path / "b", *common,
                             "--nodes", "controller")
        lead = _host_run(net, "a", "host-b", tmp_path / "a", *common,
                         "--nodes", "plant,gps,winch", "--lead")
        lout, lerr = lead.communicate(timeout=600)
        fout, ferr = follower.communicate(timeout=120)
    assert lead.returncode == 0 and follower.returncode == 0, \
        (lerr.decode()[-2000:], ferr.decode()[-2000:])
    ref = run_in_process(load_scenario("calm", list(TURB)), duration=T, controller="pid",
                         seed=4).histories
    g = load_histories(tmp_path / "a")
    assert g is not None and g["t"].shape == ref["t"].shape == (10000,)
    for key in ("platform_position", "tether_tension_top", "payout", "payout_rate"):
        scale = max(float(np.max(np.abs(ref[key]))), 1e-300)
        assert float(np.max(np.abs(g[key] - ref[key]))) / scale <= 1e-9, key
    with np.load(tmp_path / "b" / "controller.npz") as c:
        n = len(ref["commands"])
        np.testing.assert_allclose(c["commands"][:n], ref["commands"], rtol=1e-9, atol=1e-15)
    assert np.abs(ref["commands"]).max() > 1e-3  # the controller across the switch acted
    s, f = json.loads(lout), json.loads(fout)
    print(json.dumps({"rtf": s["rtf"], "wall_s": s["wall_s"]}))  # reported, not asserted
    assert s["warnings"] == [] and f["warnings"] == []  # every tick answered in time
    assert s["hosts"]["host-b"]["roles"] == ["controller"] and f["lead"] is False
    assert s["discovery"] == "static peers [host-b]"
    # the data crossed the switch (not shared memory): each of the 100 lockstep windows
    # needs the controller's command b → a and the window's sensors a → b, and a window
    # waits for the one before, so no frame can carry two windows' messages
    sw = seen["switch"]
    assert sw[f"out_rtps_to_{net.host('a').ip}"] >= 100, sw  # type: ignore[index]
    assert sw[f"out_rtps_to_{net.host('b').ip}"] >= 100, sw  # type: ignore[index]
