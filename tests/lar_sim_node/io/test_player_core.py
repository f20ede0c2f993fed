"""Player logic without ROS: schedule with rate, offset, topic selection and clock."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from lar_sim_node.errors import LarConfigError
from lar_sim_node.io.bag import BagWriter, default_typestore, serialize
from lar_sim_node.io.player import PlaybackOptions, clock_cdr, player_command, schedule


@pytest.fixture
def bag(tmp_path: Path) -> Path:
    ts = default_typestore()
    T = ts.types
    with BagWriter(tmp_path / "bag") as w:
        for i in range(10):
            t = 3_000_000_000 + i * 100_000_000  # 0.1 s apart
            w.write("/clock", "rosgraph_msgs/msg/Clock", t, clock_cdr(t))
            s = serialize(T["std_msgs/msg/String"](f"m{i}"), "std_msgs/msg/String")
            w.write("/lar/text", "std_msgs/msg/String", t + 1, s)
    return tmp_path / "bag"


def test_schedule_follows_log_times(bag: Path) -> None:
    items = list(schedule(bag, PlaybackOptions()))
    assert len(items) == 20
    assert items[0].wall_offset == 0.0
    text = [i for i in items if i.message.topic == "/lar/text"]
    assert [round(i.wall_offset, 9) for i in text] == [round(0.1 * k + 1e-9, 9) for k in range(10)]


def test_rate_offset_topics_and_clock_master(bag: Path) -> None:
    opts = PlaybackOptions(rate=2.0, start_offset=0.25, topics=("/lar/text",))
    items = list(schedule(bag, opts))
    assert [i.message.topic for i in items] == ["/lar/text"] * 7  # 0.3 .. 0.9 s
    assert items[0].wall_offset == pytest.approx((0.3 + 1e-9 - 0.25) / 2)
    assert items[-1].wall_offset == pytest.approx((0.9 + 1e-9 - 0.25) / 2)
    master = list(schedule(bag, PlaybackOptions(clock=True)))
    assert {i.message.topic for i in master} == {"/lar/text"}  # recorded /clock dropped


def test_clock_cdr_decodes() -> None:
    ts = default_typestore()
    msg = ts.deserialize_cdr(clock_cdr(12_345_678_901), "rosgraph_msgs/msg/Clock")
    assert (msg.clock.sec, msg.clock.nanosec) == (12, 345_678_901)
    assert len(clock_cdr(1)) % 4 == 0


def test_bad_options_and_topics(bag: Path) -> None:
    with pytest.raises(LarConfigError, match=r"--rate must be > 0, got -1"):
        PlaybackOptions(rate=-1)
    with pytest.raises(LarConfigError, match=r"--start-offset must be >= 0 s, got -0.5"):
        PlaybackOptions(start_offset=-0.5)
    with pytest.raises(LarConfigError, match=r"no topic /lar/nope in .* \(has /clock, /lar/text\)"):
        list(schedule(bag, PlaybackOptions(topics=("/lar/nope",))))


def test_player_command(bag: Path) -> None:
    cmd = player_command(bag, rate=0.5, topics=["/lar/text"], clock=True, wait_subscribers_s=3)
    assert cmd[:4] == [sys.executable, "-m", "lar_sim_node.nodes.player_node", str(bag)]
    from lar_sim_node.io.player import parse_player_args as _parse

    args = _parse(cmd[3:])
    assert args.rate == 0.5 and args.clock and args.topics == ["/lar/text"]
    assert args.wait_for_subscribers == 3.0
