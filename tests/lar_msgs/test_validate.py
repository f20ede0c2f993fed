"""The checks at the door: clean messages of every checked topic pass, each kind of
malformed message (NaN, inf, wrong length, empty, absurd stamps, bad text) is refused
with a reason, and the counter reports drops rate-limited."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import KeyValue

from lar_msgs import convert as cv
from lar_msgs import topics as tp
from lar_msgs.validate import (
    CLOCK_RESYNC,
    LIMITS,
    MAX_TEXT,
    Door,
    DropCounter,
    Expect,
    MalformedMessageError,
    check,
    checked_topics,
)

NAN = math.nan
N3 = Expect(n_winches=3)


def clean() -> dict[str, object]:
    """One clean message of every checked topic, as the graph's nodes build them."""
    k, n = 50, 3
    u = np.linspace(0.0, 1.0, k * n).reshape(k, n)
    return {
        tp.COMMANDS: cv.commands_to_msg(np.array([0.1, -0.2, 0.0])),
        tp.WINCH_STATE: cv.winch_state_to_msg(0.1, u, 0.01 * u),
        tp.JOINT_STATES: cv.winch_state_to_msg(0.1, u[0], u[0]),
        tp.LOAD_CELLS: cv.load_cells_to_msg(0.1, np.array([900.0, 950.0, 1000.0]), 2100.0),
        tp.GPS_PLATFORM: cv.point_to_msg(0.1, np.array([0.1, 0.2, 175.0])),
        tp.GPS_AEROSTAT: cv.point_to_msg(0.1, np.array([0.5, 0.0, 330.0])),
        tp.LEASH_FORCE: cv.vector3_to_msg(0.1, np.array([1.0, 2.0, 2000.0])),
        tp.TRUTH_BATCH: cv.truth_batch_to_msg(0.01, np.zeros((10, 3)), np.ones((10, 3)),
                                              np.zeros((10, 3))),
        tp.CLOCK: cv.clock_to_msg(0.1),
        tp.GRAPH_READY: cv.string_to_msg("plant"),
        tp.GRAPH_START: cv.string_to_msg("run-1"),
        tp.DIAGNOSTICS: cv.diagnostics_to_msg(0.1, [cv.DiagStatus(
            cv.DiagLevel.WARN, "winch: watchdog", "tripped", "lar_winch", (("a", "b"),))]),
    }


def test_every_decoded_topic_has_a_check_and_clean_messages_pass() -> None:
    msgs = clean()
    assert set(checked_topics()) == set(msgs)
    # every topic a node of the graph subscribes to and decodes
    decoded = {t.name for t in tp.TOPICS if set(t.subscribers) & {"plant", "gps", "winch",
                                                                  "controller", "launcher"}}
    assert decoded <= set(checked_topics())
    for topic, msg in msgs.items():
        check(topic, msg, N3)


def test_without_aerostat_nan_vectors_pass_as_absent() -> None:
    check(tp.GPS_AEROSTAT, cv.point_to_msg(1.0, np.full(3, NAN)), N3)
    check(tp.LEASH_FORCE, cv.vector3_to_msg(1.0, np.full(3, NAN)), N3)
    check(tp.TRUTH_BATCH, cv.truth_batch_to_msg(0.0, np.zeros((2, 3)), np.full((2, 3), NAN),
                                                np.full((2, 3), NAN)), N3)


def _refused(topic: str, msg: object, match: str, expect: Expect = N3,
             now: float = 0.0) -> None:
    with pytest.raises(MalformedMessageError, match=match):
        check(topic, msg, expect, lambda: now)


@pytest.mark.parametrize("values, match", [
    ([NAN, 0.0, 0.0], "not finite"),
    ([math.inf, 0.0, 0.0], "not finite"),
    ([0.1, 0.2], "2 values, expected 3"),
    ([0.1] * 4, "4 values, expected 3"),
    ([], "0 values, expected 3"),
    ([2e3, 0.0, 0.0], "exceeds"),
])
def test_commands_refused(values: list[float], match: str) -> None:
    _refused(tp.COMMANDS, cv.commands_to_msg(np.array(values)), match)


def test_commands_of_any_width_without_expectation_but_never_empty() -> None:
    check(tp.COMMANDS, cv.commands_to_msg(np.zeros(6)), Expect())
    _refused(tp.COMMANDS, cv.commands_to_msg(np.zeros(0)), "empty", Expect())


