"""rosbag2 folders without rclpy: write, read, summarise and repair bags (MCAP or sqlite3).

Laid out like rosbags' ``rosbag2`` package: :mod:`~lar_sim_node.io.bag.writer`
(:class:`BagWriter`), :mod:`~lar_sim_node.io.bag.reader` (:func:`read_messages`),
:mod:`~lar_sim_node.io.bag.info` (:func:`bag_info`), :mod:`~lar_sim_node.io.bag.repair`
(:func:`repair_bag`), :mod:`~lar_sim_node.io.bag.errors`, and
:mod:`~lar_sim_node.io.bag.storage` for what they share (storage format, typestore,
the space reserve that marks a bag being written).
"""

from lar_sim_node.io.bag.errors import (
    BagCorruptError,
    BagDiskFullError,
    BagError,
    BagExistsError,
    BagFormatError,
    BagPathError,
)
from lar_sim_node.io.bag.info import BagInfo, TopicInfo, bag_info
from lar_sim_node.io.bag.mcap_crc import ChunkDamage, McapCheck, check_mcap
from lar_sim_node.io.bag.reader import (
    BagMessage,
    bag_metadata,
    bag_offered_qos,
    bag_topics,
    read_messages,
)
from lar_sim_node.io.bag.repair import RepairReport, repair_bag
from lar_sim_node.io.bag.storage import StorageFormat, default_typestore, serialize
from lar_sim_node.io.bag.writer import BagWriter

__all__ = [
    "BagCorruptError",
    "BagDiskFullError",
    "BagError",
    "BagExistsError",
    "BagFormatError",
    "BagInfo",
    "BagMessage",
    "BagPathError",
    "BagWriter",
    "ChunkDamage",
    "McapCheck",
    "RepairReport",
    "StorageFormat",
    "TopicInfo",
    "bag_info",
    "bag_metadata",
    "bag_offered_qos",
    "bag_topics",
    "check_mcap",
    "default_typestore",
    "read_messages",
    "repair_bag",
    "serialize",
]
