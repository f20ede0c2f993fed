"""``lar run --network --peers HOST[,HOST...]``: the peer list is checked before anything
starts, becomes ``ROS_STATIC_PEERS`` of every process, and shows in the summary.

(A whole run with ``--peers`` inside a network namespace is in
``tests/lar_sim_node/net/test_netns_run.py``.)
"""

from __future__ import annotations

import pytest

from lar_sim_node.cli import main
from lar_sim_node.errors import LarConfigError
from lar_sim_node.launch import LaunchOptions, prepare
from lar_sim_node.ros.env import discovery, graph_env, parse_peers


@pytest.mark.parametrize(("text", "peers"), [
    ("198.18.0.2", ("198.18.0.2",)),
    ("198.18.0.2,host-b", ("198.18.0.2", "host-b")),
    (" 198.18.0.2 ; rig-pc2.lab.example ", ("198.18.0.2", "rig-pc2.lab.example")),
    ("host-b,host-b,198.18.0.3", ("host-b", "198.18.0.3")),
    ("PC2", ("PC2",)),
])
def test_good_peer_lists(text: str, peers: tuple[str, ...]) -> None:
    assert parse_peers(text) == peers


@pytest.mark.parametrize(("text", "why"), [
    ("", "an empty entry"),
    ("198.18.0.2,,host-b", "an empty entry"),
    ("1.2.3", "'1.2.3' is not an IPv4 address"),
    ("198.18.0.256", "'198.18.0.256' is not an IPv4 address"),
    ("host_b", "'host_b' is neither an IPv4 address nor a valid hostname"),
    ("-pc2", "neither an IPv4 address nor a valid hostname"),
    ("a..b", "neither an IPv4 address nor a valid hostname"),
    ("x" * 64, "neither an IPv4 address nor a valid hostname"),
    ("fe80::1", "IPv6 peers are not supported"),
    ("198.18.0.2:7400", "without a port"),
])
def test_bad_peer_lists(text: str, why: str) -> None:
    with pytest.raises(ValueError, match=why.replace(".", r"\.").replace("(", r"\(")):
        parse_peers(text)


def test_env_of_a_graph_with_peers() -> None:
    base = {"PATH": "/bin", "ROS_DOMAIN_ID": "64"}
    env = graph_env(64, network=True, peers=("198.18.0.2", "host-b"), base=base)
    assert env["ROS_STATIC_PEERS"] == "198.18.0.2;host-b"
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
    assert discovery(env) == "static peers [198.18.0.2, host-b]"
    kept = graph_env(64, network=True, peers=("host-b",),
                     base={**base, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"})
    assert kept["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"  # the user's range stays
    assert discovery(graph_env(64, network=True, base=base)) == "multicast"
    # a loopback graph drops peers the user's environment may carry
    local = graph_env(64, base={**base, "ROS_STATIC_PEERS": "10.0.0.9"})
    assert "ROS_STATIC_PEERS" not in local and discovery(local) == "localhost"
    with pytest.raises(ValueError, match="network"):
        graph_env(64, peers=("host-b",), base=base)


def test_prepare_refuses_peers_without_network(tmp_path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(LarConfigError, match="add --network"):
        prepare(LaunchOptions("calm", peers=("host-b",), run_dir=tmp_path))
    with pytest.raises(LarConfigError, match="--peers: 'host_b'"):
        prepare(LaunchOptions("calm", network=True, peers=("host_b",), run_dir=tmp_path))


@pytest.mark.parametrize(("argv", "line"), [
    (["--peers", "198.18.0.2"], "lar run: configuration error: --peers needs --network: "
     "static peers are for a graph on the network (without --network every process stays "
     "on loopback); add --network"),
    (["--network", "--peers", "198.18.0.2,1.2.3"], "lar run: configuration error: --peers "
     "must be IPv4 addresses or hostnames separated by commas: '1.2.3' is not an IPv4 "
     "address"),
    (["--network", "--peers", "host b"], "lar run: configuration error: --peers must be "
     "IPv4 addresses or hostnames separated by commas: 'host b' is neither an IPv4 address "
     "nor a valid hostname (letters, digits and '-' in dot-separated labels)"),
])
def test_cli_refuses_bad_peers(argv: list[str], line: str, tmp_path,  # type: ignore[no-untyped-def]
                               capsys: pytest.CaptureFixture[str]) -> None:
    """Exit 2, one line naming the cause, before any process or run folder."""
    run_dir = tmp_path / "run"
    assert main(["run", "calm", "--duration", "1", "--run-dir", str(run_dir), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err == line
    assert not run_dir.exists()
