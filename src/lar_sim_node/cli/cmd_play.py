"""``lar play BAG [--rate R] [--start-offset S] [--topics ...] [--clock]``.

Runs the player node (:mod:`lar_sim_node.nodes.player_node`) in this process. DDS stays on
loopback (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` unless already set).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from lar_sim_node.cli.args import (
    MAX_DURATION_S,
    MAX_WAIT_S,
    check_domain,
    domain_id,
    float_in,
    seconds_in,
)

__all__ = ["register"]


def _refuse_damaged(bag: Path) -> None:
    """Raise :class:`~lar_sim_node.io.bag.BagCorruptError` (exit 1) naming the first
    damaged chunk of an MCAP bag, so that playback never stops half-way through."""
    from lar_sim_node.io.bag import BagCorruptError, check_mcap
    from lar_sim_node.io.bag.storage import storage_file

    sfile = storage_file(Path(bag))
    damaged = check_mcap(sfile).damaged if sfile.suffix == ".mcap" else []
    if damaged:
        raise BagCorruptError(f"play: bag {bag} has {len(damaged)} damaged chunk(s), first "
                              f"{damaged[0].describe()}; `lar bag info --check {bag}`")


def _play(args: argparse.Namespace) -> int:
    from lar_sim_node.io.player import playback_options, schedule

    # bag and topic errors before ROS starts: types, then every chunk's CRC
    next(iter(schedule(args.bag, playback_options(args))), None)
    _refuse_damaged(args.bag)
    check_domain(args.domain_id)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    if args.domain_id is not None:
        os.environ["ROS_DOMAIN_ID"] = str(args.domain_id)
    from lar_sim_node.nodes import player_node
    status = player_node.run(args)
    if status == 130:  # Ctrl-C: what was published so far is printed above
        print("lar play: interrupted", file=sys.stderr)
    return status


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``lar play``."""
    p = subparsers.add_parser(
        "play",
        help="republish a bag with its recorded timing",
        description="Publish the stored serialized messages paced by their log times.",
    )
    p.add_argument("bag", type=Path)
    p.add_argument("--rate", type=float_in(0.0, 1000.0),
                   default=1.0, help="speed factor (default 1)")
    p.add_argument("--start-offset", type=seconds_in(MAX_DURATION_S, zero=True),
                   default=0.0, metavar="S",
                   help="skip S s")
    p.add_argument("--topics", nargs="+", default=None, help="only these topics")
    p.add_argument("--clock", action="store_true", help="publish /clock from the bag time")
    p.add_argument("--clock-hz", type=float_in(0.0, 10000.0, unit="Hz"),
                   default=1000.0, help="max /clock rate [Hz]")
    p.add_argument(
        "--wait-for-subscribers",
        type=seconds_in(MAX_WAIT_S, zero=True),
        default=0.0,
        metavar="S",
        help="wait up to S s until every topic has a subscriber",
    )
    p.add_argument(
        "--wait-for-ready",
        nargs="+",
        default=[],
        metavar="ROLE",
        help="also wait until these roles (e.g. recorder) announced /lar/graph/ready",
    )
    p.add_argument("--domain-id", type=domain_id, default=None, help="ROS_DOMAIN_ID of the graph")
    p.add_argument("--node-name", default="lar_player")
    p.set_defaults(func=_play)
