"""Reading a bag: its topics, offered QoS and messages in timestamp order.

Thin over the ``rosbags`` reader: a missing, damaged or unfinished bag becomes a
:class:`~lar_sim_node.io.bag.errors.BagError` that says what to do
(``lar bag repair``), and every message comes back as a frozen :class:`BagMessage`
holding the CDR bytes unchanged (the player republishes them as they are).
"""

from __future__ import annotations

import struct
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from lar_sim_node.io.bag.errors import BagCorruptError, BagError, BagFormatError, BagPathError

if TYPE_CHECKING:
    from rosbags.interfaces import Qos

__all__ = ["BagMessage", "bag_metadata", "bag_offered_qos", "bag_topics", "open_reader",
           "read_messages", "require_mcap_file"]


@dataclass(frozen=True)
class BagMessage:
    """One stored message: topic, type, log time [ns] and the CDR bytes."""

    topic: str
    msgtype: str
    t_ns: int
    data: bytes


def open_reader(path: str | Path) -> Any:
    """An open ``rosbags`` reader of a bag folder, or of a bare ``.mcap`` file (one storage
    file without ``metadata.yaml``, e.g. the file of a bag folder copied alone)."""
    from rosbags.rosbag2 import Reader, ReaderError

    path = Path(path)
    if not path.exists():
        raise BagPathError(f"bag {path} does not exist")
    if path.is_file() and path.suffix != ".mcap":
        raise BagFormatError(f"bag {path} is neither a rosbag2 folder nor an .mcap file")
    if path.is_dir() and not (path / "metadata.yaml").is_file() and not any(
            p.suffix in (".mcap", ".db3") for p in path.iterdir()):
        raise BagFormatError(f"bag {path} is a folder but not a bag (no metadata.yaml, "
                             "no .mcap or .db3 file)")
    if path.is_dir() and not (path / "metadata.yaml").is_file():
        raise BagCorruptError(
            f"bag {path} has no metadata.yaml (recorder killed?); run `lar bag repair {path}`"
        )
    if path.is_file():
        require_mcap_file(path)
    reader = Reader(path)
    try:
        reader.open()
    except (ReaderError, KeyError, ValueError, struct.error, EOFError) as exc:
        raise BagCorruptError(
            f"bag {path} is unreadable: {exc}; try `lar bag repair {path}`"
        ) from None
    return reader


_MIN_MCAP = 8 + 9 + 4 + 4 + 9 + 4 + 9 + 20 + 8
"""Smallest well-formed MCAP file: magic, empty Header, DataEnd, Footer, magic [B]."""


def require_mcap_file(path: Path) -> None:
    """Refuse (:class:`BagFormatError`, exit 2) a bare file that cannot be an MCAP file."""
    size = path.stat().st_size
    with path.open("rb") as fh:
        head = fh.read(8)
    if head != b"\x89MCAP0\r\n":
        raise BagFormatError(f"bag {path} is not an MCAP file (no MCAP magic; {size} bytes)")
    if size < _MIN_MCAP:
        raise BagFormatError(
            f"bag {path} is too short to be an MCAP file ({size} bytes, at least {_MIN_MCAP})")


def bag_topics(path: str | Path) -> dict[str, str]:
    """Topics of a bag and their types, from its metadata (does not read messages)."""
    reader = open_reader(path)
    try:
        return {c.topic: c.msgtype for c in reader.connections}
    finally:
        reader.close()


def bag_metadata(path: str | Path) -> dict[str, dict[str, str]]:
    """Named string maps stored with a bag (its provenance, :mod:`lar_sim_node.io.provenance`).

    MCAP: the file's Metadata records, read with the ``mcap`` package (``rosbags``' own
    ``rosbag2`` record left out); otherwise (sqlite3, or an MCAP file without records)
    the ``<name>.<key>`` entries of ``metadata.yaml``'s ``custom_data``. Empty for a bag
    written before provenance existed.
    """
    from lar_sim_node.io.bag.mcap_meta import read_metadata
    from lar_sim_node.io.bag.storage import storage_file

    path = Path(path)
    sfile = path if path.is_file() else storage_file(path)
    out: dict[str, dict[str, str]] = {}
    if sfile.suffix == ".mcap":
        try:
            out = {k: v for k, v in read_metadata(sfile).items() if k != "rosbag2"}
        except Exception as exc:  # the mcap reader's errors have no common base
            raise BagCorruptError(f"bag {path}: metadata unreadable: {exc}") from None
    if not out and path.is_dir() and (path / "metadata.yaml").is_file():
        import yaml

        doc = yaml.safe_load((path / "metadata.yaml").read_text()) or {}
        custom = (doc.get("rosbag2_bagfile_information") or {}).get("custom_data") or {}
        for key, value in custom.items():
            name, dot, sub = str(key).partition(".")
            if dot and name.startswith("lar"):
                out.setdefault(name, {})[sub] = str(value)
    return out


def bag_offered_qos(path: str | Path) -> dict[str, list[Qos]]:
    """Offered QoS profiles stored per topic (rosbags ``Qos`` records; may be empty)."""
    reader = open_reader(path)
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

    reader = open_reader(path)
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
            raise BagCorruptError(_damage_message(Path(path), str(exc))) from None
        except Exception as exc:  # a decompressor's own error (zstd): a damaged chunk too
            if isinstance(exc, BagError):
                raise
            raise BagCorruptError(_damage_message(Path(path), type(exc).__name__)) from None
    finally:
        reader.close()


def _damage_message(path: Path, what: str) -> str:
    """The reader's error for a damaged bag, naming the damaged chunks where it can."""
    from lar_sim_node.io.bag.mcap_crc import check_mcap
    from lar_sim_node.io.bag.storage import storage_file

    try:
        sfile = storage_file(path)
        damaged = check_mcap(sfile).damaged if sfile.suffix == ".mcap" else []
    except (BagError, OSError):
        damaged = []
    if not damaged:
        return f"bag {path} is damaged: {what}; try `lar bag repair {path}`"
    first = damaged[0].describe()
    more = f" (and {len(damaged) - 1} more)" if len(damaged) > 1 else ""
    return (f"bag {path} is damaged, its messages there are refused: {first}{more}; "
            f"`lar bag info --check {path}` lists them")

