"""Recorder and player as real node processes over Fast DDS on loopback.

Every test runs its processes with ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, a
``ROS_DOMAIN_ID`` of its own and topic names unique to the test, so concurrent runs on
the machine cannot leak into each other's bags. Handshakes, not sleeps: publishers wait
until the recorder's subscription matched, the player waits for subscribers, and every
publisher waits until all its messages were acknowledged.
"""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import textwrap
import time
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from lar_sim_node.io.bag import (
    BagCorruptError,
    BagWriter,
    bag_info,
    default_typestore,
    read_messages,
    serialize,
)
from lar_sim_node.io.player import player_command
from lar_sim_node.io.recorder import recorder_command

pytestmark = pytest.mark.ros

LAR = str(Path(sys.executable).parent / "lar")

PUBLISHER = textwrap.dedent(
    """
    import sys, time
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from geometry_msgs.msg import PointStamped
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import String
    prefix, n, period = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    with_clock = sys.argv[4] == "1"
    rclpy.init()
    node = rclpy.create_node("test_pub_" + prefix.replace("/", "_").strip("_"))
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    pubs = [node.create_publisher(PointStamped, prefix + "/points", qos),
            node.create_publisher(String, prefix + "/text", qos)]
    if with_clock:
        pubs.append(node.create_publisher(Clock, "/clock", QoSProfile(depth=100)))
    ready = []
    latched = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_subscription(String, "/lar/graph/ready", lambda m: ready.append(m.data), latched)
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    deadline = time.monotonic() + 20
    # both sides of every match: our writers see the recorder, the recorder saw our writers
    while not all(p.get_subscription_count() for p in pubs) or "recorder" not in ready:
        ex.spin_once(timeout_sec=0.01)
        if time.monotonic() > deadline:
            print("no subscriber", flush=True)
            sys.exit(3)
    print("matched", flush=True)
    for i in range(n):
        if with_clock:
            c = Clock()
            c.clock.sec, c.clock.nanosec = divmod(1_000_000 * (i + 1000), 1_000_000_000)
            pubs[2].publish(c)
        m = PointStamped()
        m.header.stamp.sec, m.header.stamp.nanosec = 5, i
        m.header.frame_id = "lar_world"
        m.point.x, m.point.y, m.point.z = float(i), -1.5, 175.0
        pubs[0].publish(m)
        if i % 4 == 0:
            pubs[1].publish(String(data=f"text {i}"))
        if period:
            time.sleep(period)
    for p in pubs:
        p.wait_for_all_acked(rclpy.duration.Duration(seconds=5))
    print("done", flush=True)
    rclpy.shutdown()
    """
)


@pytest.fixture
def ros_env() -> dict[str, str]:
    env = dict(os.environ)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["ROS_DOMAIN_ID"] = str(random.Random(uuid.uuid4().int).randint(1, 100))
    env.setdefault("PYTHONUNBUFFERED", "1")
    return env


@pytest.fixture
def prefix() -> str:
    return f"/lar/t{uuid.uuid4().hex[:10]}"


class Procs:
    """Processes started by a test; every one is stopped at the end."""

    def __init__(self) -> None:
        self.procs: list[subprocess.Popen[str]] = []

    def start(self, cmd: list[str], env: dict[str, str]) -> subprocess.Popen[str]:
        p = subprocess.Popen(
            cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        self.procs.append(p)
        return p

    def stop_all(self) -> None:
        for p in self.procs:
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
                try:
                    p.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()


@pytest.fixture
def procs() -> Iterator[Procs]:
    ps = Procs()
    yield ps
    ps.stop_all()


def expect_line(p: subprocess.Popen[str], text: str) -> None:
    assert p.stdout is not None
    line = p.stdout.readline().strip()
    if line != text:
        _, err = p.communicate(timeout=5)
        pytest.fail(f"expected {text!r}, got {line!r}; stderr: {err[-2000:]}")


def stop(p: subprocess.Popen[str]) -> tuple[str, str]:
    """SIGINT (the recorder finalises its bag), then wait."""
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=15)
    assert p.returncode == 0, err
    return out, err


def publisher_cmd(prefix: str, n: int, period: float = 0.0, clock: bool = False) -> list[str]:
    return [sys.executable, "-c", PUBLISHER, prefix, str(n), repr(period), "1" if clock else "0"]


