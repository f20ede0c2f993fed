"""Which ROS 2 message type names may be resolved to code or definitions: an allow-list.

A type name comes from outside in two places: a bag's channels (``lar play``, ``lar bag``)
and the graph's topic list seen over DDS (the recorder, the Foxglove bridge). Resolving
``pkg/msg/Name`` imports the Python module ``pkg.msg`` (:func:`lar_msgs.convert.msg_class`)
or reads ``share/pkg/msg/Name.msg`` (the bag typestore), so an untrusted name could import
any module on the path (``this/msg/Zen`` imports :mod:`this`) or read any file. Only the
standard ROS 2 message packages below are resolved; anything else is refused with
:class:`UntrustedTypeError` before an import or file access happens.

The list is the ROS 2 interface packages of the core distribution and the common message
packages (what the project's topics, scene and Foxglove views use, and what ``ros2 bag``
records from a stock graph); the project's own topics use only standard types. A user
whose own graph has message packages of its own names them in ``$LAR_MSG_PACKAGES``
(comma-separated package names, e.g. ``my_msgs,rig_msgs``): the user's environment is
trusted, a bag's contents are not.
"""

from __future__ import annotations

import os
import re

from lar_msgs.errors import UserError

__all__ = ["ALLOWED_PACKAGES", "ENV_EXTRA", "UntrustedTypeError", "allowed_packages",
           "check_msg_type", "is_allowed_type"]

ALLOWED_PACKAGES: frozenset[str] = frozenset({
    "action_msgs", "actionlib_msgs", "builtin_interfaces", "diagnostic_msgs",
    "foxglove_msgs", "geometry_msgs", "lifecycle_msgs", "nav_msgs", "rcl_interfaces",
    "rosgraph_msgs", "sensor_msgs", "service_msgs", "shape_msgs", "statistics_msgs",
    "std_msgs", "stereo_msgs", "tf2_msgs", "trajectory_msgs", "type_description_interfaces",
    "unique_identifier_msgs", "visualization_msgs",
})
"""ROS 2 message packages whose types may be imported or looked up."""

ENV_EXTRA = "LAR_MSG_PACKAGES"
"""Environment variable: further message packages to allow (comma-separated names)."""

_PKG_RE = re.compile(r"[a-z][a-z0-9_]*")
_TYPE_RE = re.compile(r"([a-z][a-z0-9_]*)/msg/([A-Z][A-Za-z0-9]*)")


def allowed_packages() -> frozenset[str]:
    """:data:`ALLOWED_PACKAGES` plus the well-formed names in ``$LAR_MSG_PACKAGES``."""
    extra = {p.strip() for p in os.environ.get(ENV_EXTRA, "").split(",")}
    return ALLOWED_PACKAGES | {p for p in extra if _PKG_RE.fullmatch(p)}


class UntrustedTypeError(UserError, ValueError):
    """A message type name is malformed or not from an allowed package (nothing imported)."""


def check_msg_type(msg_type: str) -> tuple[str, str]:
    """Return ``(package, name)`` of ``"pkg/msg/Name"`` if it may be resolved.

    Raises
    ------
    UntrustedTypeError
        The name is not of the form ``pkg/msg/Name`` (lower-case package, CamelCase
        name), or ``pkg`` is not in :func:`allowed_packages`.
    """
    shown = msg_type if len(msg_type) <= 80 else msg_type[:77] + "..."
    match = _TYPE_RE.fullmatch(msg_type)
    if match is None:
        raise UntrustedTypeError(f"message type {shown!r} is not a ROS 2 type name "
                                 "(pkg/msg/Name); not resolved")
    pkg, name = match.group(1), match.group(2)
    if pkg not in ALLOWED_PACKAGES and pkg not in allowed_packages():
        raise UntrustedTypeError(
            f"message type {shown!r} is not from an allowed ROS message package "
            f"({pkg!r} is not one of std_msgs, geometry_msgs, sensor_msgs, ...; your own "
            f"packages go in ${ENV_EXTRA}); not imported")
    return pkg, name


def is_allowed_type(msg_type: str) -> bool:
    """True if :func:`check_msg_type` accepts ``msg_type``."""
    try:
        check_msg_type(msg_type)
    except UntrustedTypeError:
        return False
    return True
