"""Bag files without ROS: writing, two independent readers, kill/full-disk repair, errors."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from lar_sim_node.io.bagio import (
    BagCorruptError,
    BagError,
    BagExistsError,
    BagPathError,
    BagWriter,
    StorageFormat,
    bag_info,
    default_typestore,
    read_messages,
    repair_bag,
)

POINT = "geometry_msgs/msg/PointStamped"
STRING = "std_msgs/msg/String"


def point_cdr(i: int) -> bytes:
    ts = default_typestore()
    T = ts.types
    msg = T[POINT](
        T["std_msgs/msg/Header"](T["builtin_interfaces/msg/Time"](i, 500), "world"),
        T["geometry_msgs/msg/Point"](float(i), 2.0, -3.5),
    )
    return bytes(ts.serialize_cdr(msg, POINT))


def string_cdr(text: str) -> bytes:
    ts = default_typestore()
    return bytes(ts.serialize_cdr(ts.types[STRING](text), STRING))


def write_sample(path: Path, storage: StorageFormat, n: int = 300) -> list[tuple[str, int, bytes]]:
    """Write n point messages and n//3 strings interleaved; return what was written."""
    written: list[tuple[str, int, bytes]] = []
    with BagWriter(path, storage=storage) as w:
        for i in range(n):
            t = 1_000_000_000 + i * 1_000_000
            w.write("/lar/gps/platform", POINT, t, point_cdr(i))
            written.append(("/lar/gps/platform", t, point_cdr(i)))
            if i % 3 == 0:
                w.write("/diagnostics_test", STRING, t + 1, string_cdr(f"m{i}"))
                written.append(("/diagnostics_test", t + 1, string_cdr(f"m{i}")))
    return written


@pytest.mark.parametrize("storage", [*StorageFormat])
def test_written_messages_read_back_identical(tmp_path: Path, storage: StorageFormat) -> None:
    bag = tmp_path / "bag"
    written = write_sample(bag, storage)
    got = [(m.topic, m.t_ns, m.data) for m in read_messages(bag)]
    assert sorted(got) == sorted(written)
    info = bag_info(bag)
    assert info.storage == storage.value
    assert info.message_count == len(written) == 400
    by_topic = {t.topic: t for t in info.topics}
    assert by_topic["/lar/gps/platform"].count == 300
    assert by_topic["/lar/gps/platform"].msgtype == POINT
    assert by_topic["/lar/gps/platform"].rate_hz == pytest.approx(1000.0)
    assert by_topic["/diagnostics_test"].count == 100
    assert info.duration_s == pytest.approx(0.299, abs=1e-6)
    assert not (bag / ".lar_reserve").exists()
    assert (bag / "metadata.yaml").is_file()
    only = list(read_messages(bag, topics=["/diagnostics_test"]))
    assert len(only) == 100 and {m.msgtype for m in only} == {STRING}


