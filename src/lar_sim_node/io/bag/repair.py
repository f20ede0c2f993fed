"""Repair of a bag left by a killed recorder or a full disk (``lar bag repair``), in place.

The ``rosbags`` MCAP writer keeps the current chunk in memory and writes the summary and
``metadata.yaml`` only on close; :class:`~lar_sim_node.io.bag.writer.BagWriter` flushes
a complete chunk every period, so a recorder killed with SIGKILL leaves a file of whole
chunks plus a torn tail, without summary, footer or ``metadata.yaml``. The repair
truncates the storage file after its last complete record, appends a fresh summary
(schemas, channels, chunk indexes, statistics) and footer, and rebuilds
``metadata.yaml``; it needs almost no free space, so it also works after a full disk.

A finished file damaged outside its chunks (a message index, the header, a Metadata
record, a broken record frame, the summary: what
:func:`~lar_sim_node.io.bag.mcap_crc.check_mcap` reports besides damaged chunks) is
written anew from its readable records, with message indexes built from the chunks
themselves, beside the old file and renamed over it.
"""

from __future__ import annotations

import io
import os
import sqlite3
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from lar_sim_node.io.bag.errors import BagCorruptError, BagError, BagFormatError, BagPathError
from lar_sim_node.io.bag.info import bag_info
from lar_sim_node.io.bag.mcap_crc import McapCheck, check_mcap, seal_crcs
from lar_sim_node.io.bag.reader import require_mcap_file
from lar_sim_node.io.bag.storage import (
    check_not_being_written,
    default_typestore,
    ensure_type,
    release_reserve,
    storage_file,
)

__all__ = ["RepairReport", "repair_bag"]

_MCAP_MAGIC = b"\x89MCAP0\r\n"


@dataclass(frozen=True)
class RepairReport:
    """What :func:`repair_bag` did.

    Attributes
    ----------
    path : Path
        The bag folder.
    messages : int
        Messages readable after the repair.
    dropped_bytes : int
        Bytes cut from the end of the storage file (an incomplete record) [B].
    rebuilt_summary : bool
        True if the MCAP summary and footer were rewritten.
    rebuilt_metadata : bool
        True if ``metadata.yaml`` was (re)written.
    damaged : tuple of str
        Chunks whose CRC or decoding fails, one line each (index, byte offset, time range,
        topics, reason; :meth:`~lar_sim_node.io.bag.mcap_crc.ChunkDamage.describe`). Their
        messages cannot be restored; readers refuse them. Empty for a sound bag.
    rebuilt_records : tuple of str
        A finished file damaged outside its chunks (a message index, header or metadata
        record, the summary; found by :func:`~lar_sim_node.io.bag.mcap_crc.check_mcap`)
        is written anew from its readable records: one line per record rebuilt or
        dropped. Empty if the file was not rewritten.
    """

    path: Path
    messages: int
    dropped_bytes: int
    rebuilt_summary: bool
    rebuilt_metadata: bool
    damaged: tuple[str, ...] = ()
    rebuilt_records: tuple[str, ...] = ()



