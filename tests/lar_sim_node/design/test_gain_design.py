"""The GPS-noise detuning search (gain_design.auto_detune) on two cores finds what the
plain bisection of one core finds."""

from __future__ import annotations

import pytest

from lar_sim_node.design.gain_design import _DETUNE_FACTORS, _probes


def _search(first_ok: int, workers: int) -> tuple[int, int]:
    """(boundary found, rounds) for a monotone predicate "index >= first_ok passes"."""
    lo, hi, rounds = -1, len(_DETUNE_FACTORS), 0
    while hi - lo > 1:
        rounds += 1
        for k in _probes(lo, hi, workers):
            assert lo < k < hi
            if k >= first_ok:
                hi = k
                break
            lo = k
    return hi, rounds


@pytest.mark.parametrize("first_ok", range(len(_DETUNE_FACTORS) + 1))
def test_two_probe_search_finds_the_bisection_boundary_in_fewer_rounds(first_ok: int) -> None:
    one, r1 = _search(first_ok, 1)
    two, r2 = _search(first_ok, 2)
    assert one == two == first_ok
    assert r1 <= 4 and r2 <= 3  # 13 factors: 4 bisection steps, 3 rounds of two probes


def test_one_worker_is_the_plain_bisection() -> None:
    assert _probes(-1, 13, 1) == [6] and _probes(-1, 6, 1) == [2] and _probes(4, 6, 1) == [5]