def test_recorded_bag_reads_the_same_with_rosbags_and_mcap(
    tmp_path: Path, ros_env: dict[str, str], prefix: str, procs: Procs
) -> None:
    """Record a real publisher (with /clock): two readers agree; log times are sim times."""
    bag, stats = tmp_path / "bag", tmp_path / "stats.json"
    topics = [f"{prefix}/points:geometry_msgs/msg/PointStamped", f"{prefix}/*", "/clock"]
    wait = [f"{prefix}/points", f"{prefix}/text", "/clock"]
    rec = procs.start(
        recorder_command(bag, topics=topics, stats_file=stats, wait_publishers=wait), ros_env
    )
    pub = procs.start(publisher_cmd(prefix, 400, clock=True), ros_env)
    expect_line(pub, "matched")
    expect_line(pub, "done")
    stop(rec)

    info = bag_info(bag)
    counts = {t.topic: t.count for t in info.topics}
    assert counts == {f"{prefix}/points": 400, f"{prefix}/text": 100, "/clock": 400}
    assert json.loads(stats.read_text())["total"] == 900
    ts = default_typestore()
    via_rosbags = [
        ts.deserialize_cdr(m.data, m.msgtype) for m in read_messages(bag, [f"{prefix}/points"])
    ]
    assert [m.point.x for m in via_rosbags] == [float(i) for i in range(400)]
    assert {m.header.frame_id for m in via_rosbags} == {"lar_world"}
    with (bag / "bag.mcap").open("rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        decoded = list(reader.iter_decoded_messages())
    via_mcap = [d for _, ch, _, d in decoded if ch.topic == f"{prefix}/points"]
    assert [m.point.x for m in via_mcap] == [m.point.x for m in via_rosbags]
    assert [m.header.stamp.nanosec for m in via_mcap] == list(range(400))
    texts = sorted(d.data for _, ch, _, d in decoded if ch.topic == f"{prefix}/text")
    assert texts == sorted(f"text {i}" for i in range(0, 400, 4))
    raw_rosbags = sorted((m.topic, m.t_ns, m.data) for m in read_messages(bag))
    raw_mcap = sorted((ch.topic, m.log_time, m.data) for _, ch, m, _ in decoded)
    assert raw_rosbags == raw_mcap

    # log time = latest sim time seen on /clock (StampPolicy.AUTO), never decreasing
    clocks_ns = {1_000_000 * (i + 1000) for i in range(400)}
    msgs = list(read_messages(bag))
    assert {m.t_ns for m in msgs} <= clocks_ns
    assert [m.t_ns for m in msgs] == sorted(m.t_ns for m in msgs)
    assert max(m.t_ns for m in msgs) == 1_000_000 * 1399


def _make_bag(path: Path, prefix: str, n: int = 300) -> list[tuple[str, int, bytes]]:
    ts = default_typestore()
    T = ts.types
    out = []
    with BagWriter(path) as w:
        for i in range(n):
            t = 2_000_000_000 + i * 1_000_000
            msg = T["geometry_msgs/msg/PointStamped"](
                T["std_msgs/msg/Header"](T["builtin_interfaces/msg/Time"](2, i), "lar_world"),
                T["geometry_msgs/msg/Point"](float(i), 0.5, -0.25),
            )
            data = serialize(msg, "geometry_msgs/msg/PointStamped")
            w.write(f"{prefix}/points", "geometry_msgs/msg/PointStamped", t, data)
            out.append((f"{prefix}/points", t, data))
            if i % 3 == 0:
                s = serialize(T["std_msgs/msg/String"](f"s{i}"), "std_msgs/msg/String")
                w.write(f"{prefix}/text", "std_msgs/msg/String", t, s)
                out.append((f"{prefix}/text", t, s))
    return out


def test_play_then_record_is_identical(
    tmp_path: Path, ros_env: dict[str, str], prefix: str, procs: Procs
) -> None:
    original = _make_bag(tmp_path / "orig", prefix)
    topics = [
        f"{prefix}/points:geometry_msgs/msg/PointStamped",
        f"{prefix}/text:std_msgs/msg/String",
        "/clock",
    ]
    wait = [f"{prefix}/points", f"{prefix}/text", "/clock"]
    rec = procs.start(
        recorder_command(tmp_path / "copy", topics=topics, wait_publishers=wait), ros_env
    )
    play = procs.start(
        player_command(tmp_path / "orig", clock=True, wait_for_ready=["recorder"]), ros_env
    )
    out, err = play.communicate(timeout=30)
    assert play.returncode == 0, err
    assert "published 400 messages" in out
    stop(rec)
    copy = list(read_messages(tmp_path / "copy"))
    for topic in (f"{prefix}/points", f"{prefix}/text"):
        want = [d for t, _, d in original if t == topic]
        got = [m.data for m in copy if m.topic == topic]
        assert got == want, topic  # same bytes, same order, none lost
    # the player was the /clock master: the copy is stamped with the original bag times
    original_times = {t for _, t, _ in original}
    clocks = [m for m in copy if m.topic == "/clock"]
    assert clocks and {m.t_ns for m in copy} <= original_times
    duration = bag_info(tmp_path / "copy").duration_s
    assert 0.29 <= duration <= 0.3 + 1e-9


def test_play_rate_and_start_offset(
    tmp_path: Path, ros_env: dict[str, str], prefix: str, procs: Procs
) -> None:
    _make_bag(tmp_path / "orig", prefix, n=400)
    rec = procs.start(
        recorder_command(
            tmp_path / "copy",
            topics=[f"{prefix}/points:geometry_msgs/msg/PointStamped"],
            stamp="header",
            wait_publishers=[f"{prefix}/points"],
        ),
        ros_env,
    )
    cmd = [LAR, "play", str(tmp_path / "orig"), "--rate", "2", "--start-offset", "0.1"]
    play = procs.start(
        [*cmd, "--topics", f"{prefix}/points", "--wait-for-ready", "recorder"], ros_env
    )
    out, err = play.communicate(timeout=30)
    assert play.returncode == 0, err
    stop(rec)
    ts = default_typestore()
    copy = list(read_messages(tmp_path / "copy"))
    xs = [ts.deserialize_cdr(m.data, m.msgtype).point.x for m in copy]
    assert xs == [float(i) for i in range(100, 400)]  # first 0.1 s skipped, text not played
    assert [m.t_ns for m in copy] == [2_000_000_000 + i for i in range(100, 400)]  # header
    # paced by the log times: (0.399 - 0.1) s of bag at rate 2
    wall = float(out.split(" in ")[-1].split()[0])
    assert 0.1495 - 1e-3 <= wall < 0.5


def test_sigkill_leaves_a_bag_readable_after_repair(
    tmp_path: Path, ros_env: dict[str, str], prefix: str, procs: Procs
) -> None:
    bag = tmp_path / "bag"
    rec = procs.start(
        recorder_command(
            bag,
            topics=[f"{prefix}/*"],
            flush_period_s=0.1,
            stamp="receive",
            wait_publishers=[f"{prefix}/points", f"{prefix}/text"],
        ),
        ros_env,
    )
    pub = procs.start(publisher_cmd(prefix, 4000, period=0.001), ros_env)
    expect_line(pub, "matched")
    mcap = bag / "bag.mcap"
    deadline = time.monotonic() + 10
    while (not mcap.exists() or mcap.stat().st_size < 20_000) and pub.poll() is None:
        assert time.monotonic() < deadline, "recorder wrote nothing"
        time.sleep(0.02)
    rec.send_signal(signal.SIGKILL)
    rec.wait(timeout=5)
    assert rec.returncode == -signal.SIGKILL
    with pytest.raises(BagCorruptError, match=r"no metadata\.yaml .*lar bag repair"):
        bag_info(bag)
    out = subprocess.run(
        [LAR, "bag", "repair", str(bag)], capture_output=True, text=True, check=False
    )
    assert out.returncode == 0, out.stderr
    assert "rebuilt MCAP summary and metadata.yaml" in out.stdout
    ts = default_typestore()
    xs = [
        ts.deserialize_cdr(m.data, m.msgtype).point.x
        for m in read_messages(bag, [f"{prefix}/points"])
    ]
    assert len(xs) > 50
    assert xs == [float(i) for i in range(len(xs))]  # a gap-free prefix of what was sent
    with mcap.open("rb") as fh:
        summary = make_reader(fh).get_summary()
    assert summary is not None and summary.statistics is not None
    assert summary.statistics.message_count == bag_info(bag).message_count


def test_cli_errors_before_ros_starts(
    tmp_path: Path, prefix: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """Bad output paths, topics and options are one-line errors (in-process CLI)."""
    from lar_sim_node.cli import main

    (tmp_path / "exists").mkdir()
    assert main(["record", str(tmp_path / "exists"), "--duration", "1"]) == 2  # a user error
    assert "exists already; give a new folder name" in capsys.readouterr().err
    assert main(["record", str(tmp_path / "b"), "--topics", "lar/x"]) == 2
    assert "names must start with '/' and types" in capsys.readouterr().err
    assert main(["record", str(tmp_path / "b"), "--topics", "/lar/x:String"]) == 2
    assert "/lar/x:String" in capsys.readouterr().err
    assert not (tmp_path / "b").exists()
    _make_bag(tmp_path / "orig", prefix, n=3)
    assert main(["play", str(tmp_path / "orig"), "--topics", "/lar/none"]) == 2
    assert "no topic /lar/none in" in capsys.readouterr().err
    assert main(["play", str(tmp_path / "orig"), "--rate", "0"]) == 2
    assert "--rate must be finite and > 0, got 0.0" in capsys.readouterr().err
    assert main(["play", str(tmp_path / "missing")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_bench_record_floods_without_loss() -> None:
    """The `lar bench record` measurement: a flooding publisher, nothing dropped."""
    from lar_sim_node.bench.record import bench_record

    result = bench_record(3000)
    assert result["published"] == 3000 and result["dropped"] == 0
    assert result["recorder_rate"] > 0 and result["publish_rate"] > 0
