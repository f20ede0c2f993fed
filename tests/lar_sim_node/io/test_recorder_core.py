"""Recorder logic without ROS: topic selection, log-time policy, launcher command line."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

from lar_sim_node.errors import LarConfigError
from lar_sim_node.io.recorder import (
    DEFAULT_PATTERNS,
    Stamper,
    StampPolicy,
    TopicFilter,
    recorder_command,
)


def test_default_selection_is_lar_clock_and_diagnostics() -> None:
    f = TopicFilter.from_args(None)
    assert f.patterns == DEFAULT_PATTERNS
    for topic in ("/lar/gps/platform", "/lar/winch/state", "/clock", "/diagnostics"):
        assert f.matches(topic), topic
    for topic in ("/rosout", "/parameter_events", "/larx", "/clock2"):
        assert not f.matches(topic), topic
    known = dict(f.known_topics())
    assert known["/lar/gps/platform"] == "geometry_msgs/msg/PointStamped"
    assert known["/clock"] == "rosgraph_msgs/msg/Clock"


def test_topics_argument_patterns_and_types() -> None:
    f = TopicFilter.from_args(["/lar/gps/*,/clock", "/x/y:std_msgs/msg/String"])
    assert f.patterns == ("/lar/gps/*", "/clock", "/x/y")
    assert f.matches("/lar/gps/aerostat") and not f.matches("/lar/load_cells")
    assert f.matches("/x/y")
    known = f.known_topics()
    assert known[0] == ("/x/y", "std_msgs/msg/String")
    assert ("/lar/gps/platform", "geometry_msgs/msg/PointStamped") in known
    with pytest.raises(LarConfigError, match=r"names must start with '/'.*got lar/x"):
        TopicFilter.from_args(["lar/x"])
    with pytest.raises(LarConfigError, match=r"got /a:String"):
        TopicFilter.from_args(["/a:String"])


def test_auto_stamps_with_latest_sim_time_and_holds_before_clock() -> None:
    s = Stamper(StampPolicy.AUTO, clock_recorded=True, hold_s=10.0)
    assert s.undecided and s.stamp(123) is None  # held until /clock is known
    s.on_clock(5_000)
    assert not s.undecided and s.mode is StampPolicy.SIM
    assert s.stamp(999_999) == 5_000
    s.on_clock(4_000)  # an older clock never moves the log time backwards
    assert s.stamp(1) == 5_000
    s.on_clock(6_000)
    assert s.stamp(1) == 6_000


def test_auto_falls_back_to_receive_time_without_clock() -> None:
    s = Stamper(StampPolicy.AUTO, clock_recorded=True, hold_s=0.01)
    assert s.stamp(10) is None
    time.sleep(0.02)
    assert s.stamp(11) == 11 and s.mode is StampPolicy.RECEIVE
    assert Stamper(StampPolicy.AUTO, clock_recorded=False).stamp(7) == 7
    r = Stamper(StampPolicy.RECEIVE)
    r.on_clock(100)
    assert r.stamp(42) == 42
    w = Stamper(StampPolicy.AUTO, clock_recorded=True, hold_s=0.05)
    assert w.stamp(1) is None
    for _ in range(4):  # a /clock publisher exists: keep holding past hold_s
        time.sleep(0.02)
        w.keep_waiting()
        assert w.stamp(2) is None
    w.on_clock(77)
    assert w.stamp(3) == 77
    sim = Stamper(StampPolicy.SIM, hold_s=0.0)
    assert sim.stamp(3) is None  # SIM never falls back


def test_header_stamp_read_from_cdr() -> None:
    from lar_sim_node.io.bag import default_typestore, serialize
    from lar_sim_node.io.recorder import has_header, header_stamp_ns

    ts = default_typestore()
    T = ts.types
    msg = T["geometry_msgs/msg/Vector3Stamped"](
        T["std_msgs/msg/Header"](T["builtin_interfaces/msg/Time"](12, 345), "lar_world"),
        T["geometry_msgs/msg/Vector3"](1.0, 2.0, 3.0),
    )
    assert header_stamp_ns(serialize(msg, "geometry_msgs/msg/Vector3Stamped")) == 12_000_000_345
    big = bytes(ts.serialize_cdr(msg, "geometry_msgs/msg/Vector3Stamped", little_endian=False))
    assert header_stamp_ns(big) == 12_000_000_345
    assert has_header("sensor_msgs/msg/JointState") and has_header("geometry_msgs/msg/PoseStamped")
    assert not has_header("rosgraph_msgs/msg/Clock") and not has_header("std_msgs/msg/String")
    assert not has_header("no_such/msg/Type")


def test_recorder_command_for_the_launcher(tmp_path: Path) -> None:
    cmd = recorder_command(
        tmp_path / "bag",
        topics=["/lar/*", "/clock"],
        storage="sqlite3",
        duration_s=2,
        stats_file=tmp_path / "s.json",
        flush_period_s=0.5,
    )
    assert cmd[:4] == [sys.executable, "-m", "lar_sim_node.nodes.recorder_node",
                       str(tmp_path / "bag")]
    joined = " ".join(cmd)
    assert "--topics /lar/* /clock --storage sqlite3 --stamp auto --duration 2.0" in joined
    assert f"--stats {tmp_path / 's.json'} --flush-period 0.5 --node-name lar_recorder" in joined
    from lar_sim_node.io.recording import parse_recorder_args as _parse

    args = _parse(cmd[3:])
    assert args.out == tmp_path / "bag" and args.topics == ["/lar/*", "/clock"]
    assert args.storage == "sqlite3" and args.duration == 2.0 and args.flush_period == 0.5


def test_bag_gaps_counts_missing_samples(tmp_path: Path) -> None:
    import numpy as np

    from lar_sim_node.io.bag import BagWriter, default_typestore, serialize
    from lar_sim_node.io.recorder import bag_gaps

    ts = default_typestore()
    T = ts.types

    def header(t_ns: int) -> object:
        return T["std_msgs/msg/Header"](T["builtin_interfaces/msg/Time"](*divmod(t_ns, 10**9)), "")

    with BagWriter(tmp_path / "bag") as w:
        for i in [*range(0, 50), *range(53, 100)]:  # 100 Hz truth, 3 samples lost
            t = 10_000_000 * i
            pose = T["geometry_msgs/msg/PoseStamped"](
                header(t),
                T["geometry_msgs/msg/Pose"](
                    T["geometry_msgs/msg/Point"](0.0, 0.0, 0.0),
                    T["geometry_msgs/msg/Quaternion"](0.0, 0.0, 0.0, 1.0),
                ),
            )
            msgtype = "geometry_msgs/msg/PoseStamped"
            w.write("/lar/truth/platform", msgtype, t, serialize(pose, msgtype))
        for k in range(5):  # winch batches of 50 samples at 500 Hz, one batch missing
            if k == 3:
                continue
            t0 = 100_000_000 * k
            names = ["winch_1", "winch_2", "winch_3"] * 50
            js = T["sensor_msgs/msg/JointState"](
                header(t0), names, np.zeros(150), np.zeros(150), np.zeros(0)
            )
            msgtype = "sensor_msgs/msg/JointState"
            w.write("/lar/winch/state", msgtype, t0, serialize(js, msgtype))
    assert bag_gaps(tmp_path / "bag") == {"/lar/truth/platform": 3, "/lar/winch/state": 50}


def _clock_cdr(t_ns: int) -> bytes:
    from lar_sim_node.io.bag import default_typestore, serialize

    T = default_typestore().types
    stamp = T["builtin_interfaces/msg/Time"](t_ns // 10**9, t_ns % 10**9)
    return serialize(T["rosgraph_msgs/msg/Clock"](stamp), "rosgraph_msgs/msg/Clock")


def _point_cdr(t_ns: int) -> bytes:
    from lar_sim_node.io.bag import default_typestore, serialize

    T = default_typestore().types
    header = T["std_msgs/msg/Header"](
        T["builtin_interfaces/msg/Time"](t_ns // 10**9, t_ns % 10**9), "lar_world")
    msg = T["geometry_msgs/msg/PointStamped"](header, T["geometry_msgs/msg/Point"](1.0, 2.0, 3.0))
    return serialize(msg, "geometry_msgs/msg/PointStamped")


def test_header_policy_stamps_by_header_clock_and_send_time(tmp_path: Path) -> None:
    """HEADER: header stamps as they are, /clock at its value, a header-less message at
    the last /clock *sent* before it, even when the recorder takes a later /clock first."""
    from lar_sim_node.io.bag import BagWriter, read_messages
    from lar_sim_node.io.recording import Recording

    POINT, CLOCK, STRING = ("geometry_msgs/msg/PointStamped", "rosgraph_msgs/msg/Clock",
                            "std_msgs/msg/String")
    from lar_sim_node.io.bag import default_typestore, serialize

    ts = default_typestore()
    cmd = serialize(ts.types[STRING]("cmd"), STRING)
    rec = Recording(BagWriter(tmp_path / "bag").open(), TopicFilter(), StampPolicy.HEADER)
    rec.add_topic("/lar/gps/platform", POINT, [])
    rec.add_topic("/clock", CLOCK, [])
    rec.add_topic("/lar/x", STRING, [])
    rec.on_message("/lar/x", STRING, cmd, receive_ns=10**18, source_ns=1)  # before any clock
    assert rec.held == 1
    rec.on_message("/clock", CLOCK, _clock_cdr(0), 10**18, source_ns=2)
    for k in range(1, 11):  # ten 100 Hz samples of one 100 ms window
        rec.on_message("/lar/gps/platform", POINT, _point_cdr(k * 10_000_000), 10**18, 10 + k)
    # the command of tick 0.1 s is sent (source 31) after /clock 0.1 (source 30), but the
    # recorder takes /clock 0.2 (source 40) and the next window's sample first
    rec.on_message("/clock", CLOCK, _clock_cdr(100_000_000), 10**18, source_ns=30)
    rec.on_message("/clock", CLOCK, _clock_cdr(200_000_000), 10**18, source_ns=40)
    rec.on_message("/lar/gps/platform", POINT, _point_cdr(210_000_000), 10**18, 41)
    rec.on_message("/lar/x", STRING, cmd, 10**18, source_ns=31)
    rec.on_message("/lar/x", STRING, cmd, 10**18, source_ns=45)  # after the last clock
    assert rec.held == 1  # waits for a later /clock
    rec.finish()
    got = [(m.topic, m.t_ns) for m in read_messages(tmp_path / "bag")]
    gps = [t for topic, t in got if topic == "/lar/gps/platform"]
    assert gps == [k * 10_000_000 for k in range(1, 11)] + [210_000_000]  # distinct
    assert [t for topic, t in got if topic == "/clock"] == [0, 100_000_000, 200_000_000]
    assert [t for topic, t in got if topic == "/lar/x"] == [0, 100_000_000, 200_000_000]


def test_header_policy_never_falls_back_to_wall_time() -> None:
    """A cold run: the plant compiles for longer than AUTO's hold before its first /clock;
    HEADER keeps holding (sim time from the first message), AUTO would use the wall clock."""
    s = Stamper(StampPolicy.HEADER, clock_recorded=True, hold_s=0.0)
    assert s.stamp(1) is None
    time.sleep(0.02)
    assert s.stamp(2) is None and s.mode is StampPolicy.SIM
    s.on_clock(1_000_000)
    assert s.stamp(3) == 1_000_000
    auto = Stamper(StampPolicy.AUTO, clock_recorded=True, hold_s=0.0)
    assert auto.stamp(1) is None
    time.sleep(0.02)
    assert auto.stamp(7) == 7  # the fallback HEADER must not take


def test_header_policy_bag_closed_before_any_clock_has_no_wall_stamp(tmp_path: Path) -> None:
    """A lockstep run whose /clock never came (the plant died compiling): what the recorder
    held is written at sim time 0, never at its wall-clock receive time."""
    from lar_sim_node.io.bag import BagWriter, default_typestore, read_messages, serialize
    from lar_sim_node.io.recording import Recording

    STRING = "std_msgs/msg/String"
    cdr = serialize(default_typestore().types[STRING]("ready"), STRING)
    rec = Recording(BagWriter(tmp_path / "bag").open(), TopicFilter(), StampPolicy.HEADER)
    rec.add_topic("/lar/x", STRING, [])
    rec.add_topic("/lar/y", STRING, [])
    wall = time.time_ns()
    rec.on_message("/lar/x", STRING, cdr, receive_ns=wall, source_ns=wall - 5)
    rec.on_message("/lar/y", STRING, cdr, receive_ns=wall)  # no send time either
    rec.finish()
    assert sorted((m.topic, m.t_ns) for m in read_messages(tmp_path / "bag")) == [
        ("/lar/x", 0), ("/lar/y", 0)]


def test_recorder_command_passes_the_metadata_file(tmp_path: Path) -> None:
    from lar_sim_node.io.recording import parse_recorder_args

    cmd = recorder_command(tmp_path / "bag", stamp="header", metadata_file=tmp_path / "p.json")
    args = parse_recorder_args(cmd[3:])
    assert args.stamp == "header" and args.metadata == tmp_path / "p.json"


@pytest.mark.parametrize("policy", [StampPolicy.HEADER, StampPolicy.AUTO])
def test_malformed_stamps_are_recorded_at_the_sim_time_and_counted(
        tmp_path: Path, policy: StampPolicy) -> None:
    """A negative /clock or header stamp would not fit the bag's log time, one far ahead
    would wreck its timing: both recorded as received, at the sim time known, counted;
    a truth batch the scene cannot read is recorded without its scene."""
    from lar_sim_node.io.bag import BagWriter, default_typestore, read_messages, serialize
    from lar_sim_node.io.recording import Recording

    POINT, CLOCK, BATCH = ("geometry_msgs/msg/PointStamped", "rosgraph_msgs/msg/Clock",
                           "geometry_msgs/msg/PoseArray")
    T = default_typestore().types
    pose = T["geometry_msgs/msg/Pose"](T["geometry_msgs/msg/Point"](0.0, 0.0, 0.0),
                                       T["geometry_msgs/msg/Quaternion"](0.0, 0.0, 0.0, 1.0))
    odd = serialize(T[BATCH](T["std_msgs/msg/Header"](T["builtin_interfaces/msg/Time"](0, 0),
                                                      "lar_world"), [pose]), BATCH)
    rec = Recording(BagWriter(tmp_path / "bag").open(), TopicFilter(), policy,
                    winches=[0.0] * 9)
    for topic, kind in (("/lar/gps/platform", POINT), ("/clock", CLOCK),
                        ("/lar/truth/batch", BATCH)):
        rec.add_topic(topic, kind, [])
    rec.on_message("/clock", CLOCK, _clock_cdr(1_000_000_000), 10**18)
    rec.on_message("/clock", CLOCK, _clock_cdr(-10**9), 10**18)  # negative
    rec.on_message("/clock", CLOCK, _clock_cdr(10**18), 10**18)  # 1e9 s ahead
    rec.on_message("/lar/gps/platform", POINT, _point_cdr(-5 * 10**9), 10**18)
    rec.on_message("/lar/gps/platform", POINT, _point_cdr(2 * 10**18), 10**18)
    rec.on_message("/lar/truth/batch", BATCH, odd, 10**18)
    rec.on_message("/clock", CLOCK, _clock_cdr(1_100_000_000), 10**18)
    rec.on_message("/lar/gps/platform", POINT, _point_cdr(1_050_000_000), 10**18)
    rec.finish()
    got = [(m.topic, m.t_ns) for m in read_messages(tmp_path / "bag")]
    assert sorted(t for t, _ in got) == ["/clock"] * 4 + ["/lar/gps/platform"] * 3 + \
        ["/lar/truth/batch"]  # everything recorded, no scene from the odd batch
    assert all(0 <= t <= 1_100_000_000 for _, t in got), got
    counts = rec.malformed.counts()
    assert counts["/lar/truth/batch"] == 1 and "pairs" in rec.malformed_line("/lar/truth/batch")
    if policy is StampPolicy.HEADER:  # header stamps are log times only in HEADER
        assert counts["/clock"] == 2 and counts["/lar/gps/platform"] == 2
        assert [t for topic, t in got if topic == "/lar/gps/platform"] == \
            [1_000_000_000, 1_000_000_000, 1_050_000_000]
    else:
        assert counts["/clock"] == 2


def test_header_policy_keeps_a_bounded_clock_table(tmp_path: Path) -> None:
    # an hour of 100 Hz /clock would be 360 000 send times; only the last 10 s are kept
    # (and any a held message still needs), and late messages still get their sim time
    from lar_sim_node.io import recording
    from lar_sim_node.io.bag import BagWriter, default_typestore, read_messages, serialize
    from lar_sim_node.io.recording import Recording

    CLOCK, STRING = "rosgraph_msgs/msg/Clock", "std_msgs/msg/String"
    rec = Recording(BagWriter(tmp_path / "bag").open(), TopicFilter(), StampPolicy.HEADER)
    rec.add_topic("/clock", CLOCK, [])
    rec.add_topic("/lar/x", STRING, [])
    cmd = serialize(default_typestore().types[STRING]("go"), STRING)
    step = 10_000_000  # 10 ms of send time and of sim time per /clock
    rec.on_message("/lar/x", STRING, cmd, 10**18, source_ns=5 * step + 1)  # held early
    for k in range(6000):  # 60 s
        rec.on_message("/clock", CLOCK, _clock_cdr(k * step), 10**18, source_ns=k * step)
    n_keep = recording.CLOCK_KEEP_NS // step
    assert len(rec._clock_src) <= recording._PRUNE_AT + 1
    assert len(rec._clock_src) == len(rec._clock_sim) >= n_keep
    late = 5999 * step - 5 * 10**9 + 3  # sent 5 s before the newest /clock
    rec.on_message("/lar/x", STRING, cmd, 10**18, source_ns=late)
    rec.on_message("/clock", CLOCK, _clock_cdr(6000 * step), 10**18, source_ns=6000 * step)
    rec.finish()
    got = [m.t_ns for m in read_messages(tmp_path / "bag") if m.topic == "/lar/x"]
    assert got == [5 * step, (5999 - 500) * step]
