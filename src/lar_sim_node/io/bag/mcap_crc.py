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

A data CRC mismatch can also lie outside the chunks (a message index, the header, a
Metadata record, a record frame): :func:`check_mcap` walks every record of the data
section and names the one that fails its check (:class:`RecordDamage`): message indexes
against the messages their chunk holds, chunk headers' time ranges against their
messages, header and Metadata records parsed strictly, an Attachment against its own CRC.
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
    "RecordDamage",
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
_OP_HEADER, _OP_SCHEMA, _OP_MESSAGE, _OP_ATTACHMENT, _OP_METADATA = 0x01, 0x03, 0x05, 0x09, 0x0C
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


@dataclass(frozen=True)
class RecordDamage:
    """One record of the data section *outside* the chunks that fails its check (a message
    index, the header, a metadata record, a broken record frame). No message is in it: the
    messages live in the chunks, which have checks of their own.

    Attributes
    ----------
    what : str
        The record, e.g. ``message index of channel 18 (/tf) after chunk 14``.
    offset, end : int
        File offsets of its first byte and just past its last [B].
    reason : str
        What failed.
    """

    what: str
    offset: int
    end: int
    reason: str

    def describe(self) -> str:
        """One line: ``message index ... after chunk 14 at bytes 301813-311108: ...``."""
        return f"{self.what} at bytes {self.offset}-{self.end}: {self.reason}"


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
    records : list of RecordDamage
        Records of the data section outside the chunks that fail their check (message
        indexes that do not match their chunk, a broken header, metadata record or record
        frame). Their damage loses no message; ``lar bag repair`` rebuilds them.
    problems : list of str
        Anything else found wrong (the summary unreadable, a data CRC mismatch that no
        record check locates).
    chunk_offsets : list of int
        File offsets of the chunks checked, in file order [B].
    """

    chunks: int = 0
    chunks_with_crc: int = 0
    damaged: list[ChunkDamage] = field(default_factory=list)
    data_crc: str = "no summary"
    summary_crc: str = "no summary"
    records: list[RecordDamage] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)
    chunk_offsets: list[int] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """True when nothing failed (CRCs not written are not failures)."""
        return (not self.damaged and not self.records and not self.problems
                and "mismatch" not in (self.data_crc, self.summary_crc))

    @property
    def messages_lost(self) -> str:
        """Whether the damage found costs messages, in words."""
        if self.damaged:
            return (f"those of the {len(self.damaged)} damaged chunk(s) (the readers refuse "
                    "them)")
        checked = "passes its CRC" if self.chunks_with_crc == self.chunks else "decodes"
        return f"none (every chunk {checked})"

    def lines(self) -> list[str]:
        """Human-readable report lines (the ``lar bag info --check`` block)."""
        out = [f"chunks:      {self.chunks} ({self.chunks_with_crc} with CRC), "
               f"{len(self.damaged)} damaged",
               f"data CRC:    {self.data_crc}", f"summary CRC: {self.summary_crc}"]
        out += [f"  damaged {d.describe()}" for d in self.damaged]
        out += [f"  damaged {r.describe()}" for r in self.records]
        out += [f"  problem: {p}" for p in self.problems]
        if not self.ok:
            out.append(f"messages lost: {self.messages_lost}")
        return out


@dataclass
class _ChunkRef:
    offset: int
    start_ns: int = 0
    end_ns: int = 0
    channels: set[int] = field(default_factory=set)
    index: Any = None  # the summary's ChunkIndex record, if the summary holds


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
                                  rec.message_end_time, set(rec.message_index_offsets), rec))
        elif isinstance(rec, Channel):
            topics[rec.id] = rec.topic
    return refs, topics


@dataclass
class _Decoded:
    """What one chunk check found: failure reason (None: sound), whether it has a CRC, the
    channel id → topic of the Channel records inside it and its message index as it
    should be (channel id → [(log time, offset in the decoded records)])."""

    reason: str | None
    has_crc: bool
    topics: dict[int, str] = field(default_factory=dict)
    index: dict[int, list[tuple[int, int]]] = field(default_factory=dict)


def _decode_chunk(data: memoryview, ref: _ChunkRef) -> _Decoded:
    """Check one chunk: decode it, compare sizes and its CRC, list its records."""
    pos = ref.offset
    if pos + 9 + 40 > len(data) or data[pos] != _OP_CHUNK:
        return _Decoded("no chunk record at the indexed offset", False)
    (length,) = struct.unpack_from("<Q", data, pos + 1)
    body = pos + 9
    if body + length > len(data):
        return _Decoded("chunk record runs past the end of the file", False)
    _, _, usize, crc, clen = struct.unpack_from("<QQQII", data, body)
    if 32 + clen + 8 > length:
        return _Decoded("chunk header damaged (compression name runs past the record)",
                        crc != 0)
    comp = bytes(data[body + 32 : body + 32 + clen]).decode("utf-8", "replace")
    (csize,) = struct.unpack_from("<Q", data, body + 32 + clen)
    payload_at = body + 32 + clen + 8
    if payload_at + csize != body + length:
        return _Decoded("chunk header damaged (sizes do not match its record length)",
                        crc != 0)
    return _decode_payload(bytes(data[payload_at : payload_at + csize]), comp, usize, crc)


def _decode_by_index(data: memoryview, ref: _ChunkRef) -> tuple[_Decoded, int] | None:
    """A chunk whose header fails, read with the sizes and compression of the summary's
    chunk index instead (its CRC from the header): (the sound chunk, offset of its data),
    None unless it decodes and passes its CRC."""
    ci = ref.index
    if ci is None:
        return None
    body = ref.offset + 9
    payload_at = body + 32 + len(ci.compression.encode()) + 8
    if payload_at + ci.compressed_size != ref.offset + ci.chunk_length or \
            ref.offset + ci.chunk_length > len(data):
        return None
    (crc,) = struct.unpack_from("<I", data, body + 24)
    payload = bytes(data[payload_at : payload_at + ci.compressed_size])
    dec = _decode_payload(payload, ci.compression, ci.uncompressed_size, crc)
    return (dec, payload_at) if dec.reason is None and dec.has_crc else None


def _decode_payload(payload: bytes, comp: str, usize: int, crc: int) -> _Decoded:
    """Decompress a chunk's data, check its size and CRC, list its records."""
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
            return _Decoded(f"unknown compression {comp!r}", crc != 0)
    except Exception as exc:  # the decompressors' errors have no common base
        return _Decoded(f"undecodable {comp} data ({type(exc).__name__})", crc != 0)
    if len(raw) != usize:
        return _Decoded(f"decodes to {len(raw)} bytes, header says {usize}", crc != 0)
    if crc and zlib.crc32(raw) != crc:
        return _Decoded("CRC mismatch", True)
    try:
        topics, index = _inner_records(raw)
    except (struct.error, ValueError):
        return _Decoded("its records do not parse", crc != 0)
    return _Decoded(None, crc != 0, topics, index)


