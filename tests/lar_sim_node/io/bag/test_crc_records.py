"""Damage outside the chunks of an MCAP bag (message indexes, record frames): named by
``lar bag info --check``, rebuilt from the chunks by ``lar bag repair``; and the repair's
one-line refusal of a file that is no MCAP file."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from bag_samples import POINT, point_cdr

from lar_sim_node.io.bag import BagWriter, check_mcap, read_messages

SRC = Path(__file__).resolve().parents[4] / "src"


def lar(*argv: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    return subprocess.run([sys.executable, "-m", "lar_sim_node.cli", *argv], env=env,
                          capture_output=True, text=True, timeout=120)


PROVENANCE = {"scenario": "symmetric", "seed": "7", "note": "x" * 300}


def write_bag(path: Path, n: int = 12) -> None:
    """n chunks of 20 messages on two topics (a chunk per flush), with a Metadata record."""
    with BagWriter(path, flush_period_s=3600.0, metadata={"lar_test": PROVENANCE}) as w:
        for i in range(n):
            for k in range(10):
                t = 1_000_000_000 + i * 10_000_000 + k * 1000
                w.write("/lar/a", POINT, t, point_cdr(i * 10 + k))
                w.write("/lar/b", POINT, t + 1, point_cdr(k))
            w.flush()


def message_index_of(sfile: Path, chunk: int, topic: str) -> int:
    """File offset of the message index record of ``topic`` after chunk ``chunk``."""
    from mcap.reader import make_reader

    with sfile.open("rb") as fh:
        summary = make_reader(fh).get_summary()
    cid = next(c.id for c in summary.channels.values() if c.topic == topic)
    return int(summary.chunk_indexes[chunk].message_index_offsets[cid])


def data_section(sfile: Path) -> bytes:
    """The bytes from the magic through the DataEnd record (with the data CRC)."""
    data = sfile.read_bytes()
    summary_start = int.from_bytes(data[-8 - 29 + 9 : -8 - 29 + 17], "little")
    return data[:summary_start]


def flip(sfile: Path, at: int, n: int) -> None:
    data = bytearray(sfile.read_bytes())
    data[at : at + n] = bytes(b ^ 0xFF for b in data[at : at + n])
    sfile.write_bytes(bytes(data))


def test_damaged_message_index_is_named_and_repair_rebuilds_it(tmp_path: Path) -> None:
    bag = tmp_path / "b"
    write_bag(bag)
    sfile = bag / "b.mcap"
    pristine = data_section(sfile)
    before = [(m.topic, m.t_ns, m.data) for m in read_messages(bag)]
    assert len(before) == 240
    at = message_index_of(sfile, 7, "/lar/b")
    flip(sfile, at + 9 + 6 + 16 * 3, 32)  # entries 3 and 4 of the 10
    check = check_mcap(sfile)
    assert not check.ok and check.data_crc == "mismatch" and check.summary_crc == "ok"
    assert not check.damaged and check.problems == []
    assert len(check.records) == 1
    rec = check.records[0]
    assert rec.offset == at and rec.what == "message index of channel 2 (/lar/b) after chunk 7"
    assert rec.reason.startswith("2 of its 10 entries match no message of chunk 7")
    assert check.messages_lost == "none (every chunk passes its CRC)"

    r = lar("bag", "info", "--check", str(bag))
    assert r.returncode == 1
    assert f"damaged message index of channel 2 (/lar/b) after chunk 7 at bytes {at}-" in r.stdout
    assert "messages lost: none" in r.stdout
    assert r.stderr.count("\n") == 1 and "after chunk 7" in r.stderr
    assert "lar bag repair" in r.stderr

    r = lar("bag", "repair", str(bag))
    assert r.returncode == 0, r.stderr
    assert "damaged: message index of channel 2 (/lar/b) after chunk 7" in r.stdout
    assert "rebuilt the MCAP file from its readable chunks" in r.stdout
    assert "240 messages readable" in r.stdout and "healthy" not in r.stdout
    r = lar("bag", "info", "--check", str(bag))
    assert r.returncode == 0, r.stderr
    assert "data CRC:    ok" in r.stdout
    assert [(m.topic, m.t_ns, m.data) for m in read_messages(bag)] == before
    # the rebuilt data section is the one the writer wrote, its CRC included
    assert data_section(sfile) == pristine
    r = lar("bag", "repair", str(bag))
    assert r.returncode == 0 and "nothing to repair" in r.stdout


def test_broken_record_frame_is_skipped_to_the_next_chunk(tmp_path: Path) -> None:
    """A message index whose length field is damaged: the walk (check and repair) goes
    on at the next chunk the summary indexes; no chunk and no message is lost."""
    bag = tmp_path / "b"
    write_bag(bag)
    sfile = bag / "b.mcap"
    pristine = data_section(sfile)
    before = [(m.topic, m.t_ns, m.data) for m in read_messages(bag)]
    at = message_index_of(sfile, 4, "/lar/a")
    flip(sfile, at + 1 + 6, 2)  # the top bytes of its record length
    check = check_mcap(sfile)
    assert not check.damaged and check.chunks == 12
    assert [(r.what, r.offset) for r in check.records] == [("record frame", at)]
    assert check.records[0].end > at and "next indexed chunk" in check.records[0].reason
    r = lar("bag", "repair", str(bag))
    assert r.returncode == 0, r.stderr
    assert check_mcap(sfile).ok
    assert [(m.topic, m.t_ns, m.data) for m in read_messages(bag)] == before
    assert data_section(sfile) == pristine


def test_damaged_chunk_header_is_read_with_the_summary_and_rebuilt(tmp_path: Path) -> None:
    """The uncompressed size in a chunk's header is hit (the CRC covers only the data):
    the chunk, read with the summary's chunk index, decodes and passes its CRC, so its
    header is what is named, no message is lost, and the repair writes the header anew."""
    from mcap.reader import make_reader

    bag = tmp_path / "b"
    write_bag(bag)
    sfile = bag / "b.mcap"
    pristine = data_section(sfile)
    before = [(m.topic, m.t_ns, m.data) for m in read_messages(bag)]
    with sfile.open("rb") as fh:
        at = make_reader(fh).get_summary().chunk_indexes[5].chunk_start_offset
    flip(sfile, at + 9 + 16, 8)  # uncompressed_size
    check = check_mcap(sfile)
    assert not check.damaged and check.messages_lost.startswith("none")
    assert [(r.what, r.offset) for r in check.records] == [("header of chunk 5", at)]
    assert "decodes and passes its CRC" in check.records[0].reason
    r = lar("bag", "repair", str(bag))
    assert r.returncode == 0, r.stderr
    assert check_mcap(sfile).ok and data_section(sfile) == pristine
    assert [(m.topic, m.t_ns, m.data) for m in read_messages(bag)] == before


def test_unparsable_metadata_record_is_restored_from_metadata_yaml(tmp_path: Path) -> None:
    from lar_sim_node.io.bag.mcap_meta import read_metadata

    bag = tmp_path / "b"
    write_bag(bag)
    sfile = bag / "b.mcap"
    data = sfile.read_bytes()
    at = data.index(b"x" * 300) + 100  # inside the record's value: no longer UTF-8
    flip(sfile, at, 8)
    check = check_mcap(sfile)
    assert [r.what for r in check.records] == ["metadata record"]
    assert check.records[0].offset < at < check.records[0].end
    r = lar("bag", "repair", str(bag))
    assert r.returncode == 0, r.stderr
    assert "restored: metadata 'lar_test' (3 entries) from metadata.yaml" in r.stdout
    assert check_mcap(sfile).ok
    assert read_metadata(sfile)["lar_test"] == PROVENANCE
    assert len(list(read_messages(bag))) == 240


def test_repair_of_a_bare_damaged_mcap_file(tmp_path: Path) -> None:
    write_bag(tmp_path / "b")
    sfile = tmp_path / "x.mcap"
    shutil.copy(tmp_path / "b" / "b.mcap", sfile)
    flip(sfile, message_index_of(sfile, 2, "/lar/a") + 20, 8)
    assert not check_mcap(sfile).ok
    r = lar("bag", "repair", str(sfile))
    assert r.returncode == 0, r.stderr
    assert check_mcap(sfile).ok and len(list(read_messages(sfile))) == 240
    assert not (tmp_path / "metadata.yaml").exists()


@pytest.mark.parametrize(("content", "why"), [
    (b"\x89MCAP0\r\n", "is too short to be an MCAP file (8 bytes, at least 75)"),
    (b"", "is not an MCAP file (no MCAP magic; 0 bytes)"),
    (b"hello, world\n" * 10, "is not an MCAP file (no MCAP magic; 130 bytes)"),
])
def test_repair_of_a_file_that_is_no_mcap_names_why_exit_2(tmp_path: Path, content: bytes,
                                                          why: str) -> None:
    f = tmp_path / "tiny.mcap"
    f.write_bytes(content)
    r = lar("bag", "repair", str(f))
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert why in r.stderr and "folder" not in r.stderr
    assert f.read_bytes() == content  # left as it is
    r = lar("bag", "repair", str(tmp_path / "missing"))
    assert r.returncode == 2 and "does not exist" in r.stderr
