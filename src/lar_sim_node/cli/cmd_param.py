"""``lar param get|set NODE NAME [VALUE]``: parameters of a running node (the role of PC #3)."""

from __future__ import annotations

import argparse
import json

from lar_sim_node.cli.args import check_domain, positive_seconds
from lar_sim_node.cli.cmd_topic import add_domain_arguments

__all__ = ["parse_value", "register"]


def parse_value(text: str) -> object:
    """A command-line value as YAML: ``0.5`` → float, ``[0, 0, 175]`` → list, ``pid`` → str."""
    import yaml

    from lar_sim_node.errors import LarConfigError

    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        raise LarConfigError(f"VALUE {text!r}: not a YAML value (e.g. 0.5, true, [0.0, 0.0, "
                             "175.0], pid)") from None
    if isinstance(value, list) and value and all(isinstance(v, int | float) for v in value):
        return [float(v) for v in value]
    return value


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``lar param``."""
    p = sub.add_parser("param", help="get or set a parameter of a running node")
    psub = p.add_subparsers(dest="param_command", metavar="ACTION", required=True)
    g = psub.add_parser("get", help="print a parameter")
    g.add_argument("node", help="node name, e.g. controller or lar_controller")
    g.add_argument("name")
    s = psub.add_parser("set", help="set a parameter (validated by the node)")
    s.add_argument("node")
    s.add_argument("name")
    s.add_argument("value", help="YAML value: 0.5, true, [0.0, 0.0, 175.0], pid")
    for q in (g, s):
        q.add_argument("--timeout", type=positive_seconds, default=30.0,
                       help="seconds to wait for the node and its parameter services")
        add_domain_arguments(q)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Dispatch ``lar param ACTION``."""
    check_domain(args.domain_id, args.network)
    value = parse_value(args.value) if args.param_command == "set" else None  # before ROS
    from lar_sim_node.ros import introspect as ri  # rclpy: only once the values are good

    with ri.session(args.domain_id, network=args.network) as node:
        if args.param_command == "get":
            print(json.dumps(ri.get_param(node, args.node, args.name, args.timeout)))
        else:
            current = ri.get_param(node, args.node, args.name, args.timeout)
            if isinstance(current, float) and isinstance(value, int) \
                    and not isinstance(value, bool):
                value = float(value)
            ri.set_param(node, args.node, args.name, value, args.timeout)
            print(f"{args.node} {args.name} = {json.dumps(value)}")
    return 0
