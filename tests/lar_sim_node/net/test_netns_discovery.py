"""Real rclpy processes in separate network namespaces (hosts on a private switch, see
``netns_hosts``) find each other over Fast DDS: by multicast discovery, and by static
peers on a switch that drops multicast. No packet of theirs leaves on a real interface.

How "no packet left" is checked: the namespaces have no route out (checked when they are
built, and here by the kernel's own answer for an outside address), and a packet socket in
the machine's namespace (``Sniffer``) watches every real interface for the whole test:
not one RTPS frame, nor one frame from or to 198.18.0.0/15, may show up there. The same
sniffer on the switch's ports must see the RTPS traffic (else it could be blind). The
kernel's ``tx_packets`` of the real interfaces are reported too, but not asserted: the
machine's unrelated traffic moves them, and the traffic of the test is accounted for by
the frames the sniffer classified.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest
from netns_hosts import NetnsHosts, no_leak, remove_stale

pytestmark = pytest.mark.ros

PUBSUB = str(Path(__file__).with_name("pubsub.py"))
DOMAIN = "62"


def _env(**ros: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("ROS_")}
    env.update(ROS_DOMAIN_ID=DOMAIN, RMW_IMPLEMENTATION="rmw_fastrtps_cpp", **ros)
    return env


def test_hosts_are_isolated_and_removed(netns: Callable[..., NetnsHosts]) -> None:
    """Each host has its address, no way out, reaches the others; teardown removes all."""
    net = netns(3)
    names = [h.ns for h in net.hosts] + [net.switch]
    listed = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
    assert all(n in listed for n in names)
    a = net.run("a", ["ip", "-4", "-o", "addr", "show", "dev", "lar0"]).stdout
    assert "198.18.0.1/24" in a
    out = net.run("a", ["ip", "route", "get", "192.0.2.1"])  # any address outside
    assert out.returncode != 0 and "unreachable" in out.stderr.lower(), out
    assert "default" not in net.run("a", ["ip", "route", "show", "table", "all"]).stdout
    assert net.reachable("a", "c") and net.reachable("c", "b")
    assert net.run("b", ["getent", "hosts", "host-c"]).stdout.split()[0] == "198.18.0.3"
    assert not any(n.startswith(("lar0", "p-")) for n in os.listdir("/sys/class/net"))
    net.close()
    listed = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
    assert not any(n in listed for n in names)
    assert not any(Path("/etc/netns", n).exists() for n in names)


def test_link_down_and_up(netns: Callable[..., NetnsHosts]) -> None:
    """Unplugging a host's cable cuts it off from the others until it is plugged back."""
    net = netns(2)
    assert net.reachable("a", "b")
    net.set_link("b", up=False)
    assert not net.reachable("a", "b", timeout=1.0)
    net.set_link("b", up=True)
    assert net.reachable("a", "b", timeout=5.0)


def test_stale_namespaces_of_a_dead_run_are_removed(netns_ok: None) -> None:
    """A namespace of a crashed run (its pid dead) goes; one of a live pid stays."""
    dead = subprocess.Popen(["true"])
    dead.wait()
    stale, live = f"lar-{dead.pid}-0-a", f"lar-{os.getpid()}-999-a"
    for name in (stale, live):
        subprocess.run(["ip", "netns", "add", name], check=True)
    Path("/etc/netns", stale).mkdir(parents=True, exist_ok=True)
    try:
        gone = remove_stale()
        listed = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
        assert stale in gone and stale not in listed and not Path("/etc/netns", stale).exists()
        assert live in listed
    finally:
        for name in (stale, live):
            subprocess.run(["ip", "netns", "delete", name], capture_output=True)


def _pubsub(net: NetnsHosts, pub_env: dict[str, str],
            subs: dict[str, dict[str, str]], want: int, wait_s: float) -> dict[str, dict]:
    """A talker on host a, a listener on each host of ``subs``; their JSON lines."""
    listeners = {h: net.popen(h, [sys.executable, PUBSUB, "sub", str(want), str(wait_s)],
                              env=e, stdout=subprocess.PIPE) for h, e in subs.items()}
    talker = net.popen("a", [sys.executable, PUBSUB, "pub", str(wait_s + 5)], env=pub_env,
                       stdout=subprocess.PIPE)
    out = {h: json.loads(p.communicate(timeout=wait_s + 60)[0]) for h, p in listeners.items()}
    talker.terminate()
    talker.wait(timeout=30)
    return out


def test_multicast_discovery_across_hosts(netns: Callable[..., NetnsHosts]) -> None:
    """SUBNET discovery (multicast) between two hosts: the messages arrive."""
    net = netns(2, multicast=True)
    env = _env(ROS_AUTOMATIC_DISCOVERY_RANGE="SUBNET")
    with no_leak(net) as seen:
        got = _pubsub(net, env, {"b": env}, want=40, wait_s=30.0)
        seen["ports"] = net.port_counters()
    assert got["b"]["received"] == 40, got
    assert seen["switch"].get("out_dds_multicast", 0) > 0  # type: ignore[attr-defined]


def test_static_peers_without_multicast(netns: Callable[..., NetnsHosts]) -> None:
    """A switch that drops multicast: a and b, each naming the other as static peer
    (b by hostname), talk; c, with no peers and named by nobody, hears nothing."""
    net = netns(3, multicast=False)
    a, b = net.host("a"), net.host("b")
    subnet = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"}
    with no_leak(net) as seen:
        got = _pubsub(net, _env(**subnet, ROS_STATIC_PEERS=b.ip),
                      {"b": _env(**subnet, ROS_STATIC_PEERS=a.hostname), "c": _env(**subnet)},
                      want=40, wait_s=20.0)
    assert got["b"]["received"] == 40, got
    assert got["c"]["received"] == 0, got
    sw = seen["switch"]
    assert sw.get("in_dds_multicast", 0) > 0 and sw.get("out_dds_multicast", 0) == 0, sw  # type: ignore[attr-defined]


def test_one_side_naming_the_other_suffices(netns: Callable[..., NetnsHosts]) -> None:
    """No multicast: the talker on a names b only; b (SUBNET, no peers) hears it, and so
    does c (LOCALHOST with a as its peer), which a does not name: the tutorial's table of
    ranges and peers for different hosts, measured. c sends no multicast at all."""
    net = netns(3, multicast=False)
    with no_leak(net) as seen:
        got = _pubsub(net, _env(ROS_AUTOMATIC_DISCOVERY_RANGE="SUBNET",
                                ROS_STATIC_PEERS=net.host("b").ip),
                      {"b": _env(ROS_AUTOMATIC_DISCOVERY_RANGE="SUBNET"),
                       "c": _env(ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
                                 ROS_STATIC_PEERS=net.host("a").ip)},
                      want=40, wait_s=60.0)
    assert got["b"]["received"] == 40 and got["c"]["received"] == 40, got
    sw = seen["switch"]  # SUBNET announces by multicast too, LOCALHOST only to its peers
    assert sw.get("p-b:in_dds_multicast", 0) > 0, sw  # type: ignore[attr-defined]
    assert sw.get("p-c:in_dds_multicast", 0) == 0, sw  # type: ignore[attr-defined]
    assert sw.get("p-c:in_rtps_to_198.18.0.1", 0) > 0, sw  # type: ignore[attr-defined]
