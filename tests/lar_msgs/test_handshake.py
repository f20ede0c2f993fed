"""The handshake's words and peer-counting rule (lar_msgs.handshake, no ROS)."""

from __future__ import annotations

from lar_msgs import handshake as hs


def test_graph_ids_are_fresh_and_never_numbers() -> None:
    ids = {hs.new_graph_id() for _ in range(200)}
    assert len(ids) == 200
    assert all(i[0] == "g" and len(i) == 13 and int(i[1:], 16) >= 0 for i in ids)


def test_ready_text_round_trip_and_bare_role() -> None:
    assert hs.ready_text("plant", "g0123") == "plant@g0123"
    assert hs.parse_ready("plant@g0123") == ("plant", "g0123")
    assert hs.ready_text("recorder") == "recorder"  # no graph: the bare role, as before
    assert hs.parse_ready("recorder") == ("recorder", "")


def test_a_node_of_a_graph_takes_only_its_own_graph() -> None:
    assert hs.accepts("gaaa", "gaaa")
    assert not hs.accepts("gaaa", "gbbb")
    assert not hs.accepts("gaaa", "")  # a bare announcement is no announcement of ours
    assert hs.accepts("", "gbbb") and hs.accepts("", "")  # outside a graph: all


def test_peers_counted_by_node_name_only() -> None:
    # a foreign observer does not stand in for the winch; our node's two /clock
    # subscriptions (its own and its sim-time source's) are one peer
    assert not hs.peers_matched(["ros2cli_echo", "lar_controller"], ["winch", "controller"])
    assert hs.peers_matched(["lar_winch", "lar_winch", "lar_controller", "x"],
                            ["winch", "controller"])
    assert hs.peers_matched([], [])


def test_duplicate_node_names_name_another_graph() -> None:
    names = ["lar_plant", "lar_winch", "lar_winch", "lar_cli_12", "lar_cli_12"]
    assert hs.duplicate_nodes(names, ["plant", "winch", "gps"]) == ["lar_winch"]
    assert hs.duplicate_nodes(["lar_plant"], ["plant"]) == []