def test_winch_state_refused() -> None:
    good: Any = clean()[tp.WINCH_STATE]
    bad = cv.winch_state_to_msg(0.1, np.zeros((2, 4)), np.zeros((2, 4)))
    _refused(tp.WINCH_STATE, bad, "winch_1..winch_3")
    nan = cv.winch_state_to_msg(0.1, np.full((2, 3), NAN), np.zeros((2, 3)))
    _refused(tp.WINCH_STATE, nan, "not finite")
    inf = cv.winch_state_to_msg(0.1, np.zeros((2, 3)), np.full((2, 3), -math.inf))
    _refused(tp.WINCH_STATE, inf, "velocity.*not finite")
    short = cv.winch_state_to_msg(0.1, np.zeros((2, 3)), np.zeros((2, 3)))
    short.position = short.position[:-1]
    _refused(tp.WINCH_STATE, short, "6 names, 5 positions")
    empty = cv.winch_state_to_msg(0.1, np.zeros((0, 3)), np.zeros((0, 3)))
    _refused(tp.WINCH_STATE, empty, "empty")
    names = cv.winch_state_to_msg(0.1, np.zeros((1, 3)), np.zeros((1, 3)))
    names.name = ["winch_1", "winch_1", "winch_3"]
    _refused(tp.WINCH_STATE, names, "names")
    good.header.stamp = Time(sec=1_000_000_000)
    _refused(tp.WINCH_STATE, good, "ahead of the node's time")


def test_load_cells_refused() -> None:
    _refused(tp.LOAD_CELLS, cv.load_cells_to_msg(0.1, np.ones(4), 1.0), "tether_1..tether_3")
    _refused(tp.LOAD_CELLS, cv.load_cells_to_msg(0.1, np.array([1.0, NAN, 1.0]), 1.0),
             "not finite")
    _refused(tp.LOAD_CELLS, cv.load_cells_to_msg(0.1, np.ones(3), math.inf), "not finite")
    msg = cv.load_cells_to_msg(0.1, np.ones(3), 1.0)
    msg.effort = [1.0, 1.0]
    _refused(tp.LOAD_CELLS, msg, "2 values, expected 4")
    msg.name, msg.effort = [], []
    _refused(tp.LOAD_CELLS, msg, "names")


def test_fixes_leash_and_truth_refused() -> None:
    _refused(tp.GPS_PLATFORM, cv.point_to_msg(0.1, np.full(3, NAN)), "not finite")
    _refused(tp.GPS_AEROSTAT, cv.point_to_msg(0.1, np.array([0.0, NAN, 1.0])), "not finite")
    _refused(tp.GPS_PLATFORM, cv.point_to_msg(0.1, np.array([0.0, 0.0, 1e9])), "exceeds")
    _refused(tp.LEASH_FORCE, cv.vector3_to_msg(0.1, np.array([math.inf, 0.0, 0.0])),
             "not finite")
    odd = clean()[tp.TRUTH_BATCH]
    odd.poses = odd.poses[:-1]  # type: ignore[attr-defined]
    _refused(tp.TRUTH_BATCH, odd, "pairs")
    empty = clean()[tp.TRUTH_BATCH]
    empty.poses = []  # type: ignore[attr-defined]
    _refused(tp.TRUTH_BATCH, empty, "pairs")
    nan = cv.truth_batch_to_msg(0.0, np.full((2, 3), NAN), np.zeros((2, 3)), np.zeros((2, 3)))
    _refused(tp.TRUTH_BATCH, nan, "platform position.*not finite")


@pytest.mark.parametrize("stamp, match", [
    (Time(sec=-1), "negative"),
    (Time(sec=0, nanosec=1_500_000_000), "nanosec"),
    (Time(sec=3), "ahead"),
    (Time(sec=2_000_000_000), "ahead"),
])
def test_absurd_stamps_refused(stamp: Time, match: str) -> None:
    msg = cv.point_to_msg(0.0, np.zeros(3))
    msg.header.stamp = stamp
    _refused(tp.GPS_PLATFORM, msg, match)


def test_stamp_horizon_follows_the_node_time() -> None:
    msg = cv.point_to_msg(31.0, np.zeros(3))
    _refused(tp.GPS_PLATFORM, msg, "ahead", now=0.0)
    check(tp.GPS_PLATFORM, msg, N3, lambda: 30.0)  # a node that joined at t = 30 s