def repair_bag(path: str | Path) -> RepairReport:
    """Make a bag left by a killed recorder (or a full disk) readable again, in place.

    MCAP: every complete record up to the first damaged or truncated one is kept, the
    rest is cut off, and a summary section (schemas, channels, chunk indexes, metadata
    indexes, statistics) plus footer is appended, so the bag's Metadata records (its
    provenance) stay readable; ``metadata.yaml``'s ``custom_data`` is kept from the old
    file, or restored from those records. sqlite3: committed transactions are kept by
    sqlite itself. In both cases ``metadata.yaml`` is rebuilt from the readable messages.
    A finished MCAP file damaged outside its chunks (its data CRC fails although every
    chunk is sound, a message index does not match its chunk, the summary fails its CRC)
    is rewritten from its readable records (:func:`_rebuild_mcap`). A healthy bag is left
    unchanged (``metadata.yaml`` is written only if missing).

    Parameters
    ----------
    path : str or Path
        rosbag2 folder, or a bare ``.mcap`` file (repaired alone, no ``metadata.yaml``); a
        file that cannot be an MCAP file is a :class:`BagFormatError` (exit 2).

    Returns
    -------
    RepairReport
    """
    path = Path(path)
    if path.is_file():  # a bare storage file: repaired alone, no metadata.yaml
        if path.suffix != ".mcap":
            raise BagFormatError(f"bag {path} is neither a rosbag2 folder nor an .mcap file")
        require_mcap_file(path)
    elif not path.is_dir():
        raise BagPathError(f"bag {path} does not exist")
    sfile = storage_file(path)
    if path.is_dir():
        check_not_being_written(path)
        release_reserve(path)
    dropped = 0
    rebuilt = False
    damaged: tuple[str, ...] = ()
    records: tuple[str, ...] = ()
    if sfile.suffix == ".mcap":
        dropped, rebuilt = _repair_mcap(sfile)
        check = check_mcap(sfile)
        if _outside_damage(check):
            records = _rebuild_mcap(sfile, check, path if path.is_dir() else None)
            rebuilt = True
            check = check_mcap(sfile)
        damaged = tuple(d.describe() for d in check.damaged)
    meta = path / "metadata.yaml"
    wrote_meta = path.is_dir() and (rebuilt or not meta.is_file())
    if wrote_meta:
        _write_metadata(path, sfile, from_summary=bool(damaged))
    if damaged:  # the readers refuse the damaged chunks: count from the chunk indexes
        return RepairReport(path, _indexed_messages(sfile), dropped, rebuilt, wrote_meta,
                            damaged, records)
    info = bag_info(path)
    return RepairReport(path, info.message_count, dropped, rebuilt, wrote_meta, (), records)


def _summary_counts(sfile: Path, counts: dict[int, int]) -> tuple[dict[int, int], int, int]:
    """Per-channel message counts and first/last log time [ns] from an MCAP summary."""
    from mcap.reader import make_reader

    with sfile.open("rb") as fh:
        summary = make_reader(fh).get_summary()
    stats = summary.statistics if summary is not None else None
    if stats is None:
        return counts, 2**63 - 1, 0
    return ({cid: int(stats.channel_message_counts.get(cid, 0)) for cid in counts},
            int(stats.message_start_time), int(stats.message_end_time))


def _indexed_messages(sfile: Path) -> int:
    """Messages the summary statistics of an MCAP file count (0 if unreadable)."""
    from mcap.reader import make_reader

    try:
        with sfile.open("rb") as fh:
            summary = make_reader(fh).get_summary()
    except Exception:  # the mcap reader's errors have no common base
        return 0
    stats = summary.statistics if summary is not None else None
    return int(stats.message_count) if stats is not None else 0


def _read_record(buf: memoryview, pos: int) -> tuple[int, memoryview, int] | None:
    """Return (opcode, content, next position) of the record at ``pos``, None if truncated."""
    if pos + 9 > len(buf):
        return None
    opcode = buf[pos]
    (length,) = struct.unpack_from("<Q", buf, pos + 1)
    end = pos + 9 + length
    if end > len(buf):
        return None
    return opcode, buf[pos + 9 : end], end


@dataclass
class _ChunkScan:
    """One complete chunk found by the repair scan, with its message index."""

    start: int  # file offset of the chunk record [B]
    end: int  # file offset just past it [B]
    message_start_time: int
    message_end_time: int
    compression: str
    compressed_size: int
    uncompressed_size: int
    index: dict[int, list[tuple[int, int]]]  # channel -> [(log_time, offset in chunk)]
    index_records: list[tuple[int, int, int]] = field(default_factory=list)  # (cid, start, end)
    damaged: bool = False  # whole record, but its data fails to decode or its CRC


