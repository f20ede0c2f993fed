"""CRC-32 checksums of MCAP files: written for every chunk, the data and the summary section,
and verified chunk by chunk so a damaged chunk is named rather than read.

The MCAP specification has three CRC-32 (zlib polynomial) fields, each 0 when "not
computed":

* ``Chunk.uncompressed_crc`` — of the chunk's *uncompressed* records;
* ``DataEnd.data_section_crc`` — of every byte from the file's magic up to the DataEnd
  record;
* ``Footer.summary_crc`` — of every byte from the summary start through the footer's
  ``summary_offset_start`` field.

The ``rosbags`` MCAP writer writes all three as 0. :func:`install_chunk_crc` makes its
storage fill in the chunk CRC as each chunk is closed (so a bag of a killed recorder has
them too), :func:`seal_crcs` fills in the data and summary CRCs of a closed file (after
the writer or the repair wrote the summary). ``rosbags`` and the ``mcap`` package then
refuse a chunk whose CRC does not match instead of returning altered payloads, and
:func:`check_mcap` (``lar bag info --check``, ``lar bag repair``) names each damaged
chunk by its index, file offset, time range and topics.
"""

from __future__ import annotations

import mmap
import os
import struct
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

__all__ = [
    "ChunkDamage",
    "McapCheck",
    "check_mcap",
    "install_chunk_crc",
    "seal_crcs",
]

_MAGIC = b"\x89MCAP0\r\n"
_FOOTER_LEN = 1 + 8 + 20  # opcode, length, summary_start, summary_offset_start, summary_crc
_DATA_END_LEN = 1 + 8 + 4  # opcode, length, data_section_crc
_CHUNK_CRC_AT = 1 + 8 + 8 + 8 + 8  # opcode, length, start, end, uncompressed size
_OP_CHUNK, _OP_MESSAGE_INDEX, _OP_CHANNEL = 0x06, 0x07, 0x04
_OP_DATA_END, _OP_FOOTER, _OP_CHUNK_INDEX = 0x0F, 0x02, 0x08
_BLOCK = 1 << 20


def install_chunk_crc(storage: Any) -> None:
    """Make a ``rosbags`` MCAP storage writer fill in each chunk's ``uncompressed_crc``.

    Wraps the storage's ``close_chunk``: the CRC of the pending chunk's bytes is taken
    before the chunk is written and patched into the chunk record's CRC field after
    (the record starts where the file position was).
    """
    original: Callable[[], None] = storage.close_chunk

    def close_chunk() -> None:
        crc = zlib.crc32(storage.chunk.bio.getbuffer())
        bio = storage.bio
        start = bio.tell()
        original()
        end = bio.tell()
        bio.seek(start + _CHUNK_CRC_AT)
        bio.write(struct.pack("<I", crc))
        bio.seek(end)

    storage.close_chunk = close_chunk


def _crc_of_range(fh: IO[bytes], start: int, stop: int) -> int:
    crc = 0
    fh.seek(start)
    left = stop - start
    while left > 0:
        block = fh.read(min(_BLOCK, left))
        if not block:
            break
        crc = zlib.crc32(block, crc)
        left -= len(block)
    return crc


def _footer(fh: IO[bytes], size: int) -> tuple[int, int, int, int] | None:
    """(footer offset, summary_start, summary_offset_start, summary_crc), None if none."""
    if size < 8 + _FOOTER_LEN + 8:
        return None
    fh.seek(size - 8 - _FOOTER_LEN)
    tail = fh.read(_FOOTER_LEN + 8)
    if tail[-8:] != _MAGIC or tail[0] != _OP_FOOTER:
        return None
    summary_start, offsets_start, crc = struct.unpack_from("<QQI", tail, 9)
    return size - 8 - _FOOTER_LEN, summary_start, offsets_start, crc


def _data_end_at(fh: IO[bytes], footer_at: int, summary_start: int) -> int | None:
    """File offset of the DataEnd record (just before the summary), None if not found."""
    at = (summary_start or footer_at) - _DATA_END_LEN
    if at < 8:
        return None
    fh.seek(at)
    head = fh.read(9)
    if len(head) < 9 or head[0] != _OP_DATA_END or struct.unpack_from("<Q", head, 1)[0] != 4:
        return None
    return at


def seal_crcs(sfile: str | Path) -> None:
    """Write the data section CRC (DataEnd) and the summary CRC (Footer) of a closed MCAP
    file, in place; raises ``ValueError`` if the file has no footer or DataEnd record."""
    sfile = Path(sfile)
    with sfile.open("r+b") as fh:
        size = fh.seek(0, os.SEEK_END)
        foot = _footer(fh, size)
        if foot is None:
            raise ValueError(f"{sfile}: no MCAP footer")
        footer_at, summary_start, _, _ = foot
        data_end = _data_end_at(fh, footer_at, summary_start)
        if data_end is None:
            raise ValueError(f"{sfile}: no MCAP DataEnd record before the summary")
        data_crc = _crc_of_range(fh, 0, data_end)
        fh.seek(data_end + 9)
        fh.write(struct.pack("<I", data_crc))
        summary_from = summary_start or footer_at
        crc = _crc_of_range(fh, summary_from, footer_at + 1 + 8 + 16)
        fh.seek(footer_at + 1 + 8 + 16)
        fh.write(struct.pack("<I", crc))
        fh.flush()
        os.fsync(fh.fileno())


