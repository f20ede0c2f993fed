"""lar bag repair: refuses a live bag, keeps every complete chunk of a cut file, and makes
a bag left by SIGKILL (MCAP and sqlite3) readable again."""

from __future__ import annotations

import shutil
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from bag_samples import POINT, point_cdr

from lar_sim_node.io.bag import (
    BagCorruptError,
    BagError,
    BagWriter,
    StorageFormat,
    bag_info,
    read_messages,
    repair_bag,
)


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
    from bag_samples import point_cdr
    from lar_sim_node.io.bag import BagWriter, StorageFormat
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

