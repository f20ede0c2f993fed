"""Errors of the bag package: one root, :class:`BagError`, and one class per failure.

Like rosbags' ``rosbag2/errors.py``: callers catch :class:`BagError` (a
:class:`~lar_sim_node.errors.LarError`, so the CLI prints it as one line) or the precise
subclass. Messages name the bag folder and what to do next (``lar bag repair``).

A path the user gave that is wrong (:class:`BagPathError`, :class:`BagExistsError`,
:class:`BagFormatError` for a file that is no bag at all) is also a
:class:`lar_msgs.errors.UserError`: ``lar`` exits 2. A bag that is damaged
(:class:`BagCorruptError`) or a disk that filled up (:class:`BagDiskFullError`) is not the
user's input being wrong: exit 1.
"""

from __future__ import annotations

from lar_msgs.errors import UserError
from lar_sim_node.errors import LarError

__all__ = [
    "BagCorruptError",
    "BagDiskFullError",
    "BagError",
    "BagExistsError",
    "BagFormatError",
    "BagPathError",
]


class BagError(LarError, RuntimeError):
    """A bag cannot be written or read."""


class BagExistsError(BagError, UserError):
    """The output bag folder exists already (bags are never overwritten).

    A user error (exit 2): the user named an output that is taken; another name or removing
    the folder fixes it.
    """


class BagPathError(BagError, UserError):
    """The bag path cannot be created or opened (permissions, missing, not a folder).

    A user error (exit 2): the path given on the command line is wrong.
    """


class BagFormatError(BagError, UserError):
    """The path names a file that is not a bag at all (empty, too short, not MCAP).

    A user error (exit 2): the command line names the wrong file; nothing to repair.
    """


class BagDiskFullError(BagError):
    """The disk (or the file-size limit) filled up while writing; earlier data stays readable.

    Not a user error (exit 1): the input was fine, the machine ran out of room.
    """


class BagCorruptError(BagError):
    """A bag is damaged, truncated or not a rosbag2 folder.

    Not a user error (exit 1): the folder exists and the path is right, but its contents are
    damaged (a killed recorder); ``lar bag repair`` can often fix it.
    """
