"""BagWriter without ROS: both storages read back identically (by rosbags and by the mcap
library), refused and unwritable paths, a real full disk that leaves the data readable."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from bag_samples import POINT, STRING, write_sample
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from lar_sim_node.io.bag import (
    BagExistsError,
    BagPathError,
    BagWriter,
    StorageFormat,
    bag_info,
    read_messages,
)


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


FULL_DISK_SCRIPT = textwrap.dedent(
    """
    import base64, json, os, sys
    sys.path.insert(0, {tests!r})
    from bag_samples import string_cdr
    from lar_sim_node.io.bag import BagDiskFullError, BagWriter, StorageFormat, read_messages
    data = string_cdr(base64.b64encode(os.urandom(15000)).decode())  # zstd cannot shrink it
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
