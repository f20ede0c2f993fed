"""Errors of the bag package: one root, :class:`BagError`, and one class per failure.

Like rosbags' ``rosbag2/errors.py``: callers catch :class:`BagError` (a
:class:`~lar_sim_node.errors.LarError`, so the CLI prints it as one line) or the precise
subclass. Messages name the bag folder and what to do next (``lar bag repair``).
"""

from __future__ import annotations

from lar_sim_node.errors import LarError

__all__ = [
    "BagCorruptError",
    "BagDiskFullError",
    "BagError",
    "BagExistsError",
    "BagPathError",
]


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
