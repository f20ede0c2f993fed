"""The lockstep tick rule of ``lar_msgs.ros.lockstep.LockstepTicks`` on real messages."""

from __future__ import annotations

import numpy as np
import pytest

from lar_msgs import convert as cv
from lar_msgs import topics as tp
from lar_msgs.ros.lockstep import LockstepTicks


def _cells(t: float) -> object:
    return cv.load_cells_to_msg(t, np.array([1.0, 2.0, 3.0]), 4.0)


def test_ticks_pair_by_stamp_not_by_arrival() -> None:
    ticks = LockstepTicks(10.0, (tp.GPS_PLATFORM, tp.WINCH_STATE))
    ticks.put(tp.GPS_PLATFORM, cv.point_to_msg(0.1, np.array([1.0, 2.0, 175.0])))
    assert list(ticks.due()) == []  # the load cells announce the tick
    ticks.put(tp.LOAD_CELLS, _cells(0.1))
    assert list(ticks.due()) == []  # the drive sample at 0.1 s is still missing
    # batch of 50 samples from 0.002 s to 0.100 s: the last one is the tick's
    rows = np.arange(50 * 3, dtype=float).reshape(50, 3)
    ticks.put(tp.WINCH_STATE, cv.winch_state_to_msg(0.002, rows, -rows))
    (t, got), = ticks.due()
    assert t == pytest.approx(0.1)
    assert got is not None and got[tp.GPS_PLATFORM].tolist() == [1.0, 2.0, 175.0]
    np.testing.assert_array_equal(got[tp.WINCH_STATE][0], rows[-1])
    np.testing.assert_array_equal(got[tp.LOAD_CELLS][0], [1.0, 2.0, 3.0])
    assert list(ticks.due()) == []  # each tick once


def test_holding_ticks_before_the_first_released_fix() -> None:
    # with GPS latency a tick uses a fix 0.2 s old: none exists yet for t = 0.1 and 0.2 s
    ticks = LockstepTicks(10.0, fix_lag_s=0.2)
    due = []
    for t in (0.1, 0.2, 0.3):  # the plant reaches t_{m+1} only once tick m is answered
        ticks.put(tp.LOAD_CELLS, _cells(t))
        due += [(round(t, 3), got) for t, got in ticks.due()]
    assert due == [(0.1, None), (0.2, None)]
    ticks.put(tp.GPS_PLATFORM, cv.point_to_msg(0.1, np.zeros(3)))
    (t, got), = ticks.due()
    assert t == pytest.approx(0.3) and got is not None


def test_a_late_node_joins_at_the_newest_tick() -> None:
    ticks = LockstepTicks(10.0)
    ticks.put(tp.LOAD_CELLS, _cells(4.2))
    ticks.put(tp.GPS_PLATFORM, cv.point_to_msg(4.2, np.ones(3)))
    (t, got), = ticks.due()
    assert t == pytest.approx(4.2) and got is not None


def test_ticks_the_plant_is_past_are_skipped_even_when_complete() -> None:
    # the controller stalled while the drives ran on: its backlog holds the complete
    # inputs of tick 1, but the load cells of 0.3 s say the plant is past ticks 1 and 2
    ticks = LockstepTicks(10.0)
    for t in (0.1, 0.2, 0.3):
        ticks.put(tp.GPS_PLATFORM, cv.point_to_msg(t, np.full(3, t)))
        ticks.put(tp.LOAD_CELLS, _cells(t))
    (t, got), = ticks.due()
    assert t == pytest.approx(0.3) and got is not None and got[tp.GPS_PLATFORM][0] == 0.3


def test_command_is_stamped_with_its_tick() -> None:
    ticks = LockstepTicks(10.0)
    msg = ticks.command(0.3, [0.1, -0.1, 0.0])
    assert cv.command_tick(msg) == 3 and cv.commands_from_msg(msg).tolist() == [0.1, -0.1, 0.0]
    assert [d.label for d in msg.layout.dim] == ["winch", "tick=3"]
    assert cv.command_tick(cv.commands_to_msg(np.zeros(3))) is None  # unstamped


def test_unknown_input_is_refused() -> None:
    with pytest.raises(ValueError, match="not a tick input"):
        LockstepTicks(10.0, ("/lar/truth/platform",))


def test_malformed_inputs_are_dropped_and_counted() -> None:
    ticks = LockstepTicks(10.0, (tp.GPS_PLATFORM, tp.WINCH_STATE), n_winches=3)
    assert ticks.put(tp.LOAD_CELLS, _cells(0.1))
    assert not ticks.put(tp.GPS_PLATFORM, cv.point_to_msg(0.1, np.array([np.nan, 0, 0])))
    assert not ticks.put(tp.LOAD_CELLS, cv.load_cells_to_msg(0.2, np.ones(4), 1.0))
    assert not ticks.put(tp.LOAD_CELLS, _cells(1e6))  # would make the ticks skip ahead
    assert not ticks.put(tp.WINCH_STATE, cv.winch_state_to_msg(0.1, np.zeros((2, 2)),
                                                               np.zeros((2, 2))))
    assert ticks.door.counter.counts() == {tp.GPS_PLATFORM: 1, tp.LOAD_CELLS: 2,
                                           tp.WINCH_STATE: 1}
    assert ticks.put(tp.GPS_PLATFORM, cv.point_to_msg(0.1, np.ones(3)))
    assert ticks.put(tp.WINCH_STATE, cv.winch_state_to_msg(0.1, np.ones((1, 3)),
                                                           np.zeros((1, 3))))
    (t, got), = ticks.due()
    assert t == pytest.approx(0.1) and got is not None
    np.testing.assert_array_equal(got[tp.GPS_PLATFORM], np.ones(3))
