"""Host records, the scenario hash and the split checks of a graph over several hosts
(lar_sim_node.launch.hosts; no ROS), and the refusals of ``lar run --nodes``."""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import pytest

from lar_sim_node.cli import main
from lar_sim_node.errors import LarConfigError
from lar_sim_node.launch import LaunchOptions, prepare
from lar_sim_node.launch import hosts as h

A = h.HostRecord("a", "g1", "0123456789abcdef", ("plant", "gps", "winch"), True,
                 "lar_launcher", "/r/a")
B = h.HostRecord("b", "g1", "0123456789abcdef", ("controller",), False, "lar_host_b", "/r/b")


def test_host_text_round_trip_and_nodes_ignore_it() -> None:
    from lar_msgs import handshake as hs

    done = dataclasses.replace(B, state="done", message="x" * 9000)
    text = h.host_text(done)
    assert len(text) <= 4096 and text.startswith("host:b@g1#")
    back = h.parse_host(text)
    assert back == dataclasses.replace(done, message="x" * 500)
    assert h.parse_host(h.host_text(A)) == A
    assert h.parse_host("plant@g1") is None and h.parse_host("host:b@g1#{bad") is None
    _role, gid = hs.parse_ready(text)  # what a node of graph g1 makes of it: not its graph
    assert not hs.accepts("g1", gid)


def test_conflicts_name_both_hosts() -> None:
    assert h.conflict(B, {"a": A, "b": B}) is None
    other = dataclasses.replace(A, scenario_hash="fedcba9876543210")
    why = h.conflict(B, {"a": other})
    assert why is not None and "fedcba9876543210" in why and "0123456789abcdef" in why
    assert "host 'a' (lead: plant, gps, winch)" in why and "host 'b' (controller)" in why
    twice = h.conflict(dataclasses.replace(B, roles=("winch", "controller")), {"a": A})
    assert twice is not None and "winch on two hosts" in twice
    leads = h.conflict(dataclasses.replace(B, lead=True), {"a": A})
    assert leads is not None and "two leads" in leads
    assert h.conflict(B, {"a": dataclasses.replace(other, graph_id="g2")}) is None


def test_missing_names_unplaced_and_unready_roles() -> None:
    roles = ("plant", "gps", "winch", "controller")
    text = h.missing(roles, {"a": A}, ["plant"])
    assert text.startswith("no host runs controller; not ready: gps, winch, controller")
    assert h.missing(roles, {"a": A, "b": B}, roles).startswith("not ready: none")


def test_scenario_hash_follows_every_input() -> None:
    base = h.scenario_hash({"x": 1.0, "source_path": "/a"}, seed=4, clock="lockstep")
    assert base == h.scenario_hash({"x": 1.0, "source_path": "/b"}, seed=4, clock="lockstep")
    assert base != h.scenario_hash({"x": 1.0 + 1e-12}, seed=4, clock="lockstep")
    assert base != h.scenario_hash({"x": 1.0}, seed=5, clock="lockstep")
    assert base != h.scenario_hash({"x": 1.0}, seed=4, clock="realtime")


def test_plan_of_a_split(tmp_path: Path) -> None:
    opts = LaunchOptions("calm", duration=2.0, seed=4, nodes=("controller",), graph_id="gx",
                         domain_id=41, host="b", run_dir=tmp_path / "b")
    plan = prepare(opts)
    assert plan.roles == ("controller",) and plan.remote == ("plant", "gps", "winch")
    assert plan.split and not plan.lead and plan.graph_id == "gx"
    lead = prepare(dataclasses.replace(opts, nodes=("plant", "gps", "winch"), lead=True,
                                       run_dir=tmp_path / "a", host="a"))
    assert lead.scenario_hash == plan.scenario_hash and lead.lead
    other = prepare(dataclasses.replace(opts, seed=5, run_dir=tmp_path / "c"))
    assert other.scenario_hash != plan.scenario_hash
    assert prepare(dataclasses.replace(opts, nodes=None, graph_id=None, host=None,
                                       run_dir=tmp_path / "d")).remote == ()


@pytest.mark.parametrize(("args", "message"), [
    (["--nodes", "controller"], "--nodes needs --graph-id ID"),
    (["--nodes", "controller", "--graph-id", "g1"], "--nodes needs --domain-id N"),
    (["--lead"], "--lead is for a graph over several hosts"),
    (["--nodes", "controller", "--graph-id", "g1", "--domain-id", "41", "--record"],
     "--nodes does not go with --record"),
])
def test_split_refusals(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                        args: list[str], message: str) -> None:
    code = main(["run", "calm", "--duration", "1", "--run-dir", str(tmp_path / "r"), *args])
    err = capsys.readouterr().err
    assert code == 2 and message in err, err


@pytest.mark.parametrize(("args", "message"), [
    (["--nodes", "plant,plant"], "--nodes must be a comma list of plant, gps, winch, "
                                 "controller, each once, got 'plant,plant' (a role named "
                                 "twice)"),
    (["--nodes", "plant,recorder"], "(unknown 'recorder')"),
    (["--graph-id", "12ab"], "--graph-id must be a letter, then"),
    (["--graph-id", "g@1"], "--graph-id must be a letter, then"),
    (["--host-name", "a b"], "--host-name must be letters"),
])
def test_split_option_values(capsys: pytest.CaptureFixture[str], args: list[str],
                             message: str) -> None:
    assert main(["run", "calm", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1, err


def test_nodes_check_is_the_plan_roles() -> None:
    from lar_sim_node.launch.plan import ROLES

    assert h.parse_nodes("controller, plant", ROLES) == ("plant", "controller")
    with pytest.raises(LarConfigError, match="nothing named"):
        h.parse_nodes(" , ", ROLES)


def test_a_follower_on_a_domain_of_another_graph_is_refused(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    """Another graph's lead holds the domain: a follower host of graph gx is refused by
    the lock, before any node starts (exit 2, naming the holder and both graph ids)."""
    from lar_sim_node.ros import domain_lock as dl

    (tmp_path / "xdg").mkdir(mode=0o700)
    monkeypatch.setenv("XDG_RUNTIME_DIR", str(tmp_path / "xdg"))
    with dl.claim_domain(44, "gother"):
        code = main(["run", "calm", "--duration", "1", "--nodes", "controller",
                     "--graph-id", "gx", "--domain-id", "44", "--run-dir",
                     str(tmp_path / "r")])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.strip().splitlines()[-1] == (
        "lar run: configuration error: ROS domain 44 is in use by another graph (pid "
        f"{os.getpid()}, graph gother), not graph gx; pick another --domain-id")
    assert not list((tmp_path / "r").glob("*.log"))  # no node started