def _inner_records(raw: bytes) -> tuple[dict[int, str], dict[int, list[tuple[int, int]]]]:
    """Channel id → topic of the Channel records inside a decoded chunk, and its message
    index (channel id → [(log time, offset)], in record order, as writers write it)."""
    topics: dict[int, str] = {}
    index: dict[int, list[tuple[int, int]]] = {}
    pos = 0
    while pos + 9 <= len(raw):
        opcode = raw[pos]
        (length,) = struct.unpack_from("<Q", raw, pos + 1)
        if pos + 9 + length > len(raw):
            raise ValueError("record runs past the chunk")
        if opcode == _OP_CHANNEL and length >= 8:
            cid, _, n = struct.unpack_from("<HHI", raw, pos + 9)
            topics[cid] = raw[pos + 17 : pos + 17 + n].decode("utf-8", "replace")
        elif opcode == _OP_MESSAGE:
            cid, _, log_time = struct.unpack_from("<HIQ", raw, pos + 9)
            index.setdefault(cid, []).append((log_time, pos))
        pos += 9 + length
    if pos != len(raw):
        raise ValueError("trailing bytes in the chunk")
    return topics, index


# -- the records outside the chunks -----------------------------------------------------
def _frames(data: memoryview, stop: int, resync: list[int],
            broken: list[RecordDamage]) -> list[tuple[int, int, int]]:
    """(opcode, start, end) of every record frame of the data section (from the magic to
    ``stop``, the DataEnd record). A frame whose length runs past ``stop`` is recorded in
    ``broken``; the walk goes on at the next offset of ``resync`` (the chunks the summary
    indexes) after it, if any."""
    frames: list[tuple[int, int, int]] = []
    pos = 8
    while pos < stop:
        end = stop + 1  # a frame head cut off by the end: broken
        if pos + 9 <= stop:
            end = pos + 9 + struct.unpack_from("<Q", data, pos + 1)[0]
        if end > stop:
            nxt = min((r for r in resync if r > pos), default=stop)
            broken.append(RecordDamage("record frame", pos, nxt,
                                       "its length runs past the data section; the bytes "
                                       "up to " + ("the next indexed chunk" if nxt < stop else
                                                   "the end of the data section") +
                                       " cannot be read as records"))
            pos = nxt
            continue
        if data[pos] in (_OP_DATA_END, _OP_FOOTER):
            break
        frames.append((data[pos], pos, end))
        pos = end
    return frames


