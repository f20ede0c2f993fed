"""``lar bag info BAG [--json] [--check]`` and ``lar bag repair BAG``: inspect, verify and
repair bags."""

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

    if args.check:
        return _check(args)
    info = bag_info(args.bag)
    print(json.dumps(info.to_dict(), indent=2) if args.json else format_info(info))
    return 0


def _check(args: argparse.Namespace) -> int:
    """``lar bag info --check``: verify every chunk's CRC and the data and summary CRCs
    (MCAP), then read every message; exit 1 naming the damaged chunks."""
    from lar_sim_node.io.bag import BagCorruptError, bag_info, check_mcap
    from lar_sim_node.io.bag.reader import open_reader
    from lar_sim_node.io.bag.storage import storage_file

    path = Path(args.bag)
    if path.is_file():
        open_reader(path).close()  # a file that is no bag: one-line error, exit 2
    sfile = storage_file(path) if path.exists() else path
    check = check_mcap(sfile) if sfile.suffix == ".mcap" else None
    if check is not None and not check.ok:
        if args.json:
            print(json.dumps({"path": str(path), "ok": False, **_check_dict(check)}, indent=2))
        else:
            print("\n".join([f"bag:         {path}", *check.lines()]))
        if check.damaged:
            what = f"{len(check.damaged)} damaged chunk(s), first {check.damaged[0].describe()}"
        else:
            where = ([f"{len(check.records)} damaged record(s) outside the chunks, first "
                      f"{check.records[0].describe()}"] if check.records else check.problems)
            what = "; ".join([f"data CRC {check.data_crc}", f"summary CRC {check.summary_crc}",
                              *where, f"messages lost: {check.messages_lost}"])
            if check.records or check.summary_crc == "mismatch":
                what += f"; `lar bag repair {path}` rebuilds the file from its chunks"
        raise BagCorruptError(f"bag {path} fails its check: {what}")
    info = bag_info(path)  # reads every message: what the readers will return
    if args.json:
        doc = info.to_dict()
        doc["check"] = {"ok": True, **(_check_dict(check) if check is not None else {})}
        print(json.dumps(doc, indent=2))
    else:
        lines = check.lines() if check is not None else ["check:       sqlite3, read back"]
        print(format_info(info) + "\ncheck:\n" + "\n".join("  " + x for x in lines))
    return 0


def _check_dict(check: object) -> dict[str, object]:
    from lar_sim_node.io.bag import McapCheck

    assert isinstance(check, McapCheck)
    return {"chunks": check.chunks, "chunks_with_crc": check.chunks_with_crc,
            "data_crc": check.data_crc, "summary_crc": check.summary_crc,
            "damaged": [{"index": d.index, "offset": d.offset, "start_ns": d.start_ns,
                         "end_ns": d.end_ns, "topics": list(d.topics), "reason": d.reason}
                        for d in check.damaged],
            "damaged_records": [{"what": r.what, "offset": r.offset, "end": r.end,
                                 "reason": r.reason} for r in check.records],
            "messages_lost": check.messages_lost,
            "problems": list(check.problems)}


def _repair(args: argparse.Namespace) -> int:
    from lar_sim_node.io.bag import repair_bag

    r = repair_bag(args.bag)
    for line in r.rebuilt_records:
        print(f"{r.path}: {line}")
    if r.damaged:
        from lar_sim_node.io.bag import BagCorruptError

        for line in r.damaged:
            print(f"{r.path}: damaged {line}")
        raise BagCorruptError(
            f"bag {r.path}: {len(r.damaged)} damaged chunk(s) cannot be restored (CRC or "
            "decoding fails; readers refuse them); the rest of the file is intact")
    if not (r.rebuilt_summary or r.rebuilt_metadata):
        print(f"{r.path}: healthy, {r.messages} messages; nothing to repair")
    else:
        done = [
            *(["the MCAP file from its readable chunks" if r.rebuilt_records else
               "MCAP summary"] if r.rebuilt_summary else []),
            *(["metadata.yaml"] if r.rebuilt_metadata else []),
        ]
        tail = (f", {r.dropped_bytes} bytes of an incomplete tail dropped"
                if r.dropped_bytes or not r.rebuilt_records else "")
        print(f"{r.path}: rebuilt {' and '.join(done)}; {r.messages} messages readable{tail}")
    return 0


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``lar bag info`` and ``lar bag repair``."""
    bag = subparsers.add_parser("bag", help="inspect or repair a rosbag2 bag")
    sub = bag.add_subparsers(dest="bag_command", metavar="BAG_COMMAND", required=True)
    p = sub.add_parser("info", help="topics, types, counts, rates, duration and provenance")
    p.add_argument("bag", type=Path, help="bag folder or .mcap file")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--check", action="store_true",
                   help="verify every chunk's CRC and the data/summary CRCs; exit 1 naming "
                        "damaged chunks (index, byte offset, time range, topics)")
    p.set_defaults(func=_info)
    p = sub.add_parser(
        "repair",
        help="make a bag of a killed recorder readable (in place)",
        description="Cut an incomplete tail, rewrite the MCAP summary and metadata.yaml.",
    )
    p.add_argument("bag", type=Path)
    p.set_defaults(func=_repair)
