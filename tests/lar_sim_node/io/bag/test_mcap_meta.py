"""Bag metadata records and chunk compression, read back by the independent ``mcap``
reader: written first, indexed on close, kept by ``lar bag repair``; zstd chunks."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest
from bag_samples import POINT, point_cdr
from mcap.reader import make_reader
from mcap.records import Chunk
from mcap.stream_reader import StreamReader

from lar_sim_node.io.bag import (
    BagWriter,
    StorageFormat,
    bag_info,
    bag_metadata,
    read_messages,
    repair_bag,
)

PROV = {"lar_provenance": {"scenario": "calm", "seed": "7", "scenario_yaml": "name: calm\nx: 1\n",
                           "params_yaml": "lar_plant:\n  ros__parameters: {seed: 7}\n"}}


def _write(path: Path, n: int = 400, **kw: object) -> None:
    with BagWriter(path, flush_period_s=0.0 if kw.pop("flush_each", False) else 1.0,
                   metadata=PROV, **kw) as w:  # type: ignore[arg-type]
        for i in range(n):
            w.write("/lar/gps/platform", POINT, 10**9 + i * 10**6, point_cdr(i))


def test_metadata_round_trip_through_the_mcap_reader(tmp_path: Path) -> None:
    _write(tmp_path / "bag")
    with (tmp_path / "bag" / "bag.mcap").open("rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        names = sorted(m.name for m in summary.metadata_indexes)
        assert names == ["lar_provenance", "rosbag2"]  # ours indexed beside rosbags' own
        assert summary.statistics.metadata_count == 2
        records = {m.name: m.metadata for m in reader.iter_metadata()}
        assert records["lar_provenance"] == PROV["lar_provenance"]
        assert len(list(reader.iter_messages())) == 400
    # rosbags still reads the bag; metadata.yaml's custom_data has the same keys
    assert [m.data for m in read_messages(tmp_path / "bag")] == [point_cdr(i) for i in range(400)]
    assert bag_metadata(tmp_path / "bag") == PROV
    import yaml

    doc = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())
    custom = doc["rosbag2_bagfile_information"]["custom_data"]
    assert custom["lar_provenance.seed"] == "7"
    assert custom["lar_provenance.scenario_yaml"] == "name: calm\nx: 1\n"


def test_chunks_are_zstd_compressed(tmp_path: Path) -> None:
    _write(tmp_path / "z")
    _write(tmp_path / "plain", compression="")
    data = (tmp_path / "z" / "z.mcap").read_bytes()
    records = StreamReader(io.BytesIO(data), emit_chunks=True).records
    chunks = [r for r in records if isinstance(r, Chunk)]
    assert chunks and {c.compression for c in chunks} == {"zstd"}
    assert all(len(c.data) < c.uncompressed_size for c in chunks)
    plain = (tmp_path / "plain" / "plain.mcap").read_bytes()
    assert {c.compression for c in StreamReader(io.BytesIO(plain), emit_chunks=True).records
            if isinstance(c, Chunk)} == {""}
    assert len(data) < 0.6 * len(plain)
    assert bag_info(tmp_path / "z").compression == "zstd"
    assert bag_info(tmp_path / "plain").compression == ""


def test_bare_mcap_file_is_a_bag(tmp_path: Path) -> None:
    _write(tmp_path / "bag")
    lone = tmp_path / "copy.mcap"
    lone.write_bytes((tmp_path / "bag" / "bag.mcap").read_bytes())
    info = bag_info(lone)
    assert info.message_count == 400 and info.storage == "mcap"
    assert info.metadata["lar_provenance"]["seed"] == "7"


@pytest.mark.parametrize("keep_yaml", [False, True])
def test_repair_keeps_the_metadata(tmp_path: Path, keep_yaml: bool) -> None:
    """A killed recorder's bag (no summary, no footer; no metadata.yaml unless kept):
    after the repair the provenance is indexed again and in custom_data."""
    src = tmp_path / "src"
    _write(src, flush_each=True)
    data = (src / "src.mcap").read_bytes()
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "bag.mcap").write_bytes(data[: len(data) // 2])
    if keep_yaml:
        (bag / "metadata.yaml").write_text((src / "metadata.yaml").read_text())
    report = repair_bag(bag)
    assert report.rebuilt_summary and 100 < report.messages < 400
    with (bag / "bag.mcap").open("rb") as fh:
        summary = make_reader(fh).get_summary()
        assert summary is not None and summary.statistics is not None
        assert [m.name for m in summary.metadata_indexes] == ["lar_provenance"]
        assert summary.statistics.metadata_count == 1
    assert bag_metadata(bag)["lar_provenance"] == PROV["lar_provenance"]
    import yaml

    doc = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert doc["custom_data"]["lar_provenance.seed"] == "7"
    assert doc["custom_data"]["repaired_by"] == "lar bag repair"
    assert json.dumps(doc["custom_data"])  # plain strings only


def test_sqlite_bag_keeps_its_metadata_in_custom_data(tmp_path: Path) -> None:
    _write(tmp_path / "db", storage=StorageFormat.SQLITE3)
    assert bag_metadata(tmp_path / "db") == PROV
