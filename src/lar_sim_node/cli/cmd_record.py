"""``lar record OUT [--topics ...] [--storage mcap|sqlite3] [--duration S]``.

Runs the recorder node (:mod:`lar_sim_node.nodes.recorder_node`) in this process until
Ctrl-C / SIGTERM or ``--duration``. DDS stays on loopback
(``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` unless already set); the recorder joins the
graph of the current ``ROS_DOMAIN_ID`` (or ``--domain-id``).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from lar_sim_node.cli.args import (
    MAX_DURATION_S,
    check_domain,
    domain_id,
    seconds_in,
)
from lar_sim_node.cli.common import new_folder, output_file

__all__ = ["register"]


def _record(args: argparse.Namespace) -> int:
    from lar_sim_node.io.recorder import TopicFilter

    TopicFilter.from_args(args.topics)  # bad names are a configuration error (exit 2)
    check_domain(args.domain_id)
    new_folder(args.out, "OUT")
    if args.stats is not None:
        output_file(args.stats, "--stats")
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    if args.domain_id is not None:
        os.environ["ROS_DOMAIN_ID"] = str(args.domain_id)
    from lar_sim_node.nodes import recorder_node
    return recorder_node.run(args)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``lar record``."""
    p = subparsers.add_parser(
        "record",
        help="record topics of a running graph into a rosbag2 bag (MCAP)",
        description="Record serialized messages of all /lar topics, /clock and /diagnostics "
        "(or --topics) until Ctrl-C or --duration.",
    )
    p.add_argument("out", type=Path, help="new bag folder")
    p.add_argument("--topics", nargs="+", help="names or patterns, e.g. /lar/gps/* /clock")
    p.add_argument("--storage", choices=["mcap", "sqlite3"], default="mcap")
    p.add_argument("--duration", type=seconds_in(MAX_DURATION_S), default=None, metavar="S",
                   help="stop after S s")
    p.add_argument(
        "--stamp",
        choices=["auto", "sim", "receive", "header"],
        default="auto",
        help="log time: latest /clock sim time when present (auto), wall receive time, "
        "or each message's header.stamp (header)",
    )
    p.add_argument("--stats", type=Path, default=None, help="write JSON counts here on exit")
    p.add_argument("--domain-id", type=domain_id, default=None, help="ROS_DOMAIN_ID of the graph")
    p.add_argument(
        "--flush-period", type=seconds_in(3600.0), default=1.0, metavar="S",
        help="flush every S s (1)",
    )
    p.add_argument("--node-name", default="lar_recorder")
    p.set_defaults(func=_record)
