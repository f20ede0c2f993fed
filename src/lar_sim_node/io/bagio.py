"""rosbag2 folders on disk: writing serialized messages, inspecting, reading, repairing.

Pure Python over the ``rosbags`` library (no rclpy): the recorder node hands in the CDR
bytes that an rclpy ``raw=True`` subscription delivers, the player reads them back and
republishes them unchanged. A bag is a folder with ``metadata.yaml`` and one storage
file, MCAP (``<name>.mcap``, the default, readable by ROS 2 ``ros2 bag`` and Foxglove) or
sqlite3 (``<name>.db3``).

Durability
----------
The ``rosbags`` MCAP writer keeps the current chunk in memory (up to 1 MiB) and writes
the summary and ``metadata.yaml`` only on close. :class:`BagWriter` therefore closes the
chunk and flushes the file every ``flush_period_s`` (1 s by default; sqlite3: commits the
transaction), so a recorder killed with SIGKILL loses at most the last period. Such a bag
has no summary, footer or ``metadata.yaml``; :func:`repair_bag` (``lar bag repair``)
truncates the storage file after its last complete record, appends a fresh summary
(schemas, channels, chunk indexes, statistics) and footer in place, and rebuilds
``metadata.yaml`` -- it needs almost no free space, so it also works after a full disk.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import functools
import io
import math
import os
import sqlite3
import struct
import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from lar_sim_node.errors import LarError

if TYPE_CHECKING:
    from rosbags.interfaces import Connection, Qos
    from rosbags.rosbag2 import Writer
    from rosbags.typesys.store import Typestore

__all__ = [
    "BagCorruptError",
    "BagDiskFullError",
    "BagError",
    "BagExistsError",
    "BagInfo",
    "BagMessage",
    "BagPathError",
    "BagWriter",
    "RepairReport",
    "StorageFormat",
    "TopicInfo",
    "bag_info",
    "bag_offered_qos",
    "bag_topics",
    "default_typestore",
    "read_messages",
    "repair_bag",
    "serialize",
]

_MCAP_MAGIC = b"\x89MCAP0\r\n"
_DISK_FULL_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG}
RESERVE_NAME = ".lar_reserve"
"""File that holds back disk space for finalising or repairing a bag after a full disk."""
RESERVE_BYTES = 1024 * 1024


class BagError(LarError, RuntimeError):
    """A bag cannot be written or read."""


class BagExistsError(BagError):
    """The output bag folder exists already (bags are never overwritten)."""


class BagPathError(BagError):
    """The bag path cannot be created or opened (permissions, missing, not a folder)."""


class BagDiskFullError(BagError):
    """The disk (or the file-size limit) filled up while writing; earlier data stays readable."""


class BagCorruptError(BagError):
    """A bag is damaged, truncated or not a rosbag2 folder."""


class StorageFormat(Enum):
    """rosbag2 storage plugin of a bag."""

    MCAP = "mcap"
    SQLITE3 = "sqlite3"


@functools.cache
def default_typestore() -> Typestore:
    """Return the rosbags typestore of ROS 2 Kilted (the wheels we run), else the latest."""
    from rosbags.typesys import Stores, get_typestore

    store = getattr(Stores, "ROS2_KILTED", None) or Stores.LATEST
    return get_typestore(store)


def serialize(msg: Any, msgtype: str, typestore: Typestore | None = None) -> bytes:
    """CDR bytes of a rosbags message object, padded to a multiple of 4 bytes.

    Fast DDS carries serialized payloads padded to 4 bytes, so the padded form is what a
    recorder receives; bags we write ourselves (flight import, tests) then replay and
    re-record byte-identically. Deserializers ignore the trailing padding.
    """
    ts = typestore if typestore is not None else default_typestore()
    data = bytes(ts.serialize_cdr(msg, msgtype))
    return data + bytes(-len(data) % 4)


def _ensure_type(typestore: Typestore, msgtype: str) -> None:
    """Register ``msgtype`` (and its dependencies) from the installed ``share/*/msg`` files.

    Only needed for types the bundled typestore does not know; raises :class:`BagError`
    when no definition can be found.
    """
    if msgtype in typestore.fielddefs:
        return
    from rosbags.typesys import get_types_from_msg

    pkg, _, name = msgtype.partition("/msg/")
    candidates = [Path(p) / "share" / pkg / "msg" / f"{name}.msg" for p in (sys.prefix, "/opt/ros")]
    for path in candidates:
        if path.is_file():
            types = get_types_from_msg(path.read_text(), msgtype)
            typestore.register(types)
            return
    msg = (
        f"message type {msgtype!r} is unknown to the ROS 2 typestore and no "
        f"{pkg}/msg/{name}.msg was found under {sys.prefix}/share"
    )
    raise BagError(msg)


def _wrap_write_error(path: Path, exc: OSError, n_written: int) -> BagError:
    if exc.errno in _DISK_FULL_ERRNOS:
        return BagDiskFullError(
            f"bag {path}: disk full at message {n_written} ({exc.strerror}); "
            "the messages up to the last flush stay readable"
        )
    return BagPathError(f"bag {path}: write failed after {n_written} messages: {exc}")


class BagWriter:
    """Write serialized (CDR) messages into a new rosbag2 folder.

    Parameters
    ----------
    path : str or Path
        Bag folder to create; it must not exist (its parent is created if missing).
    storage : StorageFormat
        ``MCAP`` (default) or ``SQLITE3``.
    flush_period_s : float
        Maximum wall time between flushes of written messages to the file [s]; a killed
        process loses at most this much (plus what the kernel has not yet written).
    typestore : rosbags Typestore, optional
        Source of message definitions and type hashes; default :func:`default_typestore`.

    Notes
    -----
    Connections are added lazily on the first message of a topic, or explicitly with
    :meth:`add_topic` to record the publishers' QoS profiles. Use as a context manager;
    :meth:`close` writes the MCAP summary and ``metadata.yaml``.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        storage: StorageFormat = StorageFormat.MCAP,
        flush_period_s: float = 1.0,
        typestore: Typestore | None = None,
    ) -> None:
        self.path = Path(path)
        self.storage = storage
        self.flush_period_s = float(flush_period_s)
        self.typestore = typestore if typestore is not None else default_typestore()
        self._writer: Writer | None = None
        self._connections: dict[tuple[str, str], Connection] = {}
        self._counts: dict[str, int] = {}
        self._n_written = 0
        self._last_flush = time.monotonic()
        self._failed = False
        self._lock: io.BufferedWriter | None = None

    # -- life cycle -------------------------------------------------------------------
    def open(self) -> BagWriter:
        """Create the bag folder and storage file; returns ``self``."""
        from rosbags.rosbag2 import StoragePlugin, Writer, WriterError

        if self.path.exists():
            raise BagExistsError(f"bag {self.path} exists already; not overwriting it")
        parent = self.path.parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise BagPathError(
                f"bag {self.path}: cannot create folder {parent}: {exc.strerror}"
            ) from None
        if not os.access(parent, os.W_OK | os.X_OK):
            raise BagPathError(f"bag {self.path}: folder {parent} is not writable")
        plugin = StoragePlugin.MCAP if self.storage is StorageFormat.MCAP else StoragePlugin.SQLITE3
        writer = Writer(self.path, version=9, storage_plugin=plugin)
        try:
            writer.open()
        except WriterError as exc:
            raise BagExistsError(f"bag {self.path}: {exc}") from None
        except OSError as exc:
            raise _wrap_write_error(self.path, exc, 0) from None
        self._writer = writer
        try:
            # the reserve doubles as the "being written" lock that repair_bag respects
            self._lock = (self.path / RESERVE_NAME).open("wb")
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            self._lock.write(bytes(RESERVE_BYTES))
            self._lock.flush()
        except OSError as exc:
            self._unlock()
            writer.abort()
            raise _wrap_write_error(self.path, exc, 0) from None
        self._last_flush = time.monotonic()
        return self

    def __enter__(self) -> BagWriter:
        return self.open()

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    @property
    def is_open(self) -> bool:
        """True between :meth:`open` and :meth:`close`."""
        return self._writer is not None

    @property
    def counts(self) -> dict[str, int]:
        """Messages written per topic so far."""
        return dict(self._counts)

    @property
    def message_count(self) -> int:
        """Messages written so far (all topics)."""
        return self._n_written

    # -- writing ----------------------------------------------------------------------
    def add_topic(
        self, topic: str, msgtype: str, qos: Sequence[Qos] = (), *, msgdef: str | None = None
    ) -> Connection:
        """Add (or return the existing) connection for ``topic`` with ``msgtype``.

        Parameters
        ----------
        topic : str
            Topic name, e.g. ``/lar/gps/platform``.
        msgtype : str
            ROS 2 type name ``pkg/msg/Type``.
        qos : sequence of rosbags Qos
            Offered QoS profiles of the publishers (stored in the metadata, used by the player).
        msgdef : str, optional
            Message definition text; default from the typestore.
        """
        key = (topic, msgtype)
        conn = self._connections.get(key)
        if conn is not None:
            return conn
        writer = self._require_open()
        kwargs: dict[str, Any] = {"offered_qos_profiles": list(qos)}
        if msgdef is None:
            _ensure_type(self.typestore, msgtype)
            kwargs["typestore"] = self.typestore
        else:
            kwargs["msgdef"] = msgdef
            kwargs["rihs01"] = "RIHS01_" + "0" * 64
        try:
            conn = writer.add_connection(topic, msgtype, **kwargs)
        except OSError as exc:
            raise self._fail(exc) from None
        self._connections[key] = conn
        self._counts.setdefault(topic, 0)
        return conn

    def write(self, topic: str, msgtype: str, t_ns: int, data: bytes | memoryview) -> None:
        """Write one serialized message.

        Parameters
        ----------
        topic, msgtype : str
            Topic and ROS 2 type (the connection is added on first use).
        t_ns : int
            Receive (log) timestamp [ns].
        data : bytes
            CDR-serialized message, exactly as received.
        """
        conn = self._connections.get((topic, msgtype)) or self.add_topic(topic, msgtype)
        writer = self._require_open()
        try:
            writer.write(conn, int(t_ns), data)
        except OSError as exc:
            raise self._fail(exc) from None
        self._n_written += 1
        self._counts[topic] += 1
        if time.monotonic() - self._last_flush >= self.flush_period_s:
            self.flush()

    def set_custom_data(self, key: str, value: str) -> None:
        """Store ``key: value`` in ``metadata.yaml``'s ``custom_data`` (written on close)."""
        self._require_open().set_custom_data(key, value)

    def flush(self) -> None:
        """Make every message written so far durable against a killed process."""
        writer = self._writer
        if writer is None or writer.storage is None:
            return
        storage: Any = writer.storage
        try:
            if self.storage is StorageFormat.MCAP:
                if storage.chunk.bio.tell():
                    storage.close_chunk()
                storage.bio.flush()
            else:
                storage.conn.commit()
        except OSError as exc:
            raise self._fail(exc) from None
        except sqlite3.OperationalError as exc:
            raise self._fail(
                OSError(errno.ENOSPC if "full" in str(exc) else errno.EIO, str(exc))
            ) from None
        self._last_flush = time.monotonic()

    def flush_if_due(self) -> None:
        """Call :meth:`flush` if more than ``flush_period_s`` passed since the last one."""
        if self._writer is not None and time.monotonic() - self._last_flush >= self.flush_period_s:
            self.flush()

    def close(self) -> None:
        """Finalise the bag: MCAP summary and ``metadata.yaml``. Idempotent."""
        writer, self._writer = self._writer, None
        if writer is None:
            return
        self._unlock()
        _release_reserve(self.path)
        try:
            writer.close()
        except (OSError, sqlite3.OperationalError) as exc:
            self._writer = writer
            err = exc if isinstance(exc, OSError) else OSError(errno.ENOSPC, str(exc))
            raise self._fail(err) from None

    def _unlock(self) -> None:
        lock, self._lock = self._lock, None
        if lock is not None:
            with contextlib.suppress(OSError):
                lock.close()

    def _require_open(self) -> Writer:
        if self._writer is None:
            state = "failed" if self._failed else "not open"
            raise BagError(f"bag {self.path}: writer is {state}")
        return self._writer

    def _fail(self, exc: OSError) -> BagError:
        """Abort after an I/O error, try an in-place repair, return the error to raise."""
        writer, self._writer = self._writer, None
        self._failed = True
        if writer is not None:
            storage: Any = writer.storage
            with contextlib.suppress(Exception):
                writer.abort()
            _close_storage_quietly(storage)
        self._unlock()
        err = _wrap_write_error(self.path, exc, self._n_written)
        try:
            repair_bag(self.path)
        except (BagError, OSError) as rexc:
            hint = f"free space, then run `lar bag repair {self.path}`"
            return type(err)(f"{err}; automatic repair failed ({rexc}): {hint}")
        return type(err)(f"{err}; the bag was repaired in place")


def _check_not_being_written(path: Path) -> None:
    """Raise :class:`BagError` if a live :class:`BagWriter` holds the bag's lock."""
    reserve = path / RESERVE_NAME
    if not reserve.exists():
        return
    with reserve.open("rb") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise BagError(
                f"bag {path} is being written by a running recorder; stop it first "
                "(Ctrl-C or SIGTERM finalises the bag)"
            ) from None


def _release_reserve(path: Path) -> None:
    """Delete the space reserve of a bag (no error if it is gone)."""
    (path / RESERVE_NAME).unlink(missing_ok=True)


def _close_storage_quietly(storage: Any) -> None:
    """Close a failed storage's file for sure, so no buffered tail is written later."""
    bio = getattr(storage, "bio", None)
    if bio is not None and not bio.closed:
        with contextlib.suppress(OSError, ValueError):
            os.close(bio.fileno())
        with contextlib.suppress(OSError, ValueError):
            bio.close()
    conn = getattr(storage, "conn", None)
    if conn is not None:
        with contextlib.suppress(sqlite3.Error):
            conn.close()


# -- inspection -----------------------------------------------------------------------
@dataclass(frozen=True)
class TopicInfo:
    """One topic of a bag.

    Attributes
    ----------
    topic : str
    msgtype : str
    count : int
        Messages [-].
    first_ns, last_ns : int
        Timestamps of the first and last message [ns] (0 if none).
    rate_hz : float
        Mean rate ``(count - 1) / (last - first)`` [Hz] (NaN for fewer than 2 messages).
    """

    topic: str
    msgtype: str
    count: int
    first_ns: int
    last_ns: int
    rate_hz: float


@dataclass(frozen=True)
class BagInfo:
    """Summary of a bag (``lar bag info``).

    Attributes
    ----------
    path : Path
    storage : str
        ``"mcap"`` or ``"sqlite3"``.
    message_count : int
    start_ns, end_ns : int
        First and last message timestamp [ns].
    topics : tuple of TopicInfo
    """

    path: Path
    storage: str
    message_count: int
    start_ns: int
    end_ns: int
    topics: tuple[TopicInfo, ...] = field(default_factory=tuple)

    @property
    def duration_s(self) -> float:
        """Time from the first to the last message [s]."""
        return max(0, self.end_ns - self.start_ns) * 1e-9

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form (NaN rates become ``None``)."""
        return {
            "path": str(self.path),
            "storage": self.storage,
            "message_count": self.message_count,
            "start_ns": self.start_ns,
            "end_ns": self.end_ns,
            "duration_s": self.duration_s,
            "topics": [
                {
                    "topic": t.topic,
                    "type": t.msgtype,
                    "count": t.count,
                    "rate_hz": None if math.isnan(t.rate_hz) else t.rate_hz,
                    "first_ns": t.first_ns,
                    "last_ns": t.last_ns,
                }
                for t in self.topics
            ],
        }


@dataclass(frozen=True)
class BagMessage:
    """One stored message: topic, type, log time [ns] and the CDR bytes."""

    topic: str
    msgtype: str
    t_ns: int
    data: bytes


def _open_reader(path: str | Path) -> Any:
    from rosbags.rosbag2 import Reader, ReaderError

    path = Path(path)
    if not path.exists():
        raise BagPathError(f"bag {path} does not exist")
    if not path.is_dir():
        raise BagCorruptError(f"bag {path} is not a rosbag2 folder")
    if not (path / "metadata.yaml").is_file():
        raise BagCorruptError(
            f"bag {path} has no metadata.yaml (recorder killed?); run `lar bag repair {path}`"
        )
    reader = Reader(path)
    try:
        reader.open()
    except (ReaderError, KeyError, ValueError, struct.error) as exc:
        raise BagCorruptError(
            f"bag {path} is unreadable: {exc}; try `lar bag repair {path}`"
        ) from None
    return reader


def bag_topics(path: str | Path) -> dict[str, str]:
    """Topics of a bag and their types, from its metadata (does not read messages)."""
    reader = _open_reader(path)
    try:
        return {c.topic: c.msgtype for c in reader.connections}
    finally:
        reader.close()


def bag_offered_qos(path: str | Path) -> dict[str, list[Qos]]:
    """Offered QoS profiles stored per topic (rosbags ``Qos`` records; may be empty)."""
    reader = _open_reader(path)
    try:
        out: dict[str, list[Qos]] = {}
        for c in reader.connections:
            out.setdefault(c.topic, []).extend(c.ext.offered_qos_profiles)
        return out
    finally:
        reader.close()


def read_messages(path: str | Path, topics: Sequence[str] | None = None) -> Iterator[BagMessage]:
    """Yield the messages of a bag in timestamp order.

    Parameters
    ----------
    path : str or Path
        rosbag2 folder.
    topics : sequence of str, optional
        Only these topics (default all).
    """
    from rosbags.rosbag2 import ReaderError

    reader = _open_reader(path)
    try:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        if topics is not None:
            missing = sorted(set(topics) - {c.topic for c in reader.connections})
            if missing:
                raise BagError(f"bag {path}: no topic {', '.join(missing)}")
        try:
            for conn, t_ns, data in reader.messages(connections=conns):
                yield BagMessage(conn.topic, conn.msgtype, int(t_ns), bytes(data))
        except (ReaderError, struct.error, EOFError, ValueError) as exc:
            raise BagCorruptError(f"bag {path} is damaged: {exc}") from None
    finally:
        reader.close()


def bag_info(path: str | Path) -> BagInfo:
    """Summarise a bag: topics, types, counts, rates and duration (reads every timestamp)."""
    reader = _open_reader(path)
    storage = "mcap" if _storage_file(Path(path)).suffix == ".mcap" else "sqlite3"
    types = {c.topic: c.msgtype for c in reader.connections}
    reader.close()
    first: dict[str, int] = {}
    last: dict[str, int] = {}
    count: dict[str, int] = dict.fromkeys(types, 0)
    for m in read_messages(path):
        first.setdefault(m.topic, m.t_ns)
        last[m.topic] = m.t_ns
        count[m.topic] += 1
    infos = []
    for topic in sorted(types):
        n = count[topic]
        span = last.get(topic, 0) - first.get(topic, 0)
        rate = (n - 1) / (span * 1e-9) if n > 1 and span > 0 else math.nan
        infos.append(
            TopicInfo(topic, types[topic], n, first.get(topic, 0), last.get(topic, 0), rate)
        )
    total = sum(count.values())
    return BagInfo(
        Path(path),
        storage,
        total,
        min(first.values(), default=0),
        max(last.values(), default=0),
        tuple(infos),
    )


# -- repair ---------------------------------------------------------------------------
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
    """

    path: Path
    messages: int
    dropped_bytes: int
    rebuilt_summary: bool
    rebuilt_metadata: bool


def _storage_file(path: Path) -> Path:
    files = sorted(path.glob("*.mcap")) + sorted(path.glob("*.db3"))
    if not files:
        raise BagCorruptError(f"bag {path} holds no .mcap or .db3 storage file")
    if len(files) > 1:
        names = ", ".join(f.name for f in files)
        raise BagCorruptError(
            f"bag {path} holds several storage files ({names}); split bags are not supported"
        )
    return files[0]


def repair_bag(path: str | Path) -> RepairReport:
    """Make a bag left by a killed recorder (or a full disk) readable again, in place.

    MCAP: every complete record up to the first damaged or truncated one is kept, the
    rest is cut off, and a summary section (schemas, channels, chunk indexes,
    statistics) plus footer is appended. sqlite3: committed transactions are kept by
    sqlite itself. In both cases ``metadata.yaml`` is rebuilt from the readable messages.
    A healthy bag is left unchanged (``metadata.yaml`` is written only if missing).

    Parameters
    ----------
    path : str or Path
        rosbag2 folder.

    Returns
    -------
    RepairReport
    """
    path = Path(path)
    if not path.is_dir():
        raise BagPathError(f"bag {path} does not exist or is not a folder")
    sfile = _storage_file(path)
    _check_not_being_written(path)
    _release_reserve(path)
    dropped = 0
    rebuilt = False
    if sfile.suffix == ".mcap":
        dropped, rebuilt = _repair_mcap(sfile)
    meta = path / "metadata.yaml"
    wrote_meta = rebuilt or not meta.is_file()
    if wrote_meta:
        _write_metadata(path, sfile)
    info = bag_info(path)
    return RepairReport(path, info.message_count, dropped, rebuilt, wrote_meta)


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
                scan.chunks.append(_scan_chunk(content, pos, end, scan))
            elif opcode == 0x07:
                if not scan.chunks:
                    raise ValueError("message index before any chunk")
                (cid,) = struct.unpack_from("<H", content, 0)
                scan.chunks[-1].index_records.append((cid, pos, end))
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
    from mcap.records import (
        ChunkIndex,
        DataEnd,
        Footer,
        Header,
        MessageIndex,
        Statistics,
        SummaryOffset,
    )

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
    DataEnd(data_section_crc=0).write(builder)
    summary_start = cut + builder.count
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
    )
    for opcode, group in records:
        start = builder.count
        for record in group:
            record.write(builder)
        if builder.count > start:
            groups.append((opcode, cut + start, builder.count - start))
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
        attachment_count=0,
        metadata_count=0,
        chunk_count=len(chunk_index),
        message_start_time=min(times, default=0),
        message_end_time=max(times, default=0),
        channel_message_counts=dict(sorted(counts.items())),
    ).write(builder)
    groups.append((0x0B, cut + start, builder.count - start))
    offsets_start = cut + builder.count
    for opcode, gstart, glen in groups:
        SummaryOffset(group_opcode=opcode, group_start=gstart, group_length=glen).write(builder)
    Footer(summary_start=summary_start, summary_offset_start=offsets_start, summary_crc=0).write(
        builder
    )
    tail = builder.end() + _MCAP_MAGIC
    with sfile.open("r+b") as fh:
        fh.truncate(cut)
        fh.seek(cut)
        fh.write(tail)
        fh.flush()
        os.fsync(fh.fileno())
    return dropped, True


def _type_hash(msgtype: str) -> str:
    """RIHS01 hash of ``msgtype`` from the typestore ('' if unknown)."""
    try:
        _ensure_type(default_typestore(), msgtype)
        return str(default_typestore().hash_rihs01(msgtype))
    except (BagError, KeyError):
        return ""


def _write_metadata(path: Path, sfile: Path) -> None:
    """Write ``metadata.yaml`` (rosbag2 version 9) describing the storage file."""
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
        for conn, t_ns, _ in reader.messages():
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
        "custom_data": {"repaired_by": "lar bag repair"},
        "ros_distro": "rosbags",
    }
    tmp = path / "metadata.yaml.tmp"
    tmp.write_text(yaml.safe_dump({"rosbag2_bagfile_information": info}, sort_keys=False), "utf8")
    tmp.replace(path / "metadata.yaml")