# -- verification ---------------------------------------------------------------------
@dataclass(frozen=True)
class ChunkDamage:
    """One chunk that fails its check.

    Attributes
    ----------
    index : int
        0-based position of the chunk in the file [-].
    offset : int
        File offset of the chunk record [B].
    start_ns, end_ns : int
        Log time of its first and last message [ns] (from the chunk index, else the chunk
        header).
    topics : tuple of str
        Topics with messages in the chunk (from its message indexes; empty if unknown).
    reason : str
        What failed (CRC mismatch, undecodable, size mismatch, bad record).
    """

    index: int
    offset: int
    start_ns: int
    end_ns: int
    topics: tuple[str, ...]
    reason: str

    def describe(self) -> str:
        """One line: ``chunk 3 at byte 1234, t 1.000-2.000 s, /a, /b: CRC mismatch``."""
        topics = ", ".join(self.topics) if self.topics else "topics unknown"
        return (f"chunk {self.index} at byte {self.offset}, t {self.start_ns * 1e-9:.3f}-"
                f"{self.end_ns * 1e-9:.3f} s, {topics}: {self.reason}")


@dataclass
class McapCheck:
    """Result of :func:`check_mcap`.

    Attributes
    ----------
    chunks : int
        Chunks found [-].
    chunks_with_crc : int
        Chunks that carry a CRC (the others could only be decoded, not verified) [-].
    damaged : list of ChunkDamage
    data_crc : str
        ``"ok"``, ``"mismatch"``, ``"not written"`` or ``"no summary"`` (unfinished file).
    summary_crc : str
        Same values for the summary section.
    problems : list of str
        Anything else found wrong (a broken record frame, a chunk index pointing nowhere).
    """

    chunks: int = 0
    chunks_with_crc: int = 0
    damaged: list[ChunkDamage] = field(default_factory=list)
    data_crc: str = "no summary"
    summary_crc: str = "no summary"
    problems: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """True when nothing failed (CRCs not written are not failures)."""
        return (not self.damaged and not self.problems
                and "mismatch" not in (self.data_crc, self.summary_crc))

    def lines(self) -> list[str]:
        """Human-readable report lines (the ``lar bag info --check`` block)."""
        out = [f"chunks:      {self.chunks} ({self.chunks_with_crc} with CRC), "
               f"{len(self.damaged)} damaged",
               f"data CRC:    {self.data_crc}", f"summary CRC: {self.summary_crc}"]
        out += [f"  damaged {d.describe()}" for d in self.damaged]
        out += [f"  problem: {p}" for p in self.problems]
        return out


@dataclass
class _ChunkRef:
    offset: int
    start_ns: int = 0
    end_ns: int = 0
    channels: set[int] = field(default_factory=set)


def _summary_chunks(data: Any, summary_start: int) -> tuple[list[_ChunkRef], dict[int, str]]:
    """Chunk indexes and channel topics from the summary section."""
    import io

    from mcap.records import Channel, ChunkIndex, Footer
    from mcap.stream_reader import StreamReader

    refs: list[_ChunkRef] = []
    topics: dict[int, str] = {}
    reader = StreamReader(io.BytesIO(bytes(data[summary_start:])), skip_magic=True)
    for rec in reader.records:
        if isinstance(rec, Footer):
            break
        if isinstance(rec, ChunkIndex):
            refs.append(_ChunkRef(rec.chunk_start_offset, rec.message_start_time,
                                  rec.message_end_time, set(rec.message_index_offsets)))
        elif isinstance(rec, Channel):
            topics[rec.id] = rec.topic
    return refs, topics


def _scan_chunks(data: memoryview, stop: int, problems: list[str]) -> list[_ChunkRef]:
    """Walk the data section's record frames: the chunks, each with the channels of the
    message indexes that follow it."""
    refs: list[_ChunkRef] = []
    pos = 8
    while pos + 9 <= stop:
        opcode = data[pos]
        (length,) = struct.unpack_from("<Q", data, pos + 1)
        end = pos + 9 + length
        if end > stop:
            problems.append(f"record at byte {pos} runs past the data section (damaged frame)")
            break
        if opcode == _OP_CHUNK:
            start_ns, end_ns = struct.unpack_from("<QQ", data, pos + 9)
            refs.append(_ChunkRef(pos, start_ns, end_ns))
        elif opcode == _OP_MESSAGE_INDEX and refs:
            refs[-1].channels.add(struct.unpack_from("<H", data, pos + 9)[0])
        elif opcode in (_OP_DATA_END, _OP_FOOTER):
            break
        pos = end
    return refs