def _damaged_chunk(content: memoryview, pos: int, end: int) -> _ChunkScan:
    """A chunk whose record frame is whole but whose data is damaged, from its header."""
    start_ns, end_ns, usize, _, clen = struct.unpack_from("<QQQII", content, 0)
    compression = bytes(content[32 : 32 + clen]).decode("utf-8", "replace")
    (csize,) = struct.unpack_from("<Q", content, 32 + clen)
    return _ChunkScan(pos, end, start_ns, end_ns, compression, csize, usize, {}, damaged=True)


def _scan_chunk(content: memoryview, pos: int, end: int, scan: _McapScan) -> _ChunkScan:
    """Parse one chunk record; registers its schemas/channels/messages in ``scan``."""
    from mcap.data_stream import ReadDataStream
    from mcap.records import Channel, Chunk, Schema
    from mcap.stream_reader import get_chunk_data_stream

    chunk = Chunk.read(ReadDataStream(io.BytesIO(bytes(content))))
    stream, length = get_chunk_data_stream(chunk, validate_crc=True)
    inner = memoryview(stream.read(length))
    index: dict[int, list[tuple[int, int]]] = {}
    ipos = 0
    while ipos < len(inner):
        rec = _read_record(inner, ipos)
        if rec is None:
            raise ValueError("truncated record inside chunk")
        opcode, body, iend = rec
        if opcode == 0x03:
            schema = Schema.read(ReadDataStream(io.BytesIO(bytes(body))))
            scan.schemas[schema.id] = schema
        elif opcode == 0x04:
            channel = Channel.read(ReadDataStream(io.BytesIO(bytes(body))))
            scan.channels[channel.id] = channel
        elif opcode == 0x05:
            cid, _, log_time = struct.unpack_from("<HIQ", body, 0)
            index.setdefault(cid, []).append((log_time, ipos))
        ipos = iend
    return _ChunkScan(
        pos,
        end,
        chunk.message_start_time,
        chunk.message_end_time,
        chunk.compression,
        len(chunk.data),
        chunk.uncompressed_size,
        index,
    )


@dataclass
class _McapScan:
    """Everything the repair scan learnt about an unfinished MCAP file."""

    schemas: dict[int, Any] = field(default_factory=dict)
    channels: dict[int, Any] = field(default_factory=dict)
    chunks: list[_ChunkScan] = field(default_factory=list)
    metadata: list[tuple[int, int, str]] = field(default_factory=list)  # (offset, length, name)
    # (offset, length, log time, create time, data size, name, media type)
    attachments: list[tuple[int, int, int, int, int, str, str]] = field(default_factory=list)
    good_end: int = 8  # end of the last record that is kept [B]


