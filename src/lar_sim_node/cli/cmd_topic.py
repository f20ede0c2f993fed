"""``lar topic list|echo|hz``: look at a running graph without the ros2 CLI."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from lar_sim_node.cli.args import (
    MAX_COUNT,
    MAX_WAIT_S,
    check_domain,
    domain_id,
    int_in,
    seconds_in,
)
from lar_sim_node.cli.common import emit

__all__ = ["register"]


def add_domain_arguments(p: argparse.ArgumentParser) -> None:
    """``--domain-id`` (default: ``ROS_DOMAIN_ID``) and ``--network``."""
    p.add_argument("--domain-id", type=domain_id, default=None,
                   help="the graph's ROS_DOMAIN_ID (default: the environment's)")
    p.add_argument("--network", action="store_true",
                   help="do not force LOCALHOST discovery")


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``lar topic``."""
    p = sub.add_parser("topic", help="list, echo or measure the rate of topics of a graph")
    tsub = p.add_subparsers(dest="topic_command", metavar="ACTION", required=True)
    lp = tsub.add_parser("list", help="topics and types seen on the graph")
    lp.add_argument("--wait", type=seconds_in(MAX_WAIT_S, zero=True), default=5.0,
                    help="longest discovery time [s]; returns once the list is stable")
    lp.add_argument("--json", action="store_true")
    ep = tsub.add_parser("echo", help="print messages of a topic")
    ep.add_argument("topic")
    ep.add_argument("--count", type=int_in(1, MAX_COUNT), default=1)
    ep.add_argument("--timeout", type=seconds_in(MAX_WAIT_S), default=10.0)
    hp = tsub.add_parser("hz", help="message rate of a topic (wall and sim time)")
    hp.add_argument("topic")
    hp.add_argument("--window", type=seconds_in(3600.0), default=3.0, help="measuring window [s]")
    hp.add_argument("--json", action="store_true")
    for q in (lp, ep, hp):
        add_domain_arguments(q)
    p.set_defaults(func=run)


def _to_dict(msg: Any) -> object:
    if hasattr(msg, "get_fields_and_field_types"):
        return {k: _to_dict(getattr(msg, k)) for k in msg.get_fields_and_field_types()}
    if isinstance(msg, list | tuple):
        return [_to_dict(v) for v in msg]
    if hasattr(msg, "tolist"):
        return msg.tolist()
    if isinstance(msg, bytes):
        return list(msg)
    return msg


def run(args: argparse.Namespace) -> int:
    """Dispatch ``lar topic ACTION``."""
    check_domain(args.domain_id, args.network)
    from lar_sim_node.ros import introspect as ri  # rclpy: only once the values are good

    with ri.session(args.domain_id, network=args.network) as node:
        if args.topic_command == "list":
            topics = ri.list_topics(node, args.wait)
            if args.json:
                print(json.dumps({name: types for name, types in topics}, indent=2))
            else:
                for name, types in topics:
                    print(f"{name}  [{', '.join(types)}]")
        elif args.topic_command == "echo":
            ri.echo(node, args.topic, count=args.count, timeout_s=args.timeout,
                    on_message=lambda m: print(json.dumps(_to_dict(m)), flush=True))
        else:
            emit({"topic": args.topic, **ri.hz(node, args.topic, window_s=args.window)},
                 args.json)
    sys.stdout.flush()
    return 0