def _string(data: memoryview, at: int, stop: int) -> tuple[str, int]:
    """A length-prefixed UTF-8 string of a record at ``at``: (text, position after it)."""
    (n,) = struct.unpack_from("<I", data, at)
    if at + 4 + n > stop:
        raise ValueError("string runs past the record")
    return bytes(data[at + 4 : at + 4 + n]).decode("utf-8"), at + 4 + n


def _parse_metadata(data: memoryview, body: int, end: int) -> str:
    """Parse a Metadata record's content strictly; return its name."""
    name, at = _string(data, body, end)
    (n,) = struct.unpack_from("<I", data, at)
    at += 4
    if at + n != end:
        raise ValueError("its map's length does not match the record length")
    while at < end:
        _, at = _string(data, at, end)
        _, at = _string(data, at, end)
    if at != end:
        raise ValueError("its map runs past the record")
    return name


def _check_attachment(data: memoryview, body: int, end: int) -> str:
    """Parse an Attachment record and verify its CRC; return its name."""
    at = body + 16  # log time, create time
    name, at = _string(data, at, end)
    _, at = _string(data, at, end)  # media type
    (n,) = struct.unpack_from("<Q", data, at)
    at += 8 + n
    if at + 4 != end:
        raise ValueError("its data length does not match the record length")
    (crc,) = struct.unpack_from("<I", data, at)
    if crc and zlib.crc32(data[body:at]) != crc:
        raise ValueError("CRC mismatch")
    return name


