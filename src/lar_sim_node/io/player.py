"""The player's logic without rclpy: which messages to replay, when, and the clock.

The player node (:mod:`lar_sim_node.nodes.player_node`, console script ``lar-player-node``,
or ``lar play``) republishes the stored CDR bytes unchanged, paced by the recorded log
times: message i is sent at wall time ``start + (t_i - t_0) / rate`` where ``t_0`` is
the bag's first log time plus ``start_offset``. With ``clock=True`` the player is the
``/clock`` master: it publishes the bag time of every message (rate-limited to
``clock_hz``) and does not replay a recorded ``/clock``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from lar_msgs.msg_types import UntrustedTypeError, check_msg_type
from lar_msgs.topics import CLOCK
from lar_sim_node.errors import LarConfigError
from lar_sim_node.io.bag import (
    BagMessage,
    bag_topics,
    default_typestore,
    read_messages,
    serialize,
)

__all__ = ["PlaybackOptions", "ScheduledMessage", "clock_cdr", "parse_player_args",
           "playback_options", "player_command", "schedule"]


@dataclass(frozen=True)
class PlaybackOptions:
    """How to replay a bag.

    Attributes
    ----------
    rate : float
        Speed factor [-] (2 = twice as fast); must be > 0.
    start_offset : float
        Skip the first ``start_offset`` seconds of the bag [s] (≥ 0).
    topics : tuple of str or None
        Only these topics (None = all).
    clock : bool
        Publish ``/clock`` from the bag time (the recorded ``/clock`` is then dropped).
    clock_hz : float
        Maximum ``/clock`` rate when ``clock`` is set [Hz].
    """

    rate: float = 1.0
    start_offset: float = 0.0
    topics: tuple[str, ...] | None = None
    clock: bool = False
    clock_hz: float = 1000.0

    def __post_init__(self) -> None:
        if not self.rate > 0.0:
            raise LarConfigError(f"play: --rate must be > 0, got {self.rate}")
        if not self.start_offset >= 0.0:
            raise LarConfigError(f"play: --start-offset must be >= 0 s, got {self.start_offset}")
        if not self.clock_hz > 0.0:
            raise LarConfigError(f"play: --clock-hz must be > 0, got {self.clock_hz}")


@dataclass(frozen=True)
class ScheduledMessage:
    """A message to publish ``wall_offset`` seconds after the start [s]."""

    wall_offset: float
    message: BagMessage


def schedule(path: str | Path, options: PlaybackOptions) -> Iterator[ScheduledMessage]:
    """Yield the bag's messages with their wall-time offsets (module docstring).

    Raises :class:`LarConfigError` for a topic that is not in the bag, or whose message
    type is not from an allowed ROS message package (:mod:`lar_msgs.msg_types`; a crafted
    bag cannot make the player import a module).
    """
    available = bag_topics(path)
    if options.topics is not None:
        missing = [t for t in options.topics if t not in available]
        if missing:
            known = ", ".join(sorted(available))
            raise LarConfigError(f"play: no topic {', '.join(missing)} in {path} (has {known})")
    wanted = list(options.topics) if options.topics is not None else list(available)
    if options.clock and CLOCK in wanted:
        wanted.remove(CLOCK)
    for topic in wanted:  # nothing a bag names is imported unless it is a known ROS type
        try:
            check_msg_type(available[topic])
        except UntrustedTypeError as exc:
            raise LarConfigError(f"play: bag {path}, topic {topic}: {exc}") from None
    t0: int | None = None
    start_ns = round(options.start_offset * 1e9)
    for msg in read_messages(path, topics=wanted):
        if t0 is None:
            t0 = msg.t_ns + start_ns
        if msg.t_ns < t0:
            continue
        yield ScheduledMessage((msg.t_ns - t0) * 1e-9 / options.rate, msg)


def clock_cdr(t_ns: int) -> bytes:
    """Serialized ``rosgraph_msgs/Clock`` for bag time ``t_ns`` [ns]."""
    ts = default_typestore()
    T = ts.types
    clock = T["rosgraph_msgs/msg/Clock"](
        T["builtin_interfaces/msg/Time"](t_ns // 1_000_000_000, t_ns % 1_000_000_000)
    )
    return serialize(clock, "rosgraph_msgs/msg/Clock", ts)


def player_command(
    bag: str | Path,
    *,
    rate: float = 1.0,
    start_offset: float = 0.0,
    topics: Sequence[str] | None = None,
    clock: bool = False,
    wait_subscribers_s: float = 0.0,
    wait_for_ready: Sequence[str] = (),
    python: str | None = None,
) -> list[str]:
    """Command line that starts the player node as its own process.

    ``wait_subscribers_s`` > 0 makes the player wait (up to that long) until every
    publisher has a matched subscription before the first message; ``wait_for_ready``
    roles (e.g. ``"recorder"``) must also have announced themselves on
    ``/lar/graph/ready``.
    """
    cmd = [python or sys.executable, "-m", "lar_sim_node.nodes.player_node", str(bag)]
    cmd += ["--rate", repr(float(rate)), "--start-offset", repr(float(start_offset))]
    if topics:
        cmd += ["--topics", *topics]
    if clock:
        cmd.append("--clock")
    if wait_subscribers_s > 0:
        cmd += ["--wait-for-subscribers", repr(float(wait_subscribers_s))]
    if wait_for_ready:
        cmd += ["--wait-for-ready", *wait_for_ready]
    return cmd


def playback_options(args: argparse.Namespace) -> PlaybackOptions:
    """The options of a parsed ``lar play`` / ``lar-player-node`` command line."""
    return PlaybackOptions(rate=args.rate, start_offset=args.start_offset,
                           topics=tuple(args.topics) if args.topics else None,
                           clock=args.clock, clock_hz=args.clock_hz)


def parse_player_args(argv: Sequence[str]) -> argparse.Namespace:
    """The command line of ``lar-player-node`` (as built by :func:`player_command`), ROS
    arguments removed."""
    p = argparse.ArgumentParser(prog="lar-player-node",
                                description="Republish a bag with the recorded timing.")
    p.add_argument("bag", type=Path)
    p.add_argument("--rate", type=float, default=1.0)
    p.add_argument("--start-offset", type=float, default=0.0)
    p.add_argument("--topics", nargs="+", default=None)
    p.add_argument("--clock", action="store_true")
    p.add_argument("--clock-hz", type=float, default=1000.0)
    p.add_argument("--wait-for-subscribers", type=float, default=0.0, metavar="S")
    p.add_argument("--wait-for-ready", nargs="+", default=[], metavar="ROLE")
    p.add_argument("--node-name", default="lar_player")
    return p.parse_args(argv)
