"""``main()`` of the nodes that take a command line of their own (recorder, player).

:func:`run_cli` strips the ROS arguments, parses the rest, runs the node and turns a
:class:`~lar_sim_node.errors.LarError` into one line on stderr and an exit status; the
node itself runs under :func:`lar_msgs.ros.node.run_node` like every other node.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from lar_sim_node.errors import LarError

__all__ = ["error_line", "run_cli"]


def error_line(prog: str, exc: BaseException) -> None:
    """Write ``"<prog>: error: <exc>"`` as one line on stderr."""
    sys.stderr.write(f"{prog}: error: {exc}\n")
    sys.stderr.flush()


def run_cli(prog: str, argv: Sequence[str] | None,
            parse: Callable[[Sequence[str]], argparse.Namespace],
            run: Callable[[argparse.Namespace, Sequence[str]], int], *,
            status: Callable[[LarError], int] = lambda exc: 1) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``) without its ROS arguments and ``run``.

    Parameters
    ----------
    prog : str  Program name in error lines.
    argv : sequence of str, optional  Arguments, ROS ones (``--ros-args ...``) included.
    parse : callable  ``parse(args) -> Namespace`` of the non-ROS arguments.
    run : callable  ``run(namespace, ros_argv) -> status``.
    status : callable  Exit status of a ``LarError`` (default 1).
    """
    from rclpy.utilities import remove_ros_args

    raw = list(sys.argv[1:] if argv is None else argv)
    args = parse(remove_ros_args(["prog", *raw])[1:])
    try:
        return run(args, ["prog", *raw])
    except LarError as exc:
        error_line(prog, exc)
        return status(exc)