def _scan_mcap(buf: memoryview) -> _McapScan:
    """Walk the records of an MCAP file up to the first truncated or damaged one."""
    from mcap.data_stream import ReadDataStream
    from mcap.records import Channel, Schema

    scan = _McapScan()
    pos = 8
    while (rec := _read_record(buf, pos)) is not None:
        opcode, content, end = rec
        try:
            if opcode == 0x03:
                schema = Schema.read(ReadDataStream(io.BytesIO(bytes(content))))
                scan.schemas[schema.id] = schema
            elif opcode == 0x04:
                channel = Channel.read(ReadDataStream(io.BytesIO(bytes(content))))
                scan.channels[channel.id] = channel
            elif opcode == 0x05:
                raise ValueError("unchunked messages are not written by our recorder")
            elif opcode == 0x06:
                try:
                    scan.chunks.append(_scan_chunk(content, pos, end, scan))
                except Exception:  # whole frame, bad content (CRC): keep it, later chunks too
                    scan.chunks.append(_damaged_chunk(content, pos, end))
            elif opcode == 0x0C:  # a Metadata record (the provenance, written first)
                (n,) = struct.unpack_from("<I", content, 0)
                name = bytes(content[4 : 4 + n]).decode()
                scan.metadata.append((pos, end - pos, name))
            elif opcode == 0x07:
                if not scan.chunks:
                    raise ValueError("message index before any chunk")
                (cid,) = struct.unpack_from("<H", content, 0)
                scan.chunks[-1].index_records.append((cid, pos, end))
                if scan.chunks[-1].damaged:  # its own records are unreadable: the index counts
                    scan.chunks[-1].index[cid] = [
                        struct.unpack_from("<QQ", content, 6 + 16 * k)
                        for k in range((len(content) - 6) // 16)]
            elif opcode in (0x0F, 0x02):  # data end / footer: an old summary follows
                break
        except Exception:  # any parse failure marks the start of the damaged tail
            break
        pos = end
        scan.good_end = end
    return scan


def _repair_mcap(sfile: Path) -> tuple[int, bool]:
    """Repair an MCAP file in place; returns (dropped bytes, summary rewritten).

    Keeps every complete chunk (and the message indexes written after it), cuts the
    rest, writes the last chunk's message index if it was lost, then appends the data
    end record, the summary (schemas, channels, chunk indexes, statistics, summary
    offsets) and the footer.
    """
    from mcap.data_stream import RecordBuilder
    from mcap.records import Header, MessageIndex

    data = sfile.read_bytes()
    if len(data) < 8 or data[:8] != _MCAP_MAGIC:
        raise BagCorruptError(f"{sfile} is not an MCAP file (bad magic)")
    if len(data) >= 16 and data[-8:] == _MCAP_MAGIC:
        return 0, False  # complete file with footer
    scan = _scan_mcap(memoryview(data))
    cut = scan.good_end
    builder = RecordBuilder()
    if cut == 8:  # not even the header record survived
        Header(profile="ros2", library="lar bag repair").write(builder)
    if scan.chunks and set(c for c, _, _ in scan.chunks[-1].index_records) != set(
        scan.chunks[-1].index
    ):
        last = scan.chunks[-1]  # its message index is incomplete: write it anew
        cut = last.end
        last.index_records = []
        for cid, entries in sorted(last.index.items()):
            start = cut + builder.count
            MessageIndex(channel_id=cid, records=entries).write(builder)
            last.index_records.append((cid, start, cut + builder.count))
    dropped = len(data) - cut
    _write_summary(builder, cut, scan)
    tail = builder.end() + _MCAP_MAGIC
    with sfile.open("r+b") as fh:
        fh.truncate(cut)
        fh.seek(cut)
        fh.write(tail)
        fh.flush()
        os.fsync(fh.fileno())
    seal_crcs(sfile)
    return dropped, True


def _write_summary(builder: Any, base: int, scan: _McapScan) -> None:
    """Append the data end record, the summary (schemas, channels, chunk indexes, metadata
    and attachment indexes, statistics, summary offsets) and the footer of ``scan`` to
    ``builder``, whose first byte lies at file offset ``base``."""
    from mcap.records import (
        AttachmentIndex,
        ChunkIndex,
        DataEnd,
        Footer,
        MetadataIndex,
        Statistics,
        SummaryOffset,
    )

    DataEnd(data_section_crc=0).write(builder)
    summary_start = base + builder.count
    chunk_index = [
        ChunkIndex(
            message_start_time=c.message_start_time if c.index else 0,
            message_end_time=c.message_end_time if c.index else 0,
            chunk_start_offset=c.start,
            chunk_length=c.end - c.start,
            message_index_offsets={cid: s for cid, s, _ in c.index_records},
            message_index_length=sum(e - s for _, s, e in c.index_records),
            compression=c.compression,
            compressed_size=c.compressed_size,
            uncompressed_size=c.uncompressed_size,
        )
        for c in scan.chunks
    ]
    groups: list[tuple[int, int, int]] = []
    records: tuple[tuple[int, list[Any]], ...] = (
        (0x03, list(scan.schemas.values())),
        (0x04, list(scan.channels.values())),
        (0x08, chunk_index),
        (0x0D, [MetadataIndex(offset=o, length=n, name=name) for o, n, name in scan.metadata]),
        (0x0A, [AttachmentIndex(offset=o, length=n, log_time=t, create_time=c, data_size=z,
                                name=name, media_type=media)
                for o, n, t, c, z, name, media in scan.attachments]),
    )
    for opcode, group in records:
        start = builder.count
        for record in group:
            record.write(builder)
        if builder.count > start:
            groups.append((opcode, base + start, builder.count - start))
    counts: dict[int, int] = {}
    times = [t for c in scan.chunks for e in c.index.values() for t, _ in e]
    for c in scan.chunks:
        for cid, entries in c.index.items():
            counts[cid] = counts.get(cid, 0) + len(entries)
    start = builder.count
    Statistics(
        message_count=len(times),
        schema_count=len(scan.schemas),
        channel_count=len(scan.channels),
        attachment_count=len(scan.attachments),
        metadata_count=len(scan.metadata),
        chunk_count=len(chunk_index),
        message_start_time=min(times, default=0),
        message_end_time=max(times, default=0),
        channel_message_counts=dict(sorted(counts.items())),
    ).write(builder)
    groups.append((0x0B, base + start, builder.count - start))
    offsets_start = base + builder.count
    for opcode, gstart, glen in groups:
        SummaryOffset(group_opcode=opcode, group_start=gstart, group_length=glen).write(builder)
    Footer(summary_start=summary_start, summary_offset_start=offsets_start, summary_crc=0).write(
        builder
    )


def _outside_damage(check: McapCheck) -> bool:
    """True if a finished MCAP file is damaged outside its chunks: a record that fails its
    check, a summary that fails its CRC or cannot be read, or a data CRC mismatch that no
    damaged chunk explains."""
    return bool(check.records or check.problems or check.summary_crc == "mismatch"
                or (check.data_crc == "mismatch" and not check.damaged))


def _rebuild_mcap(sfile: Path, check: McapCheck, folder: Path | None) -> tuple[str, ...]:
    """Write an MCAP file anew from its readable records; return what was rebuilt.

    The header, schemas, channels, Metadata and Attachment records that parse are kept;
    every chunk that decodes is kept (its header's time range taken from its messages; a
    header that fails is written anew from the summary's chunk index when the data, read
    with it, passes the CRC) with message indexes built from its records; a damaged chunk
    is kept as it is, with the message indexes written after it (its messages stay
    counted, and refused); a record that does not parse is dropped and the walk goes on
    at the next chunk or Metadata record the summary indexes. A Metadata record dropped
    so is written again from the ``<name>.<key>`` entries of the bag ``folder``'s
    ``metadata.yaml`` ``custom_data``, if it has them. Then a fresh summary and footer,
    and both CRCs. The new file is written beside the old one and renamed over it (the
    repair needs the file's size free); if a chunk the check found is not found again,
    :class:`BagCorruptError` is raised and the file is left as it is.
    """
    from mcap.data_stream import ReadDataStream, RecordBuilder
    from mcap.records import Attachment, Channel, Chunk, Header, MessageIndex, Metadata, Schema

    def parse(cls: Any, content: memoryview) -> Any:
        return cls.read(ReadDataStream(io.BytesIO(bytes(content))))

    data = memoryview(sfile.read_bytes())
    scan = _McapScan()
    builder = RecordBuilder()  # the file after its magic: offset = 8 + builder.count
    notes: list[str] = [f"damaged: {r.describe()}" for r in check.records]
    notes += [f"damaged: {p}" for p in check.problems]
    if check.summary_crc == "mismatch":
        notes.append("damaged: the summary (its CRC fails); rebuilt")
    lost_metadata = False
    head = _read_record(data, 8)
    try:
        header = parse(Header, head[1]) if head is not None and head[0] == 0x01 else None
    except Exception:  # the mcap parser's errors have no common base
        header = None
    (header or Header(profile="ros2", library="lar bag repair")).write(builder)
    indexed = _indexed_chunks(sfile) if check.summary_crc != "mismatch" else {}
    chunk_len = {at: ci.chunk_length for at, ci in indexed.items()}
    resync = sorted({*check.chunk_offsets, *chunk_len, *_indexed_metadata(sfile, check)})
    last: _ChunkScan | None = None
    pos = 8
    while pos + 9 <= len(data):
        rec = _read_record(data, pos)
        if pos in chunk_len and (rec is None or rec[0] != 0x06 or rec[2] - pos != chunk_len[pos]):
            end = pos + chunk_len[pos]  # a damaged chunk frame: its length from the summary
            rec = (0x06, data[pos + 9 : end], end) if end <= len(data) else None
            if rec is not None:
                notes.append(f"rebuilt: the record frame of the chunk at byte {pos} (from the "
                             "summary's chunk index)")
        if rec is None:
            nxt = min((r for r in resync if r > pos), default=len(data))
            notes.append(f"dropped: bytes {pos}-{nxt} (a record frame runs past the file)")
            pos = nxt
            continue
        opcode, content, end = rec
        if opcode in (0x0F, 0x02):  # data end / footer: the old summary follows
            break
        at = 8 + builder.count
        try:
            if opcode == 0x01:
                pass  # the header is written first
            elif opcode in (0x03, 0x04):
                record = parse({0x03: Schema, 0x04: Channel}[opcode], content)
                (scan.schemas if opcode == 0x03 else scan.channels)[record.id] = record
                record.write(builder)
            elif opcode == 0x06 or pos in indexed:
                sound = _sound_chunk(content, at, indexed.get(pos), scan)
                if sound is None:  # whole frame, bad content (CRC): kept as it is
                    ci = indexed.get(pos)
                    try:
                        last = _damaged_chunk(content, at, 0)
                    except struct.error:  # its header is hit too: the summary's figures
                        if ci is None:
                            raise
                        last = _ChunkScan(at, 0, ci.message_start_time, ci.message_end_time,
                                          ci.compression, ci.compressed_size,
                                          ci.uncompressed_size, {}, damaged=True)
                    builder.write(bytes(data[pos:end]))
                else:
                    content, last = sound
                    chunk = parse(Chunk, content)
                    times = [t for e in last.index.values() for t, _ in e]
                    chunk.message_start_time = min(times, default=0)
                    chunk.message_end_time = max(times, default=0)
                    last.message_start_time = chunk.message_start_time
                    last.message_end_time = chunk.message_end_time
                    chunk.write(builder)
                    last.end = 8 + builder.count
                    for cid, entries in last.index.items():
                        start = 8 + builder.count
                        MessageIndex(channel_id=cid, records=entries).write(builder)
                        last.index_records.append((cid, start, 8 + builder.count))
                last.end = last.end or 8 + builder.count
                scan.chunks.append(last)
            elif opcode == 0x07:
                if last is not None and last.damaged:  # the index counts its messages
                    (cid,) = struct.unpack_from("<H", content, 0)
                    entries = parse(MessageIndex, content).records
                    builder.write(bytes(data[pos:end]))
                    last.index[cid] = entries
                    last.index_records.append((cid, at, 8 + builder.count))
                # else: built anew from the chunk's own records
            elif opcode == 0x0C:
                meta = parse(Metadata, content)
                builder.write(bytes(data[pos:end]))
                scan.metadata.append((at, end - pos, meta.name))
            elif opcode == 0x09:
                att = parse(Attachment, content)
                if zlib.crc32(content[:-4]) != struct.unpack_from("<I", content,
                                                                   len(content) - 4)[0]:
                    raise ValueError("attachment CRC mismatch")
                builder.write(bytes(data[pos:end]))
                scan.attachments.append((at, end - pos, att.log_time, att.create_time,
                                         len(att.data), att.name, att.media_type))
            else:
                raise ValueError(f"opcode 0x{opcode:02x} is no record lar keeps")
        except Exception as exc:  # the mcap parser's errors have no common base
            lost_metadata = lost_metadata or opcode == 0x0C
            notes.append(f"dropped: record 0x{opcode:02x} at bytes {pos}-{end} "
                         f"({str(exc) or type(exc).__name__})")
        pos = end
    if lost_metadata and folder is not None:
        notes += _restore_metadata(builder, scan, folder)
    if len(scan.chunks) < check.chunks:
        raise BagCorruptError(
            f"bag file {sfile}: {check.chunks - len(scan.chunks)} of its {check.chunks} chunks "
            "cannot be found again past a damaged record frame; the file is left as it is "
            f"({'; '.join(notes)})")
    _write_summary(builder, 8, scan)
    tmp = sfile.with_name(sfile.name + ".repair")
    with tmp.open("wb") as fh:
        fh.write(_MCAP_MAGIC + builder.end() + _MCAP_MAGIC)
        fh.flush()
        os.fsync(fh.fileno())
    seal_crcs(tmp)
    tmp.replace(sfile)
    return tuple(notes)


def _restore_metadata(builder: Any, scan: _McapScan, folder: Path) -> list[str]:
    """Write the Metadata records named in ``metadata.yaml``'s ``custom_data``
    (``<name>.<key>`` entries) that the file no longer holds; return what was restored."""
    from mcap.records import Metadata

    meta = folder / "metadata.yaml"
    try:
        doc = yaml.safe_load(meta.read_text()) if meta.is_file() else None
    except (OSError, yaml.YAMLError):
        return []
    custom = ((doc or {}).get("rosbag2_bagfile_information") or {}).get("custom_data") or {}
    have = {name for _, _, name in scan.metadata}
    records: dict[str, dict[str, str]] = {}
    for key, value in custom.items():
        name, dot, sub = str(key).partition(".")
        if dot and name not in have:
            records.setdefault(name, {})[sub] = str(value)
    out = []
    for name, values in records.items():
        at = 8 + builder.count
        Metadata(name=name, metadata=values).write(builder)
        scan.metadata.append((at, 8 + builder.count - at, name))
        out.append(f"restored: metadata {name!r} ({len(values)} entries) from metadata.yaml")
    return out


def _sound_chunk(content: memoryview, at: int, index: Any,
                 scan: _McapScan) -> tuple[memoryview, _ChunkScan] | None:
    """(content, scan) of a chunk record that decodes and passes its CRC, None if not.

    A chunk whose header fails is tried again with the compression and sizes of the
    summary's chunk index ``index`` (its CRC from the header, which must be written).
    """
    from mcap.data_stream import RecordBuilder
    from mcap.records import Chunk

    try:
        return content, _scan_chunk(content, at, 0, scan)
    except Exception:  # the mcap parser's errors have no common base
        pass
    if index is None or len(content) < 28:
        return None
    (crc,) = struct.unpack_from("<I", content, 24)
    start = 32 + len(index.compression.encode()) + 8
    if crc == 0 or start + index.compressed_size != len(content):
        return None
    builder = RecordBuilder()
    Chunk(message_start_time=0, message_end_time=0, uncompressed_size=index.uncompressed_size,
          uncompressed_crc=crc, compression=index.compression,
          data=bytes(content[start:])).write(builder)
    fixed = memoryview(builder.end())[9:]
    try:
        return fixed, _scan_chunk(fixed, at, 0, scan)
    except Exception:  # the mcap parser's errors have no common base
        return None


def _indexed_chunks(sfile: Path) -> dict[int, Any]:
    """File offset → ChunkIndex record of every chunk the summary indexes ({} if none)."""
    from mcap.reader import make_reader

    try:
        with sfile.open("rb") as fh:
            summary = make_reader(fh).get_summary()
    except Exception:  # the mcap reader's errors have no common base
        return {}
    if summary is None:
        return {}
    return {ci.chunk_start_offset: ci for ci in summary.chunk_indexes}


def _indexed_metadata(sfile: Path, check: McapCheck) -> list[int]:
    """File offsets of the Metadata records the summary indexes ([] if none)."""
    from mcap.reader import make_reader

    if check.summary_crc == "mismatch":
        return []
    try:
        with sfile.open("rb") as fh:
            summary = make_reader(fh).get_summary()
    except Exception:  # the mcap reader's errors have no common base
        return []
    return [] if summary is None else [m.offset for m in summary.metadata_indexes]


def _type_hash(msgtype: str) -> str:
    """RIHS01 hash of ``msgtype`` from the typestore ('' if unknown)."""
    try:
        ensure_type(default_typestore(), msgtype)
        return str(default_typestore().hash_rihs01(msgtype))
    except (BagError, KeyError):
        return ""


def _custom_data(path: Path, sfile: Path) -> dict[str, str]:
    """``custom_data`` to keep: the old ``metadata.yaml``'s, else ``<name>.<key>`` of the
    storage file's own Metadata records (the provenance a killed recorder wrote first)."""
    meta = path / "metadata.yaml"
    if meta.is_file():
        try:
            doc = yaml.safe_load(meta.read_text()) or {}
            old = (doc.get("rosbag2_bagfile_information") or {}).get("custom_data") or {}
            if old:
                return {str(k): str(v) for k, v in old.items() if k != "repaired_by"}
        except yaml.YAMLError:
            pass
    if sfile.suffix != ".mcap":
        return {}
    from lar_sim_node.io.bag.mcap_meta import read_metadata

    try:
        records = read_metadata(sfile)
    except Exception:  # an unreadable record: nothing to keep
        return {}
    return {f"{name}.{k}": v for name, values in records.items() if name != "rosbag2"
            for k, v in values.items()}


def _write_metadata(path: Path, sfile: Path, *, from_summary: bool = False) -> None:
    """Write ``metadata.yaml`` (rosbag2 version 9) describing the storage file: counts and
    times from reading every message, or (``from_summary``: damaged chunks the reader
    refuses) from the MCAP summary's statistics."""
    from rosbags.rosbag2 import Reader, ReaderError
    from rosbags.rosbag2.metadata import dump_qos_v9

    try:
        reader = Reader(sfile)
        reader.open()
    except (ReaderError, sqlite3.DatabaseError, struct.error, ValueError) as exc:
        raise BagCorruptError(
            f"bag {path}: storage file {sfile.name} is unreadable: {exc}"
        ) from None
    try:
        conns = list(reader.connections)
        counts = {c.id: 0 for c in conns}
        t_min, t_max = 2**63 - 1, 0
        if from_summary:
            counts, t_min, t_max = _summary_counts(sfile, counts)
        for conn, t_ns, _ in () if from_summary else reader.messages():
            counts[conn.id] += 1
            t_min, t_max = min(t_min, t_ns), max(t_max, t_ns)
    except (ReaderError, sqlite3.DatabaseError, struct.error, ValueError) as exc:
        raise BagCorruptError(f"bag {path}: storage file {sfile.name} is damaged: {exc}") from None
    finally:
        reader.close()
    total = sum(counts.values())
    start = t_min if total else 0
    duration = max(0, t_max - t_min) if total else 0
    info = {
        "version": 9,
        "storage_identifier": "mcap" if sfile.suffix == ".mcap" else "sqlite3",
        "relative_file_paths": [sfile.name],
        "duration": {"nanoseconds": duration},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": total,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": c.topic,
                    "type": c.msgtype,
                    "serialization_format": c.ext.serialization_format,
                    "offered_qos_profiles": dump_qos_v9(list(c.ext.offered_qos_profiles)),
                    "type_description_hash": c.digest or _type_hash(c.msgtype),
                },
                "message_count": counts[c.id],
            }
            for c in conns
        ],
        "compression_format": "",
        "compression_mode": "",
        "files": [
            {
                "path": sfile.name,
                "starting_time": {"nanoseconds_since_epoch": start},
                "duration": {"nanoseconds": duration},
                "message_count": total,
            }
        ],
        "custom_data": {**_custom_data(path, sfile), "repaired_by": "lar bag repair"},
        "ros_distro": "rosbags",
    }
    tmp = path / "metadata.yaml.tmp"
    tmp.write_text(yaml.safe_dump({"rosbag2_bagfile_information": info}, sort_keys=False), "utf8")
    tmp.replace(path / "metadata.yaml")
