"""``lar param list|describe|dump|get|set NODE ...``: parameters of a running node (the
role of PC #3). ``describe`` prints each parameter's type, unit, range and meaning (the
descriptors the controller node generates from its gain schema); ``dump`` prints a
params file (``ros__parameters`` YAML) that ``--params-file`` reads back."""

from __future__ import annotations

import argparse
import json

from lar_msgs.errors import shown
from lar_sim_node.cli.args import MAX_WAIT_S, check_domain, seconds_in
from lar_sim_node.cli.cmd_topic import add_domain_arguments

__all__ = ["parse_value", "register"]


def parse_value(text: str) -> object:
    """A command-line value as YAML: ``0.5`` → float, ``[0, 0, 175]`` → list, ``pid`` → str.

    Read by the configuration's YAML loader (no anchors or aliases, bounded nesting and
    integers, ``38e9`` a number), so a value cannot expand or hang the command."""
    import yaml

    from lar_sim_node.config.parts import yaml_load
    from lar_sim_node.errors import LarConfigError

    try:
        value = yaml_load(text)
    except yaml.YAMLError:
        raise LarConfigError(f"VALUE {shown(text)}: not a YAML value (e.g. 0.5, true, [0.0, 0.0, "
                             "175.0], pid)") from None
    if isinstance(value, list) and value and all(isinstance(v, int | float) for v in value):
        return [float(v) for v in value]
    return value


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``lar param``."""
    p = sub.add_parser("param", help="list, describe, dump, get or set parameters of a "
                                      "running node")
    psub = p.add_subparsers(dest="param_command", metavar="ACTION", required=True)
    ls = psub.add_parser("list", help="names of the node's parameters")
    ls.add_argument("node", help="node name, e.g. controller or lar_controller")
    d = psub.add_parser("describe", help="type, unit, range and meaning of parameters")
    d.add_argument("node")
    d.add_argument("names", nargs="*", help="parameters (default: all)")
    d.add_argument("--json", action="store_true", help="print JSON instead of a table")
    du = psub.add_parser("dump", help="all parameters as a params file (YAML)")
    du.add_argument("node")
    g = psub.add_parser("get", help="print a parameter")
    g.add_argument("node", help="node name, e.g. controller or lar_controller")
    g.add_argument("name")
    s = psub.add_parser("set", help="set a parameter (validated by the node)")
    s.add_argument("node")
    s.add_argument("name")
    s.add_argument("value", help="YAML value: 0.5, true, [0.0, 0.0, 175.0], pid")
    for q in (ls, d, du, g, s):
        q.add_argument("--timeout", type=seconds_in(MAX_WAIT_S), default=30.0,
                       help="seconds to wait for the node and its parameter services")
        add_domain_arguments(q)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Dispatch ``lar param ACTION``."""
    check_domain(args.domain_id, args.network)
    value = parse_value(args.value) if args.param_command == "set" else None  # before ROS
    from lar_sim_node.ros import introspect as ri  # rclpy: only once the values are good

    with ri.session(args.domain_id, network=args.network) as node:
        if args.param_command == "list":
            print("\n".join(ri.list_params(node, args.node, args.timeout)))
        elif args.param_command == "describe":
            rows = ri.describe_params(node, args.node, list(args.names), args.timeout)
            print(json.dumps(rows, indent=1) if args.json else _table(rows))
        elif args.param_command == "dump":
            import yaml

            print(yaml.safe_dump(ri.dump_params(node, args.node, args.timeout),
                                 sort_keys=True), end="")
        elif args.param_command == "get":
            print(json.dumps(ri.get_param(node, args.node, args.name, args.timeout)))
        else:
            current = ri.get_param(node, args.node, args.name, args.timeout)
            if isinstance(current, float) and isinstance(value, int) \
                    and not isinstance(value, bool):
                value = float(value)
            ri.set_param(node, args.node, args.name, value, args.timeout)
            print(f"{args.node} {args.name} = {json.dumps(value)}")
    return 0


def _table(rows: list[dict[str, object]]) -> str:
    """One line per parameter: name, type, range, description, constraints."""
    lines = []
    for r in rows:
        rng = r.get("range")
        span = f"[{rng[0]:g}, {rng[1]:g}]" if isinstance(rng, list) else ""
        extra = f"  ({r['constraints']})" if r["constraints"] else ""
        lines.append(f"{r['name']:<24} {r['type']:<13} {span:<12} {r['description']}{extra}")
    return "\n".join(lines)
