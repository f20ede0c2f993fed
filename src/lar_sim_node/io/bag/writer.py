"""Writing serialized (CDR) messages into a new rosbag2 folder, durable against a kill.

Pure Python over the ``rosbags`` writer (no rclpy): the recorder node hands in the CDR
bytes that an rclpy ``raw=True`` subscription delivers. A bag is a folder with
``metadata.yaml`` and one storage file, MCAP (``<name>.mcap``, the default, readable by
ROS 2 ``ros2 bag`` and Foxglove) or sqlite3 (``<name>.db3``).

Durability
----------
The ``rosbags`` MCAP writer keeps the current chunk in memory (up to 1 MiB) and writes
the summary and ``metadata.yaml`` only on close. :class:`BagWriter` therefore closes the
chunk and flushes the file every ``flush_period_s`` (1 s by default; sqlite3: commits the
transaction), so a recorder killed with SIGKILL loses at most the last period; the bag is
then made whole by :func:`~lar_sim_node.io.bag.repair.repair_bag`. After an I/O error
(a full disk) the writer aborts and repairs the bag in place itself.

Integrity
---------
Every MCAP chunk carries the CRC-32 of its uncompressed records, and the closed file the
CRCs of its data and summary sections (:mod:`~lar_sim_node.io.bag.mcap_crc`), so a
damaged chunk is refused by readers and named by ``lar bag info --check``.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import io
import os
import sqlite3
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from lar_sim_node.io.bag.errors import BagDiskFullError, BagError, BagExistsError, BagPathError
from lar_sim_node.io.bag.mcap_crc import install_chunk_crc, seal_crcs
from lar_sim_node.io.bag.mcap_meta import MetadataRef, index_metadata, write_metadata_record
from lar_sim_node.io.bag.repair import repair_bag
from lar_sim_node.io.bag.storage import (
    RESERVE_BYTES,
    RESERVE_NAME,
    StorageFormat,
    default_typestore,
    ensure_type,
    release_reserve,
)

if TYPE_CHECKING:
    from rosbags.interfaces import Connection, Qos
    from rosbags.rosbag2 import Writer
    from rosbags.typesys.store import Typestore

__all__ = ["BagWriter"]

_DISK_FULL_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG}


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
    compression : str
        MCAP chunk compression: ``"zstd"`` (default) or ``""`` (none). Chunks are
        compressed one by one (MCAP ``Chunk.compression``; rosbag2's
        ``compression_mode`` stays empty, as ``ros2 bag`` writes MCAP chunk
        compression). Ignored for sqlite3.
    metadata : mapping of str to mapping, optional
        Named string maps stored with the bag: MCAP Metadata records written right
        after the file header (so a killed recorder's bag keeps them) and indexed in the
        summary on close (:mod:`~lar_sim_node.io.bag.mcap_meta`), and, for every storage,
        ``metadata.yaml``'s ``custom_data`` as ``<name>.<key>``.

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
        compression: str = "zstd",
        metadata: Mapping[str, Mapping[str, str]] | None = None,
    ) -> None:
        if compression not in ("zstd", ""):
            raise BagError(f"bag {path}: unknown chunk compression {compression!r} (zstd or '')")
        self.path = Path(path)
        self.compression = compression
        self.metadata = {str(n): {str(k): str(v) for k, v in m.items()}
                         for n, m in (metadata or {}).items()}
        self._metadata_refs: list[MetadataRef] = []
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
        from rosbags.rosbag2 import (
            CompressionFormat,
            CompressionMode,
            StoragePlugin,
            Writer,
            WriterError,
        )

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
        if self.compression and self.storage is StorageFormat.MCAP:
            writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        for name, values in self.metadata.items():
            for key, value in values.items():
                writer.set_custom_data(f"{name}.{key}", value)
        try:
            writer.open()
            if self.storage is StorageFormat.MCAP:
                install_chunk_crc(writer.storage)
                bio: Any = writer.storage.bio  # type: ignore[union-attr]
                self._metadata_refs = [write_metadata_record(bio, name, values)
                                       for name, values in self.metadata.items()]
                bio.flush()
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
            ensure_type(self.typestore, msgtype)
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
        release_reserve(self.path)
        sfile: Path | None = getattr(writer.storage, "path", None)
        try:
            writer.close()
            if self._metadata_refs and sfile is not None:
                index_metadata(sfile, self._metadata_refs)
            if self.storage is StorageFormat.MCAP and sfile is not None:
                seal_crcs(sfile)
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
