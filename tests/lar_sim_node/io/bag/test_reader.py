"""Reading damaged bags: missing, garbage and truncated bags are clear errors."""

from __future__ import annotations

from pathlib import Path

import pytest
from bag_samples import POINT, point_cdr

from lar_sim_node.io.bag import (
    BagCorruptError,
    BagPathError,
    BagWriter,
    bag_info,
    read_messages,
    repair_bag,
)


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