def _decode_chunk(data: memoryview, ref: _ChunkRef) -> tuple[str | None, bool, dict[int, str]]:
    """Check one chunk: (failure reason or None, has CRC, channel id → topic inside it)."""
    pos = ref.offset
    if pos + 9 + 40 > len(data) or data[pos] != _OP_CHUNK:
        return "no chunk record at the indexed offset", False, {}
    (length,) = struct.unpack_from("<Q", data, pos + 1)
    body = pos + 9
    if body + length > len(data):
        return "chunk record runs past the end of the file", False, {}
    _, _, usize, crc, clen = struct.unpack_from("<QQQII", data, body)
    if 32 + clen + 8 > length:
        return "chunk header damaged (compression name runs past the record)", crc != 0, {}
    comp = bytes(data[body + 32 : body + 32 + clen]).decode("utf-8", "replace")
    (csize,) = struct.unpack_from("<Q", data, body + 32 + clen)
    payload_at = body + 32 + clen + 8
    if payload_at + csize != body + length:
        return "chunk header damaged (sizes do not match its record length)", crc != 0, {}
    payload = bytes(data[payload_at : payload_at + csize])
    try:
        if comp == "zstd":
            import zstandard

            raw = zstandard.ZstdDecompressor().decompress(payload, max_output_size=usize)
        elif comp == "lz4":
            import lz4.frame

            raw = lz4.frame.decompress(payload)
        elif comp == "":
            raw = payload
        else:
            return f"unknown compression {comp!r}", crc != 0, {}
    except Exception as exc:  # the decompressors' errors have no common base
        return f"undecodable {comp} data ({type(exc).__name__})", crc != 0, {}
    if len(raw) != usize:
        return f"decodes to {len(raw)} bytes, header says {usize}", crc != 0, {}
    if crc and zlib.crc32(raw) != crc:
        return "CRC mismatch", True, {}
    return None, crc != 0, _inner_channels(raw)


def _inner_channels(raw: bytes) -> dict[int, str]:
    """Channel id → topic of the Channel records inside a decoded chunk."""
    out: dict[int, str] = {}
    pos = 0
    while pos + 9 <= len(raw):
        opcode = raw[pos]
        (length,) = struct.unpack_from("<Q", raw, pos + 1)
        if opcode == _OP_CHANNEL and length >= 8:
            cid, _, n = struct.unpack_from("<HHI", raw, pos + 9)
            out[cid] = raw[pos + 17 : pos + 17 + n].decode("utf-8", "replace")
        pos += 9 + length
    return out


def check_mcap(sfile: str | Path) -> McapCheck:
    """Verify an MCAP file: every chunk decoded and checked against its CRC, the data and
    summary CRCs; damaged chunks named (see :class:`ChunkDamage`).

    The chunks are located through the summary's chunk indexes when the summary's CRC
    holds (so a damaged chunk header cannot hide later chunks), else by walking the data
    section. The file is memory-mapped (read once, not loaded whole).
    """
    with Path(sfile).open("rb") as fh:
        if os.fstat(fh.fileno()).st_size == 0:
            return McapCheck(problems=["empty file"])
        with mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as mm:
            view = memoryview(mm)
            try:
                return _check(Path(sfile), mm, view)
            finally:
                view.release()


def _check(sfile: Path, data: Any, view: memoryview) -> McapCheck:
    out = McapCheck()
    refs: list[_ChunkRef] = []
    topics: dict[int, str] = {}
    stop = len(data)
    with Path(sfile).open("rb") as fh:
        foot = _footer(fh, len(data))
        if foot is not None:
            footer_at, summary_start, _, summary_crc = foot
            data_end = _data_end_at(fh, footer_at, summary_start)
            if data_end is not None:
                stop = data_end
                (data_crc,) = struct.unpack_from("<I", data, data_end + 9)
                out.data_crc = ("not written" if data_crc == 0 else
                                "ok" if zlib.crc32(view[:data_end]) == data_crc else "mismatch")
            summary_from = summary_start or footer_at
            out.summary_crc = (
                "not written" if summary_crc == 0 else
                "ok" if zlib.crc32(view[summary_from : footer_at + 25]) == summary_crc
                else "mismatch")
            if summary_start and out.summary_crc != "mismatch":
                try:
                    refs, topics = _summary_chunks(data, summary_start)
                except Exception as exc:  # the mcap parser's errors have no common base
                    out.problems.append(f"summary unreadable ({type(exc).__name__})")
                    refs = []
    if not refs:
        refs = _scan_chunks(view, stop, out.problems)
    out.chunks = len(refs)
    bad: list[tuple[int, _ChunkRef, str]] = []
    for i, ref in enumerate(refs):
        reason, has_crc, inner = _decode_chunk(view, ref)
        out.chunks_with_crc += has_crc
        topics.update({k: v for k, v in inner.items() if k not in topics})
        if reason is not None:
            bad.append((i, ref, reason))
    out.damaged = [ChunkDamage(i, ref.offset, ref.start_ns, ref.end_ns,
                               tuple(sorted(topics.get(c, f"channel {c}") for c in ref.channels)),
                               reason) for i, ref, reason in bad]
    return out
