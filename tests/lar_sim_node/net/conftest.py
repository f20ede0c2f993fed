"""Fixtures of the network-namespace tests: ``netns`` makes :class:`NetnsHosts` and
removes them (and any stale namespaces of a crashed earlier run) whatever the outcome."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator

import pytest
from netns_hosts import NetnsHosts, netns_unavailable, remove_stale

#: ``LAR_NO_NETNS=1`` leaves these tests out of the collection (a machine where namespaces
#: cannot be made: not root, or no ``ip netns``); otherwise they must run.
collect_ignore_glob = ["test_*.py"] if os.environ.get("LAR_NO_NETNS") == "1" else []


@pytest.fixture(scope="session")
def netns_ok() -> None:
    """Fail (one line, with the way out) where network namespaces cannot be made; clear
    stale ones."""
    reason = netns_unavailable()
    if reason is not None:
        pytest.fail(f"{reason}: these tests need root and iproute2's `ip netns`; set "
                    "LAR_NO_NETNS=1 to leave them out", pytrace=False)
    remove_stale()


@pytest.fixture
def netns(netns_ok: None) -> Iterator[Callable[..., NetnsHosts]]:
    """``netns(n=2, multicast=False)`` → :class:`NetnsHosts`, torn down after the test."""
    made: list[NetnsHosts] = []

    def make(n: int = 2, multicast: bool = False) -> NetnsHosts:
        made.append(NetnsHosts(n, multicast=multicast))
        return made[-1]

    yield make
    for net in made:
        net.close()
