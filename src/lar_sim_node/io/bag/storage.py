"""What the writer, reader and repair share about a bag folder on disk.

The storage format (MCAP or sqlite3), the rosbags typestore that serializes messages and
knows their definitions, the one storage file of a folder, and the space reserve
(``.lar_reserve``): a 1 MiB file a live :class:`~lar_sim_node.io.bag.writer.BagWriter`
holds locked, which doubles as the "being written" flag that
:func:`~lar_sim_node.io.bag.repair.repair_bag` respects, and which is released to give
the finalisation or repair room after a full disk.
"""

from __future__ import annotations

import fcntl
import functools
import sys
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Any

from lar_sim_node.io.bag.errors import BagCorruptError, BagError

if TYPE_CHECKING:
    from rosbags.typesys.store import Typestore

__all__ = [
    "RESERVE_BYTES",
    "RESERVE_NAME",
    "StorageFormat",
    "check_not_being_written",
    "default_typestore",
    "ensure_type",
    "release_reserve",
    "serialize",
    "storage_file",
]

RESERVE_NAME = ".lar_reserve"
"""File that holds back disk space for finalising or repairing a bag after a full disk."""
RESERVE_BYTES = 1024 * 1024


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


def ensure_type(typestore: Typestore, msgtype: str) -> None:
    """Register ``msgtype`` (and its dependencies) from the installed ``share/*/msg`` files.

    Only needed for types the bundled typestore does not know; raises :class:`BagError`
    when no definition can be found or the type is not from an allowed ROS message
    package (:mod:`lar_msgs.msg_types`).
    """
    if msgtype in typestore.fielddefs:
        return
    from rosbags.typesys import get_types_from_msg

    from lar_msgs.msg_types import UntrustedTypeError, check_msg_type

    try:
        pkg, name = check_msg_type(msgtype)  # no file looked up for an untrusted name
    except UntrustedTypeError as exc:
        raise BagError(str(exc)) from None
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


def check_not_being_written(path: Path) -> None:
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


def release_reserve(path: Path) -> None:
    """Delete the space reserve of a bag (no error if it is gone)."""
    (path / RESERVE_NAME).unlink(missing_ok=True)


def storage_file(path: Path) -> Path:
    """The one storage file of a bag folder (a bare ``.mcap`` file is its own)."""
    if path.is_file():
        return path
    files = sorted(path.glob("*.mcap")) + sorted(path.glob("*.db3"))
    if not files:
        raise BagCorruptError(f"bag {path} holds no .mcap or .db3 storage file")
    if len(files) > 1:
        names = ", ".join(f.name for f in files)
        raise BagCorruptError(
            f"bag {path} holds several storage files ({names}); split bags are not supported"
        )
    return files[0]
