"""The drives' command authority without DDS: one registered controller, the rest dropped."""

from __future__ import annotations

from lar_sim_node.sim.authority import RELOOK_EVERY, CommandAuthority, Endpoint

CTRL, CTRL2, ROGUE = b"\x01" * 16, b"\x02" * 16, b"\x03" * 16


class Graph:
    """The publishers of the commands topic, as a node's graph cache lists them."""

    def __init__(self, *eps: Endpoint) -> None:
        self.eps = list(eps)
        self.lookups = 0

    def __call__(self) -> list[Endpoint]:
        self.lookups += 1
        return list(self.eps)


def test_the_controller_registers_and_a_rogue_is_dropped_and_reported_once() -> None:
    g = Graph(Endpoint("/lar_controller", CTRL), Endpoint("/rogue", ROGUE))
    a = CommandAuthority()
    a.announce()
    v = a.decide(CTRL, g)
    assert v.accepted and v.registered and a.master == CTRL
    assert a.decide(CTRL, g).accepted and g.lookups == 1  # no graph lookup once known
    first = a.decide(ROGUE, g)
    assert not first.accepted and first.first and first.fatal and first.node == "/rogue"
    assert "node '/rogue' ignored" in a.message(first)
    later = [a.decide(ROGUE, g) for _ in range(99)]
    assert not any(v.accepted or v.first for v in later) and a.dropped == 100
    assert g.lookups == 2  # one lookup per new publisher
    assert a.decide(CTRL, g).accepted  # the controller is still obeyed


def test_a_respawned_controller_registers_once_it_announces() -> None:
    g = Graph(Endpoint("/lar_controller", CTRL))
    a = CommandAuthority()
    assert a.decide(CTRL, g).registered  # nothing registered yet: the first one is
    # the controller is killed; its endpoint may linger in the graph (DDS lease)
    g.eps.append(Endpoint("/lar_controller", CTRL2))
    early = a.decide(CTRL2, g)  # before its announcement: a second instance, held off
    assert not early.accepted and early.first and not early.fatal
    assert "second '/lar_controller'" in a.message(early)
    a.announce()  # the respawned node announced the controller role
    v = a.decide(CTRL2, g)
    assert v.accepted and v.registered and a.master == CTRL2 and a.registrations == 2
    assert not a.decide(CTRL, g).accepted  # the old one is no master any more


def test_a_controller_registers_when_the_old_one_left_the_graph() -> None:
    g = Graph(Endpoint("/lar_controller", CTRL))
    a = CommandAuthority()
    a.decide(CTRL, g)
    g.eps = [Endpoint("/lar_controller", CTRL2)]  # the old endpoint is gone
    assert a.decide(CTRL2, g).registered


def test_a_publisher_the_graph_does_not_list_is_dropped_but_not_fatal() -> None:
    g = Graph(Endpoint("/lar_controller", CTRL))
    a = CommandAuthority()
    a.decide(CTRL, g)
    v = a.decide(ROGUE, g)  # its discovery has not reached the graph yet
    assert not v.accepted and v.first and not v.fatal and v.node == "?"
    assert not a.decide(ROGUE, g).first  # reported once
    g.eps.append(Endpoint("/rogue", ROGUE))
    n = g.lookups
    for _ in range(RELOOK_EVERY - 2):  # not looked up on every command
        assert a.decide(ROGUE, g).node == "?"
    assert g.lookups == n
    v = a.decide(ROGUE, g)  # decided again, now with its name
    assert v.node == "/rogue" and v.fatal and not v.accepted
    assert not a.decide(None, g).accepted  # no identity at all: never obeyed


def test_a_rogue_never_registers_even_before_the_controller() -> None:
    g = Graph(Endpoint("/rogue", ROGUE), Endpoint("/lar_controller", CTRL))
    a = CommandAuthority()
    a.announce()
    assert not a.decide(ROGUE, g).accepted and a.master is None
    assert a.decide(CTRL, g).registered