def test_clock_monotonic_bounded_jumps_first_value_free() -> None:
    door = Door(N3, wall=lambda: 0.0)  # no wall time passes
    assert door.admit(tp.CLOCK, cv.clock_to_msg(30.0))  # joining a running graph
    assert door.admit(tp.CLOCK, cv.clock_to_msg(30.1))
    assert not door.admit(tp.CLOCK, cv.clock_to_msg(30.0))  # back in time
    assert not door.admit(tp.CLOCK, cv.clock_to_msg(1e6))  # jump
    assert door.admit(tp.CLOCK, cv.clock_to_msg(30.2))
    bad = cv.clock_to_msg(0.0)
    bad.clock = Time(sec=31, nanosec=2_000_000_000)
    assert not door.admit(tp.CLOCK, bad)
    assert door.counter.counts() == {tp.CLOCK: 3}
    assert "nanosec" in door.counter.topics[tp.CLOCK].reason
    # the newest accepted /clock is the stamp reference of the data topics
    assert door.admit(tp.GPS_PLATFORM, cv.point_to_msg(31.0, np.zeros(3)))
    assert not door.admit(tp.GPS_PLATFORM, cv.point_to_msg(33.0, np.zeros(3)))


def test_a_pause_of_the_input_extends_the_stamp_horizon_by_its_wall_time() -> None:
    """A node stopped for 3 s of wall time: the drives ran on at real time, and after it
    resumes, newer samples of other topics may come before its /clock is repaired."""
    wall = [100.0]
    door = Door(N3, wall=lambda: wall[0])
    assert door.admit(tp.CLOCK, cv.clock_to_msg(20.0))
    wall[0] += 3.0  # SIGSTOP ... SIGCONT
    assert door.admit(tp.CLOCK, cv.clock_to_msg(20.1))  # the backlog, still stale
    state = cv.winch_state_to_msg(22.502, np.zeros((50, 3)), np.zeros((50, 3)))
    assert door.admit(tp.WINCH_STATE, state)  # 2.4 s ahead: within 2 + 3 s
    far = cv.winch_state_to_msg(25.5, np.zeros((50, 3)), np.zeros((50, 3)))
    assert not door.admit(tp.WINCH_STATE, far)  # more than the pause explains
    assert "4.9 s ahead of the node's time 20.100 s" in door.counter.topics[tp.WINCH_STATE].reason
    assert door.admit(tp.CLOCK, cv.clock_to_msg(24.9))  # a /clock jump the pause explains
    assert not door.admit(tp.CLOCK, cv.clock_to_msg(1e6))
    # once /clock has caught up the horizon is the plain ahead_s again
    assert not door.admit(tp.GPS_PLATFORM, cv.point_to_msg(27.0, np.zeros(3)))
    assert door.admit(tp.GPS_PLATFORM, cv.point_to_msg(26.8, np.zeros(3)))
    # a /clock held back (its writer repairing what the node lost) while the other
    # topics come on: the graph ran on at most at real time meanwhile
    wall[0] += 1.5
    assert door.admit(tp.GPS_PLATFORM, cv.point_to_msg(28.2, np.zeros(3)))
    assert not door.admit(tp.GPS_PLATFORM, cv.point_to_msg(28.6, np.zeros(3)))
    # a steady stream (no pause) gets no extension
    steady = Door(N3, wall=lambda: wall[0])
    assert steady.admit(tp.CLOCK, cv.clock_to_msg(20.0))
    assert not steady.admit(tp.WINCH_STATE, state)
    # no /clock yet: nothing to extend
    fresh = Door(N3, now=lambda: 0.0, wall=lambda: wall[0])
    assert fresh.admit(tp.GPS_PLATFORM, cv.point_to_msg(1.0, np.zeros(3)))
    wall[0] += 1e6
    assert not fresh.admit(tp.GPS_PLATFORM, cv.point_to_msg(3.0, np.zeros(3)))