def test_mcap_library_reads_the_same_messages(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    written = write_sample(bag, StorageFormat.MCAP)
    with (bag / "bag.mcap").open("rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        assert summary.statistics.message_count == len(written)
        decoded = list(reader.iter_decoded_messages())
    points = [d for _, ch, _, d in decoded if ch.topic == "/lar/gps/platform"]
    assert [p.point.x for p in points] == [float(i) for i in range(300)]
    assert points[7].header.frame_id == "world" and points[7].header.stamp.sec == 7
    raw = sorted((ch.topic, m.log_time, m.data) for _, ch, m, _ in decoded)
    assert raw == sorted(written)


def test_existing_output_folder_is_refused(tmp_path: Path) -> None:
    (tmp_path / "bag").mkdir()
    with pytest.raises(BagExistsError, match=r"bag .*bag exists already; not overwriting"):
        BagWriter(tmp_path / "bag").open()


def test_unwritable_path_is_a_clear_error(tmp_path: Path) -> None:
    blocker = tmp_path / "plain_file"
    blocker.write_text("x")
    with pytest.raises(BagPathError, match=r"cannot create folder .*plain_file"):
        BagWriter(blocker / "sub" / "bag").open()


def test_missing_metadata_and_garbage_are_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(BagPathError, match="does not exist"):
        bag_info(tmp_path / "nothing")
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "bag.mcap").write_bytes(b"this is not an mcap file at all")
    with pytest.raises(BagCorruptError, match=r"no metadata.yaml .*lar bag repair"):
        bag_info(bag)
    with pytest.raises(BagCorruptError, match="not an MCAP file"):
        repair_bag(bag)
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(BagCorruptError, match=r"holds no .mcap or .db3 storage file"):
        repair_bag(empty)


def test_truncated_bag_with_metadata_is_a_clear_error(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    with BagWriter(bag, flush_period_s=0.0) as w:  # one chunk per message
        for i in range(400):
            w.write("/lar/gps/platform", POINT, 10**9 + i, point_cdr(i))
    data = (bag / "bag.mcap").read_bytes()
    (bag / "bag.mcap").write_bytes(data[: len(data) // 2])  # e.g. a partial copy
    with pytest.raises(BagCorruptError, match=r"bag .* is unreadable: .*try `lar bag repair"):
        list(read_messages(bag))
    report = repair_bag(bag)
    assert 0 < report.messages < 400 and report.rebuilt_summary and report.rebuilt_metadata
    assert len(list(read_messages(bag))) == report.messages
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: [not, a, mapping]\n")
    with pytest.raises(BagCorruptError, match=r"is unreadable"):
        bag_info(bag)


def test_repair_refuses_a_bag_that_is_being_written(tmp_path: Path) -> None:
    w = BagWriter(tmp_path / "live", flush_period_s=0.0).open()
    w.write("/lar/gps/platform", POINT, 1, point_cdr(1))
    with pytest.raises(BagError, match=r"is being written by a running recorder; stop it first"):
        repair_bag(tmp_path / "live")
    w.write("/lar/gps/platform", POINT, 2, point_cdr(2))
    w.close()
    assert [m.t_ns for m in read_messages(tmp_path / "live")] == [1, 2]


def test_truncated_mcap_is_repaired_at_any_cut(tmp_path: Path) -> None:
    """Cut a closed bag's file at many points: repair keeps every complete chunk."""
    src = tmp_path / "src"
    with BagWriter(src, flush_period_s=0.0) as w:  # one chunk per message
        for i in range(60):
            w.write("/lar/gps/platform", POINT, 10**9 + i, point_cdr(i))
    data = (src / "src.mcap").read_bytes()
    previous = 0
    for cut in range(8, len(data) - 200, 331):
        bag = tmp_path / f"cut{cut}"
        bag.mkdir()
        (bag / f"cut{cut}.mcap").write_bytes(data[:cut])
        report = repair_bag(bag)
        msgs = list(read_messages(bag))
        assert report.messages == len(msgs) >= previous
        assert [m.data for m in msgs] == [point_cdr(i) for i in range(len(msgs))]
        previous = len(msgs)
        shutil.rmtree(bag)
    assert previous >= 55


KILL_SCRIPT = textwrap.dedent(
    """
    import os, signal, sys, time
    sys.path.insert(0, {tests!r})
    from test_recorder_bagio import point_cdr
    from lar_sim_node.io.bagio import BagWriter, StorageFormat
    w = BagWriter(sys.argv[1], storage=StorageFormat(sys.argv[2]), flush_period_s=0.02).open()
    for i in range(100000):
        w.write("/lar/gps/platform", "geometry_msgs/msg/PointStamped", 10**9 + i, point_cdr(i))
        if i == 500:
            time.sleep(0.03)
        if i == 501:
            print("flushed", flush=True)
        if i > 501:
            time.sleep(0.0002)
    """
)


@pytest.mark.parametrize("storage", [*StorageFormat])
def test_sigkill_mid_write_leaves_repairable_bag(tmp_path: Path, storage: StorageFormat) -> None:
    bag = tmp_path / "bag"
    script = KILL_SCRIPT.format(tests=str(Path(__file__).parent))
    proc = subprocess.Popen(
        [sys.executable, "-c", script, str(bag), storage.value], stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "flushed"
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)
    assert proc.returncode == -signal.SIGKILL
    assert not (bag / "metadata.yaml").exists()
    with pytest.raises(BagCorruptError, match=r"no metadata\.yaml"):
        bag_info(bag)
    report = repair_bag(bag)
    assert report.rebuilt_metadata
    msgs = list(read_messages(bag))
    assert len(msgs) == report.messages >= 501  # everything up to the flush at message 501
    assert [m.data for m in msgs] == [point_cdr(i) for i in range(len(msgs))]
    assert not (bag / ".lar_reserve").exists()
    assert repair_bag(bag).rebuilt_metadata is False  # idempotent on a healthy bag


FULL_DISK_SCRIPT = textwrap.dedent(
    """
    import json, sys
    sys.path.insert(0, {tests!r})
    from test_recorder_bagio import string_cdr
    from lar_sim_node.io.bagio import BagDiskFullError, BagWriter, StorageFormat, read_messages
    data = string_cdr("x" * 20000)
    w = BagWriter(sys.argv[1], storage=StorageFormat(sys.argv[2]), flush_period_s=0.0).open()
    n, err = 0, ""
    try:
        for i in range(100000):
            w.write("/lar/test", "std_msgs/msg/String", 1000 + i, data)
            n += 1
    except BagDiskFullError as exc:
        err = str(exc)
    ok = all(m.data == data for m in read_messages(sys.argv[1]))
    readable = sum(1 for _ in read_messages(sys.argv[1]))
    print(json.dumps({{"written": n, "readable": readable, "error": err, "ok": ok}}))
    """
)


def _can_mount_tmpfs(mnt: Path) -> bool:
    probe = subprocess.run(
        ["unshare", "-rm", "sh", "-c", f"mount -t tmpfs -o size=64k none {mnt}"],
        capture_output=True,
        check=False,
    )
    return probe.returncode == 0


@pytest.mark.parametrize("storage", [*StorageFormat])
def test_full_disk_is_a_clear_error_and_data_stays_readable(
    tmp_path: Path, storage: StorageFormat
) -> None:
    """A real ENOSPC: a 4 MiB tmpfs in a private mount namespace (unshare -rm)."""
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    if shutil.which("unshare") is None or not _can_mount_tmpfs(mnt):
        pytest.fail("the full-disk check needs a private 4 MiB tmpfs (unshare -rm, util-linux); "
                    "it could not be mounted on this machine")
    script = tmp_path / "fill.py"
    script.write_text(FULL_DISK_SCRIPT.format(tests=str(Path(__file__).parent)))
    run = f"{sys.executable} {script} {mnt}/bag {storage.value}"
    cmd = f"mount -t tmpfs -o size=4m none {mnt} && {run}"
    out = subprocess.run(
        ["unshare", "-rm", "sh", "-c", cmd],
        capture_output=True,
        text=True,
        check=False,
        env=os.environ,
        timeout=60,
    )
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert "disk full at message" in result["error"]
    assert "repaired in place" in result["error"]
    assert result["ok"] is True
    assert 100 < result["readable"] <= result["written"] + 1
