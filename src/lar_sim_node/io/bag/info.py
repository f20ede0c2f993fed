"""Summary of a bag (``lar bag info``): topics, types, counts, rates and duration.

Reads every timestamp (not the payloads) through
:func:`~lar_sim_node.io.bag.reader.read_messages`, so the figures describe what is
actually readable, also after a repair.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lar_sim_node.io.bag.reader import bag_metadata, open_reader, read_messages
from lar_sim_node.io.bag.storage import storage_file

__all__ = ["BagInfo", "TopicInfo", "bag_info"]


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
    metadata : dict
        Named string maps stored with the bag (:func:`~lar_sim_node.io.bag.bag_metadata`;
        ``lar_provenance`` for a bag of ``lar run`` / ``lar simulate``).
    compression : str
        MCAP chunk compression(s), e.g. ``"zstd"`` (``""``: none, or sqlite3).
    """

    path: Path
    storage: str
    message_count: int
    start_ns: int
    end_ns: int
    topics: tuple[TopicInfo, ...] = field(default_factory=tuple)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    compression: str = ""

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
            "compression": self.compression,
            "metadata": self.metadata,
        }



def bag_info(path: str | Path) -> BagInfo:
    """Summarise a bag (folder or bare ``.mcap`` file): topics, types, counts, rates,
    duration (reads every timestamp), chunk compression and stored metadata."""
    reader = open_reader(path)
    sfile = storage_file(Path(path))
    storage = "mcap" if sfile.suffix == ".mcap" else "sqlite3"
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
        bag_metadata(path),
        _chunk_compression(sfile) if storage == "mcap" else "",
    )


def _chunk_compression(sfile: Path) -> str:
    """The compressions named by the chunk indexes of an MCAP file (``""`` if none)."""
    from mcap.reader import make_reader

    try:
        with sfile.open("rb") as fh:
            summary = make_reader(fh).get_summary()
    except Exception:  # no usable summary: the rosbags reader already read the messages
        return ""
    if summary is None:
        return ""
    return ",".join(sorted({c.compression for c in summary.chunk_indexes}))