def test_a_clock_that_moved_on_while_the_node_missed_it_is_followed_again() -> None:
    # a node starved for 4 s: its queue kept only the newest /clock values, 3 s past the
    # last one it accepted; before, every later /clock was dropped and its time froze
    door = Door(N3)
    assert door.admit(tp.CLOCK, cv.clock_to_msg(15.07))
    assert not door.admit(tp.CLOCK, cv.clock_to_msg(18.11))
    assert not door.admit(tp.CLOCK, cv.clock_to_msg(18.12))
    assert not door.admit(tp.GPS_PLATFORM, cv.point_to_msg(18.1, np.zeros(3)))  # still 15.07
    assert door.admit(tp.CLOCK, cv.clock_to_msg(18.13))  # CLOCK_RESYNC values in a row
    assert door.admit(tp.GPS_PLATFORM, cv.point_to_msg(18.1, np.zeros(3)))
    assert door.admit(tp.CLOCK, cv.clock_to_msg(18.14))
    assert door.counter.counts() == {tp.CLOCK: CLOCK_RESYNC - 1, tp.GPS_PLATFORM: 1}
    # a lone value far ahead, or far-ahead values interleaved with the real clock: dropped
    for t in (1e6, 18.15, 1e6 + 1.0, 18.16, 1e6 + 2.0, 18.17):
        assert door.admit(tp.CLOCK, cv.clock_to_msg(t)) == (t < 100.0)
    # values far ahead that do not continue each other are no confirmation either
    assert not any(door.admit(tp.CLOCK, cv.clock_to_msg(t)) for t in (1e6, 2e6, 3e6, 4e6))
    assert door.admit(tp.CLOCK, cv.clock_to_msg(18.2))


def test_text_and_diagnostics_refused() -> None:
    _refused(tp.GRAPH_READY, cv.string_to_msg(""), "empty")
    _refused(tp.GRAPH_START, cv.string_to_msg("x" * (MAX_TEXT + 1)), "characters")
    diag = clean()[tp.DIAGNOSTICS]
    diag.status[0].level = bytes([7])  # type: ignore[attr-defined]
    _refused(tp.DIAGNOSTICS, diag, "level")
    diag = clean()[tp.DIAGNOSTICS]
    diag.status[0].values = [KeyValue(key="k", value="v")] * int(  # type: ignore[attr-defined]
        LIMITS["diag_values"] + 1)
    _refused(tp.DIAGNOSTICS, diag, "values")
    diag = clean()[tp.DIAGNOSTICS]
    diag.status[0].message = "m" * (MAX_TEXT + 1)  # type: ignore[attr-defined]
    _refused(tp.DIAGNOSTICS, diag, "message")


def test_door_wraps_callbacks_and_lets_bugs_through() -> None:
    got: list[object] = []
    dropped: list[str] = []
    door = Door(N3, on_drop=dropped.append)
    cb = door.wrap(tp.COMMANDS, got.append)
    good, bad = cv.commands_to_msg(np.zeros(3)), cv.commands_to_msg(np.zeros(2))
    cb(good)
    cb(bad)
    cb(bad)
    assert got == [good] and dropped == [tp.COMMANDS, tp.COMMANDS]
    assert door.counter.total == 2
    # an error of the callback on a valid message is a bug: it is not counted as input
    def broken(_msg: object) -> None:
        raise ValueError("bug")
    with pytest.raises(ValueError, match="bug"):
        door.wrap(tp.COMMANDS, broken)(good)
    assert door.counter.total == 2
    # unchecked topics pass untouched
    assert door.admit("/some/other", object())


def test_drop_counter_rate_limits_reports() -> None:
    c = DropCounter(period_s=1.0)
    assert not c.due("/t", now=0.0)  # nothing dropped
    c.drop("/t", "r1")
    assert c.due("/t", now=10.0)  # the first drop: at once
    c.drop("/t", "r2")
    assert not c.due("/t", now=10.5)  # within the period
    assert c.due("/t", now=11.1)
    c.drop("/t", "r3")
    c.drop("/u", "r4")
    assert sorted(c.pending(now=11.2)) == ["/t", "/u"]
    assert c.pending(now=11.3) == []
    assert c.counts() == {"/t": 3, "/u": 1} and c.total == 4
    assert c.line("/t") == "dropped 3 malformed messages on /t: r3"
    assert c.line("/u") == "dropped 1 malformed message on /u: r4"


def test_conversions_cannot_fail_after_the_check() -> None:
    """What passed the door converts (the node's callbacks rely on it)."""
    msgs = clean()
    for topic, conv in ((tp.COMMANDS, cv.commands_from_msg),
                        (tp.WINCH_STATE, cv.winch_state_from_msg),
                        (tp.LOAD_CELLS, cv.load_cells_from_msg),
                        (tp.GPS_PLATFORM, cv.point_from_msg),
                        (tp.LEASH_FORCE, cv.vector3_from_msg),
                        (tp.CLOCK, cv.clock_from_msg),
                        (tp.DIAGNOSTICS, cv.diagnostics_from_msg)):
        check(topic, msgs[topic], N3)
        conv(msgs[topic])
    b = cv.winch_state_from_msg(msgs[tp.WINCH_STATE])
    assert b.payout.shape == (50, 3)