def _message_index_damage(data: memoryview, body: int, end: int,
                          chunk: tuple[int, _Decoded] | None) -> str | None:
    """Why a MessageIndex record is wrong (None: it parses and matches its chunk)."""
    if end - body < 6:
        return "too short for a message index"
    cid, n = struct.unpack_from("<HI", data, body)
    if body + 6 + n != end or n % 16:
        return "its entries' length does not match the record length"
    if chunk is None:
        return "it follows no chunk"
    i, dec = chunk
    if dec.reason is not None:
        return None  # the chunk itself is damaged (reported as such): nothing to compare
    entries = [struct.unpack_from("<QQ", data, body + 6 + 16 * k) for k in range(n // 16)]
    want = dec.index.get(cid, [])
    if not want and not entries:
        return None  # an empty index (some writers write one per channel)
    if not want:
        return f"chunk {i} holds no message of channel {cid}"
    if sorted(entries) == sorted(want):
        return None
    from collections import Counter

    wrong = sum((Counter(entries) - Counter(want)).values())
    return (f"{wrong} of its {len(entries)} entries match no message of chunk {i} (which "
            f"holds {len(want)} of the channel)")


def _check_records(data: memoryview, frames: list[tuple[int, int, int]],
                   chunks: dict[int, tuple[int, _Decoded]], topics: dict[int, str],
                   unverified: list[str]) -> list[RecordDamage]:
    """Check every record of the data section outside the chunks against what it says:
    message indexes against their chunk's messages, the chunk headers' time ranges
    against their messages, header / metadata / attachment records parsed strictly (and
    an attachment's own CRC). Records without a check of their own go to ``unverified``."""
    out: list[RecordDamage] = []
    last: tuple[int, _Decoded] | None = None
    for opcode, pos, end in frames:
        body = pos + 9
        try:
            if opcode == _OP_CHUNK or pos in chunks:  # (a chunk's opcode may be hit)
                last = chunks.get(pos)
                if last is None:
                    unverified.append(f"chunk at bytes {pos}-{end} (not in the summary)")
                    continue
                i, dec = last
                if dec.reason is None and dec.index:
                    times = [t for e in dec.index.values() for t, _ in e]
                    have = struct.unpack_from("<QQ", data, body)
                    if have != (min(times), max(times)):
                        out.append(RecordDamage(
                            f"header of chunk {i}", pos, body + 16,
                            f"time range {have[0]}-{have[1]} ns, its messages span "
                            f"{min(times)}-{max(times)} ns"))
                if dec.reason is None and not dec.has_crc:
                    unverified.append(f"chunk {i} at bytes {pos}-{end} (no CRC)")
            elif opcode == _OP_MESSAGE_INDEX:
                reason = _message_index_damage(data, body, end, last)
                if reason is not None:
                    cid = struct.unpack_from("<H", data, body)[0] if end - body >= 2 else -1
                    where = f" after chunk {last[0]}" if last is not None else ""
                    topic = f" ({topics[cid]})" if cid in topics else ""
                    out.append(RecordDamage(f"message index of channel {cid}{topic}{where}",
                                            pos, end, reason))
            elif opcode == _OP_HEADER:
                if pos != 8:
                    raise ValueError("a second header record")
                _, at = _string(data, body, end)  # profile
                _, at = _string(data, at, end)  # library
                if at != end:
                    raise ValueError("its strings do not fill the record")
                unverified.append(f"header at bytes {pos}-{end}")
            elif opcode == _OP_METADATA:
                name = _parse_metadata(data, body, end)
                unverified.append(f"metadata {name!r} at bytes {pos}-{end}")
            elif opcode == _OP_ATTACHMENT:
                _check_attachment(data, body, end)
            elif opcode in (_OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE) or opcode >= 0x80:
                unverified.append(f"record 0x{opcode:02x} at bytes {pos}-{end}")
            else:
                raise ValueError(f"opcode 0x{opcode:02x} is no data section record")
        except (struct.error, ValueError, UnicodeDecodeError) as exc:
            kind = {_OP_HEADER: "header", _OP_METADATA: "metadata record",
                    _OP_ATTACHMENT: "attachment"}.get(opcode, "record")
            reason = str(exc) if isinstance(exc, ValueError) and not isinstance(
                exc, UnicodeDecodeError) else f"does not parse ({type(exc).__name__})"
            out.append(RecordDamage(kind, pos, end, reason))
    if frames and frames[0][1] == 8 and frames[0][0] != _OP_HEADER:
        out.append(RecordDamage("header", 8, frames[0][2],
                                "the file does not start with a header record"))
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
    from_summary = False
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
                    from_summary = bool(refs)
                except Exception as exc:  # the mcap parser's errors have no common base
                    out.problems.append(f"summary unreadable ({type(exc).__name__})")
                    refs = []
    broken: list[RecordDamage] = []
    frames = _frames(view, stop, sorted(r.offset for r in refs) if from_summary else [],
                     broken)
    if not from_summary:
        refs = [_ChunkRef(pos, *struct.unpack_from("<QQ", view, pos + 9))
                for op, pos, end in frames if op == _OP_CHUNK and end - pos >= 9 + 16]
        by_offset = {r.offset: r for r in refs}
        last: _ChunkRef | None = None
        for op, pos, end in frames:
            if op == _OP_CHUNK:
                last = by_offset.get(pos)
            elif op == _OP_MESSAGE_INDEX and last is not None and end - pos >= 11:
                last.channels.add(struct.unpack_from("<H", view, pos + 9)[0])
    out.chunks = len(refs)
    out.chunk_offsets = sorted(r.offset for r in refs)
    decoded: dict[int, tuple[int, _Decoded]] = {}
    headers: list[RecordDamage] = []
    for i, ref in enumerate(refs):
        dec = _decode_chunk(view, ref)
        if dec.reason is not None and (alt := _decode_by_index(view, ref)) is not None:
            headers.append(RecordDamage(
                f"header of chunk {i}", ref.offset, alt[1],
                f"{dec.reason}; its data, read with the summary's chunk index, decodes and "
                "passes its CRC"))
            dec = alt[0]
        decoded[ref.offset] = (i, dec)
        out.chunks_with_crc += dec.has_crc
        topics.update({k: v for k, v in dec.topics.items() if k not in topics})
    out.damaged = [ChunkDamage(i, ref.offset, ref.start_ns, ref.end_ns,
                               tuple(sorted(topics.get(c, f"channel {c}") for c in ref.channels)),
                               dec.reason)
                   for ref in refs for i, dec in [decoded[ref.offset]] if dec.reason is not None]
    unverified: list[str] = []
    out.records = broken + headers + _check_records(view, frames, decoded, topics, unverified)
    out.records.sort(key=lambda r: r.offset)
    if out.data_crc == "mismatch" and not out.damaged and not out.records:
        out.problems.append(
            "data CRC mismatch that no record check locates: every chunk and message index "
            "checks out; the records without a check of their own are "
            + "; ".join(unverified or ["none"]))
    return out
