"""Fixtures of the network-namespace tests: ``netns`` makes :class:`NetnsHosts` and
removes them (and any stale namespaces of a crashed earlier run) whatever the outcome."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import pytest
from netns_hosts import NetnsHosts, netns_unavailable, remove_stale


@pytest.fixture(scope="session")
def netns_ok() -> None:
    """Skip (one line) where network namespaces cannot be made; clear stale ones."""
    reason = netns_unavailable()
    if reason is not None:
        pytest.skip(reason)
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
