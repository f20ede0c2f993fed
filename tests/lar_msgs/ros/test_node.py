"""The door of ``LarNode.sub`` on a real rclpy node: a malformed message is dropped,
counted and reported; a callback's own exception is reported and re-raised; rclpy's
``/clock`` time source is behind the same check."""

from __future__ import annotations

import os
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
import rclpy
from builtin_interfaces.msg import Time
from rclpy.parameter import Parameter

from lar_msgs import convert as cv
from lar_msgs import topics as tp
from lar_msgs.ros.node import LarNode

pytestmark = pytest.mark.ros


@pytest.fixture
def node() -> Iterator[Any]:
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=int(os.environ.get("ROS_DOMAIN_ID") or 0) or None)
    n = LarNode("winch", context=ctx, start_parameter_services=False,
                parameter_overrides=[Parameter("use_sim_time", value=True)])
    n.door.expect.n_winches = 3
    n.reports = []  # what it put on /diagnostics: (level, check, message, values)
    n.diag = lambda t, level, check, message, values=(): n.reports.append(
        (level, check, message, dict(values)))
    try:
        yield n
    finally:
        n.destroy_node()
        rclpy.try_shutdown(context=ctx)


def test_malformed_dropped_counted_reported(node: Any) -> None:
    got: list[Any] = []
    sub = node.sub(tp.COMMANDS, got.append)
    good = cv.commands_to_msg(np.zeros(3))
    sub.callback(cv.commands_to_msg(np.array([np.nan, 0.0, 0.0])))
    sub.callback(cv.commands_to_msg(np.zeros(2)))
    sub.callback(good)
    assert got == [good]
    assert node.door.counter.counts() == {tp.COMMANDS: 2}
    # the first drop reported at once, the second within the second: by the heartbeat
    assert [(r[0], r[1]) for r in node.reports] == [(cv.DiagLevel.WARN, tp.INPUT_CHECK)]
    assert node.reports[0][3] == {"topic": tp.COMMANDS, "dropped": "1",
                                  "reason": "commands: nan is not finite"}
    node._heartbeat()
    (lvl, check, msg, values), (hb_lvl, hb, hb_msg, hb_values) = node.reports[1:]
    assert (lvl, check, values["dropped"]) == (cv.DiagLevel.WARN, tp.INPUT_CHECK, "2")
    assert "2 values, expected 3" in msg
    assert (hb_lvl, hb) == (cv.DiagLevel.WARN, tp.HEARTBEAT_CHECK)
    assert "2 malformed messages dropped" in hb_msg
    assert hb_values["dropped"] == "2" and hb_values[f"dropped {tp.COMMANDS}"] == "2"


def test_a_bug_in_a_callback_is_reported_and_raised(node: Any) -> None:
    def broken(_msg: Any) -> None:
        raise ZeroDivisionError("division by zero")

    sub = node.sub(tp.LOAD_CELLS, broken)
    with pytest.raises(ZeroDivisionError):
        sub.callback(cv.load_cells_to_msg(0.0, np.ones(3), 1.0))
    assert node.door.counter.total == 0  # not counted as input
    (level, check, message, _v), = node.reports
    assert level == cv.DiagLevel.ERROR and check == "callback error"
    assert "ZeroDivisionError in the /lar/load_cells callback" in message


def test_time_source_clock_behind_the_door(node: Any) -> None:
    ts_sub = node._time_source._clock_sub
    bad = cv.clock_to_msg(0.0)
    bad.clock = Time(sec=-1)
    ts_sub.callback(bad)  # rclpy's own callback raised on this and ended the node
    ts_sub.callback(cv.clock_to_msg(3.5))
    assert node.get_clock().now().nanoseconds == 3_500_000_000
    assert node.door.counter.counts() == {tp.CLOCK: 1}
    # a node with its own /clock subscription has one: it also feeds the time source
    seen: list[float] = []
    own = node.sub(tp.CLOCK, lambda m: seen.append(cv.clock_from_msg(m)))
    assert node._time_source._clock_sub is own
    own.callback(cv.clock_to_msg(3.6))
    own.callback(cv.clock_to_msg(1e6))  # a jump: dropped
    assert seen == [pytest.approx(3.6)]
    assert node.get_clock().now().nanoseconds == 3_600_000_000
    assert node.door.counter.counts() == {tp.CLOCK: 2}
