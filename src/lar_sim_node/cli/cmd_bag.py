"""``lar bag info BAG [--json]`` and ``lar bag repair BAG``: inspect and repair bags."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

__all__ = ["format_info", "register"]


def format_info(info: object) -> str:
    """Human-readable table of a :class:`~lar_sim_node.io.bag.BagInfo`."""
    from lar_sim_node.io.bag import BagInfo

    assert isinstance(info, BagInfo)
    lines = [
        f"bag:       {info.path}",
        f"storage:   {info.storage}",
        f"duration:  {info.duration_s:.3f} s",
        f"start:     {info.start_ns * 1e-9:.9f} s",
        f"end:       {info.end_ns * 1e-9:.9f} s",
        f"messages:  {info.message_count}",
        f"chunks:    {info.compression or 'uncompressed'}",
    ]
    w_topic = max([len("topic"), *(len(t.topic) for t in info.topics)])
    w_type = max([len("type"), *(len(t.msgtype) for t in info.topics)])
    lines.append(f"{'topic':<{w_topic}}  {'type':<{w_type}}  {'count':>8}  {'rate_hz':>9}")
    for t in info.topics:
        rate = "-" if math.isnan(t.rate_hz) else f"{t.rate_hz:9.2f}"
        lines.append(f"{t.topic:<{w_topic}}  {t.msgtype:<{w_type}}  {t.count:>8}  {rate:>9}")
    lines += _provenance_lines(info.metadata)
    return "\n".join(lines)


def _provenance_lines(metadata: dict[str, dict[str, str]]) -> list[str]:
    """The provenance block of ``lar bag info`` (the YAML texts by size only)."""
    from lar_sim_node.io.provenance import PROVENANCE, Provenance

    if PROVENANCE not in metadata:
        return ["provenance: none stored (a bag written before provenance, or not by lar)"]
    prov = Provenance.from_metadata(metadata[PROVENANCE])
    lines = ["provenance:"]
    lines += [f"  {k + ':':<14} {v}" for k, v in prov.brief().items()]
    for key in ("scenario_yaml", "params_yaml"):
        text = getattr(prov, key)
        lines.append(f"  {key + ':':<14} {len(text.splitlines())} lines "
                     "(--json prints them)" if text else f"  {key + ':':<14} -")
    return lines


def _info(args: argparse.Namespace) -> int:
    from lar_sim_node.io.bag import bag_info

    info = bag_info(args.bag)
    print(json.dumps(info.to_dict(), indent=2) if args.json else format_info(info))
    return 0


def _repair(args: argparse.Namespace) -> int:
    from lar_sim_node.io.bag import repair_bag

    r = repair_bag(args.bag)
    if not (r.rebuilt_summary or r.rebuilt_metadata):
        print(f"{r.path}: healthy, {r.messages} messages; nothing to repair")
    else:
        done = [
            *(["MCAP summary"] if r.rebuilt_summary else []),
            *(["metadata.yaml"] if r.rebuilt_metadata else []),
        ]
        print(
            f"{r.path}: rebuilt {' and '.join(done)}; {r.messages} messages readable, "
            f"{r.dropped_bytes} bytes of an incomplete tail dropped"
        )
    return 0


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``lar bag info`` and ``lar bag repair``."""
    bag = subparsers.add_parser("bag", help="inspect or repair a rosbag2 bag")
    sub = bag.add_subparsers(dest="bag_command", metavar="BAG_COMMAND", required=True)
    p = sub.add_parser("info", help="topics, types, counts, rates, duration and provenance")
    p.add_argument("bag", type=Path, help="bag folder or .mcap file")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=_info)
    p = sub.add_parser(
        "repair",
        help="make a bag of a killed recorder readable (in place)",
        description="Cut an incomplete tail, rewrite the MCAP summary and metadata.yaml.",
    )
    p.add_argument("bag", type=Path)
    p.set_defaults(func=_repair)
