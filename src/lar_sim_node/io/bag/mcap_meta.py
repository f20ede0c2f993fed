"""MCAP metadata records of a bag: written first, indexed in the summary, read back.

A bag's provenance (scenario, seed, controller, version, ``params.yaml``, see
:mod:`lar_sim_node.io.provenance`) travels in MCAP *Metadata* records (opcode 0x0C,
a name and a string → string map). :class:`~lar_sim_node.io.bag.writer.BagWriter`
writes them right after the file header, before the first chunk, so a bag of a killed
recorder still holds them; the ``rosbags`` writer's summary indexes only its own
``rosbag2`` record, so :func:`index_metadata` rewrites the summary on close with a
*MetadataIndex* for each of ours (what ``mcap``'s seeking reader, Foxglove and
``ros2 bag`` use to find them). :func:`read_metadata` reads them with the ``mcap``
package, independently of ``rosbags``.
"""

from __future__ import annotations

import io
import os
import struct
from collections.abc import Mapping
from pathlib import Path
from typing import IO, Any

__all__ = ["MetadataRef", "index_metadata", "read_metadata", "write_metadata_record"]

_MAGIC = b"\x89MCAP0\r\n"
_FOOTER_LEN = 1 + 8 + 20  # opcode, record length, summary_start, offset_start, crc

MetadataRef = tuple[int, int, str]
"""(file offset [B], record length [B], name) of a Metadata record."""


def write_metadata_record(fh: IO[bytes], name: str, values: Mapping[str, str]) -> MetadataRef:
    """Append one Metadata record at the current position of ``fh``; return its place."""
    from mcap.data_stream import RecordBuilder
    from mcap.records import Metadata

    builder = RecordBuilder()
    Metadata(name=name, metadata={str(k): str(v) for k, v in values.items()}).write(builder)
    data = builder.end()
    offset = fh.tell()
    fh.write(data)
    return offset, len(data), name


def _summary_records(data: bytes, summary_start: int) -> list[Any]:
    """Parsed records of the summary section (up to, without, the footer)."""
    from mcap.records import Footer, SummaryOffset
    from mcap.stream_reader import StreamReader

    reader = StreamReader(io.BytesIO(data[summary_start:]), skip_magic=True)
    out = []
    for rec in reader.records:
        if isinstance(rec, Footer):
            break
        if not isinstance(rec, SummaryOffset):  # rebuilt from the groups
            out.append(rec)
    return out


def index_metadata(sfile: str | Path, refs: list[MetadataRef]) -> None:
    """Add a MetadataIndex for every record of ``refs`` to the summary of a closed MCAP
    file (in place; the statistics' metadata count follows).

    The summary section is parsed, the indexes appended to the metadata index group,
    and summary, summary offsets and footer are written anew after the data end record.
    """
    from mcap.data_stream import RecordBuilder
    from mcap.opcode import Opcode
    from mcap.records import Footer, MetadataIndex, Statistics, SummaryOffset

    if not refs:
        return
    sfile = Path(sfile)
    with sfile.open("r+b") as fh:
        size = fh.seek(0, os.SEEK_END)
        fh.seek(size - len(_MAGIC) - _FOOTER_LEN)
        tail = fh.read()
        if tail[-len(_MAGIC):] != _MAGIC or tail[0] != Opcode.FOOTER:
            raise ValueError(f"{sfile}: no MCAP footer")
        summary_start, _, _ = struct.unpack_from("<QQI", tail, 9)
        fh.seek(summary_start)
        summary = fh.read(size - summary_start)
        records = _summary_records(summary, 0)
        have = {(r.offset, r.name) for r in records if isinstance(r, MetadataIndex)}
        records += [MetadataIndex(offset=o, length=n, name=name) for o, n, name in refs
                    if (o, name) not in have]
        for r in records:
            if isinstance(r, Statistics):
                r.metadata_count = sum(isinstance(x, MetadataIndex) for x in records)
        # one group per opcode, in the order the summary had them (statistics last)
        order: list[int] = []
        groups: dict[int, list[Any]] = {}
        for r in records:
            op = int(_opcode_of(r))
            if op not in groups:
                order.append(op)
                groups[op] = []
            groups[op].append(r)
        if int(Opcode.STATISTICS) in order:
            order.remove(int(Opcode.STATISTICS))
            order.append(int(Opcode.STATISTICS))
        builder = RecordBuilder()
        spans: list[tuple[int, int, int]] = []
        for op in order:
            start = builder.count
            for r in groups[op]:
                r.write(builder)
            spans.append((op, summary_start + start, builder.count - start))
        offsets_start = summary_start + builder.count
        for op, start, length in spans:
            SummaryOffset(group_opcode=op, group_start=start, group_length=length).write(builder)
        Footer(summary_start=summary_start, summary_offset_start=offsets_start,
               summary_crc=0).write(builder)
        fh.seek(summary_start)
        fh.truncate()
        fh.write(builder.end() + _MAGIC)
        fh.flush()
        os.fsync(fh.fileno())


def _opcode_of(record: Any) -> int:
    from mcap.opcode import Opcode
    from mcap.records import (
        AttachmentIndex,
        Channel,
        ChunkIndex,
        MetadataIndex,
        Schema,
        Statistics,
    )

    table = {Schema: Opcode.SCHEMA, Channel: Opcode.CHANNEL, ChunkIndex: Opcode.CHUNK_INDEX,
             AttachmentIndex: Opcode.ATTACHMENT_INDEX, MetadataIndex: Opcode.METADATA_INDEX,
             Statistics: Opcode.STATISTICS}
    return int(table[type(record)])


def read_metadata(sfile: str | Path) -> dict[str, dict[str, str]]:
    """Every Metadata record of an MCAP file, by name (read with the ``mcap`` package:
    the summary's indexes, or a scan of the file when it has no summary)."""
    from mcap.reader import make_reader

    out: dict[str, dict[str, str]] = {}
    with Path(sfile).open("rb") as fh:
        for rec in make_reader(fh).iter_metadata():
            out[rec.name] = dict(rec.metadata)
    return out
