"""MCAP CRCs: written by the writer and the repair, checked independently by the ``mcap``
package, and a damaged chunk detected and named (never read back altered)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from bag_samples import POINT, point_cdr

from lar_sim_node.io.bag import (
    BagCorruptError,
    BagWriter,
    check_mcap,
    read_messages,
    repair_bag,
)

SRC = Path(__file__).resolve().parents[4] / "src"


def lar(*argv: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    return subprocess.run([sys.executable, "-m", "lar_sim_node.cli", *argv], env=env,
                          capture_output=True, text=True, timeout=120)


def write_bag(path: Path, n: int = 60) -> None:
    """n ticks of two topics, a chunk per tick (flushed by hand)."""
    with BagWriter(path, flush_period_s=3600.0) as w:
        for i in range(n):
            t = 1_000_000_000 + i * 10_000_000
            w.write("/lar/a", POINT, t, point_cdr(i))
            w.write("/lar/b", POINT, t + 1, point_cdr(i) * 8)
            w.flush()


def flip_payload(sfile: Path, chunk: int, n: int = 64) -> None:
    """Invert ``n`` bytes in the middle of the compressed records of chunk ``chunk``."""
    from mcap.reader import make_reader

    with sfile.open("rb") as fh:
        ci = make_reader(fh).get_summary().chunk_indexes[chunk]
    data = bytearray(sfile.read_bytes())
    start = ci.chunk_start_offset + 9 + 40 + len(ci.compression)
    assert ci.compressed_size > n + 8, "sample chunk too small to flip inside"
    at = start + (ci.compressed_size - n) // 2
    data[at : at + n] = bytes(b ^ 0xFF for b in data[at : at + n])
    sfile.write_bytes(bytes(data))


def test_writer_fills_every_crc_and_the_mcap_package_verifies_them(tmp_path: Path) -> None:
    from mcap.reader import make_reader
    from mcap.records import Chunk, DataEnd, Footer
    from mcap.stream_reader import StreamReader

    write_bag(tmp_path / "b")
    sfile = tmp_path / "b" / "b.mcap"
    with sfile.open("rb") as fh:  # every chunk decoded and its CRC checked by mcap
        assert sum(1 for _ in StreamReader(fh, validate_crcs=True).records) > 120
    with sfile.open("rb") as fh:
        records = list(StreamReader(fh, emit_chunks=True, validate_crcs=True).records)
    chunks = [r for r in records if isinstance(r, Chunk)]
    assert len(chunks) == 60 and all(c.uncompressed_crc != 0 for c in chunks)
    assert next(r for r in records if isinstance(r, DataEnd)).data_section_crc != 0
    assert next(r for r in records if isinstance(r, Footer)).summary_crc != 0
    with sfile.open("rb") as fh:
        assert sum(1 for _ in make_reader(fh, validate_crcs=True).iter_messages()) == 120
    check = check_mcap(sfile)
    assert check.ok and (check.chunks, check.chunks_with_crc) == (60, 60)
    assert (check.data_crc, check.summary_crc) == ("ok", "ok")


def test_flipped_bytes_in_a_chunk_are_detected_and_the_chunk_named(tmp_path: Path) -> None:
    write_bag(tmp_path / "b")
    sfile = tmp_path / "b" / "b.mcap"
    flip_payload(sfile, 17)
    check = check_mcap(sfile)
    assert not check.ok and check.data_crc == "mismatch" and check.summary_crc == "ok"
    assert [d.index for d in check.damaged] == [17]
    d = check.damaged[0]
    assert d.topics == ("/lar/a", "/lar/b")
    assert (d.start_ns, d.end_ns) == (1_170_000_000, 1_170_000_001)
    with pytest.raises(BagCorruptError, match=r"chunk 17 at byte \d+, t 1\.170-1\.170 s, "
                                              r"/lar/a, /lar/b"):
        list(read_messages(tmp_path / "b"))
    r = lar("bag", "info", "--check", str(tmp_path / "b"))
    assert r.returncode == 1 and "damaged chunk 17" in r.stdout
    assert r.stderr.count("\n") == 1 and "chunk 17" in r.stderr
    r = lar("bag", "info", str(tmp_path / "b"))  # plain info reads every message: refused
    assert r.returncode == 1 and "chunk 17" in r.stderr and "Traceback" not in r.stderr
    r = lar("play", str(tmp_path / "b"))  # refused before ROS starts, not half-way through
    assert r.returncode == 1 and "chunk 17" in r.stderr and r.stderr.count("\n") == 1
    r = lar("bag", "repair", str(tmp_path / "b"))
    assert r.returncode == 1 and "healthy" not in r.stdout
    assert "damaged chunk 17" in r.stdout and "cannot be restored" in r.stderr


def test_damaged_summary_is_detected_and_the_chunks_still_verified(tmp_path: Path) -> None:
    write_bag(tmp_path / "b", n=20)
    sfile = tmp_path / "b" / "b.mcap"
    data = bytearray(sfile.read_bytes())
    summary_start = int.from_bytes(data[-8 - 29 + 9 : -8 - 29 + 17], "little")
    at = summary_start + 40  # inside the first summary records (a schema)
    data[at : at + 16] = bytes(b ^ 0xFF for b in data[at : at + 16])
    sfile.write_bytes(bytes(data))
    check = check_mcap(sfile)
    assert check.summary_crc == "mismatch" and check.data_crc == "ok"
    assert not check.ok and check.chunks == 20 and not check.damaged  # found by the walk
    r = lar("bag", "info", "--check", str(tmp_path / "b"))
    assert r.returncode == 1 and "summary CRC mismatch" in r.stderr


def test_unfinished_bag_with_a_damaged_chunk_keeps_the_later_chunks(tmp_path: Path) -> None:
    """A killed recorder's bag with one damaged chunk: the repair keeps every chunk after
    it (nothing cut at the damage), indexes them and names the damaged one."""
    code = (
        "import sys, time; sys.path.insert(0, sys.argv[2])\n"
        "from bag_samples import POINT, point_cdr\n"
        "from lar_sim_node.io.bag import BagWriter\n"
        "w = BagWriter(sys.argv[1], flush_period_s=0.0).open()\n"
        "import random\n"
        "for i in range(30):  # incompressible tails: 64 flipped bytes fit inside a chunk\n"
        "    data = point_cdr(i) + random.Random(i).randbytes(400)\n"
        "    w.write('/lar/a', POINT, 10**9 + i * 10**7, data)\n"
        "w.flush(); print('written', flush=True); time.sleep(60)\n"
    )
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    proc = subprocess.Popen([sys.executable, "-c", code, str(tmp_path / "k"),
                             str(Path(__file__).parent)], env=env, stdout=subprocess.PIPE,
                            text=True)
    assert proc.stdout is not None and proc.stdout.readline().strip() == "written"
    proc.send_signal(signal.SIGKILL)
    proc.wait(10)
    sfile = tmp_path / "k" / "k.mcap"
    data = bytearray(sfile.read_bytes())
    # the 6th chunk record: walk the frames of the unfinished file
    pos, chunks = 8, []
    while pos + 9 <= len(data):
        length = int.from_bytes(data[pos + 1 : pos + 9], "little")
        if data[pos] == 0x06:
            chunks.append((pos, length))
        pos += 9 + length
    at, length = chunks[5]
    assert length > 300
    mid = at + 9 + length // 2 - 32  # inside the compressed records
    data[mid : mid + 64] = bytes(b ^ 0xFF for b in data[mid : mid + 64])
    sfile.write_bytes(bytes(data))
    t0 = time.monotonic()
    report = repair_bag(tmp_path / "k")
    assert time.monotonic() - t0 < 30
    assert len(report.damaged) == 1 and report.damaged[0].startswith("chunk 5 at byte")
    assert "/lar/a" in report.damaged[0]
    assert report.messages == 30  # all indexed, the damaged chunk's one among them
    check = check_mcap(sfile)
    assert check.chunks == 30 and [d.index for d in check.damaged] == [5]
    assert check.summary_crc == "ok"  # the new summary; the chunk's own CRC still fails
    with pytest.raises(BagCorruptError, match="chunk 5 at byte"):
        list(read_messages(tmp_path / "k"))


def test_bag_without_crcs_is_reported_as_such_not_as_damaged(tmp_path: Path) -> None:
    """A bag of an older writer (every CRC 0) still reads; the check says what it could
    not verify."""
    write_bag(tmp_path / "b", n=5)
    sfile = tmp_path / "b" / "b.mcap"
    from mcap.reader import make_reader

    with sfile.open("rb") as fh:
        summary = make_reader(fh).get_summary()
    data = bytearray(sfile.read_bytes())
    for ci in summary.chunk_indexes:
        data[ci.chunk_start_offset + 33 : ci.chunk_start_offset + 37] = bytes(4)
    data[-8 - 4 : -8] = bytes(4)  # summary CRC
    summary_start = int.from_bytes(data[-8 - 29 + 9 : -8 - 29 + 17], "little")
    data[summary_start - 4 : summary_start] = bytes(4)  # DataEnd's data section CRC
    sfile.write_bytes(bytes(data))
    check = check_mcap(sfile)
    assert check.ok and check.chunks_with_crc == 0
    assert (check.data_crc, check.summary_crc) == ("not written", "not written")
    assert len(list(read_messages(tmp_path / "b"))) == 10


@pytest.mark.parametrize(("content", "why"), [
    (b"", "not an MCAP file"),
    (b"\x89MCAP0\r\n", "too short"),
    (b"hello, world\n" * 10, "not an MCAP file"),
])
def test_tiny_empty_and_foreign_files_are_one_line_exit_2(tmp_path: Path, content: bytes,
                                                          why: str) -> None:
    f = tmp_path / "x.mcap"
    f.write_bytes(content)
    for argv in (("bag", "info", str(f)), ("bag", "info", "--check", str(f))):
        r = lar(*argv)
        assert r.returncode == 2, r.stderr
        assert r.stderr.count("\n") == 1 and why in r.stderr and "Traceback" not in r.stderr


def test_a_folder_that_is_no_bag_is_exit_2(tmp_path: Path) -> None:
    (tmp_path / "empty").mkdir()
    r = lar("bag", "info", str(tmp_path / "empty"))
    assert r.returncode == 2 and "is a folder but not a bag" in r.stderr
