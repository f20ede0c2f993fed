"""``lar bench [core|graph|design|record|studies]``: benchmarks that print figures (not tests)."""

from __future__ import annotations

import argparse

from lar_sim_node.cli.common import emit

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("bench", help="measure speed (prints figures)",
                       description="core: plant rtf, µs per right-hand side, full-model rtf; "
                                   "graph: the ROS 2 graph in lockstep and realtime; design: "
                                   "linearize + FF+LQG design time and µs per LQG step; "
                                   "record: recorder throughput and drops; studies: the study "
                                   "engine's speed-up (--workers 1, local pool, Ray) on a "
                                   "10-case study of --seconds passive runs.")
    p.add_argument("what", nargs="?", default="core",
                   choices=["core", "graph", "design", "record", "studies"])
    p.add_argument("--seconds", type=float, default=None,
                   help="simulated seconds to time (default 20; studies: 240 per case)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--foxglove", action="store_true",
                   help="graph: also the live view's cost (lockstep without / with "
                        "the Foxglove bridge and a subscribed client, paired)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    seconds = args.seconds if args.seconds is not None else (240.0 if args.what == "studies"
                                                             else 20.0)
    if args.what == "core":
        from lar_sim_node.bench.core import bench_core

        result: dict[str, object] = dict(bench_core(seconds))
    elif args.what == "graph":
        from lar_sim_node.bench import graph as bench_graph
        result = dict(bench_graph.run(json=args.json, foxglove=args.foxglove))
    elif args.what == "design":
        from lar_sim_node.bench import design as bench_design
        result = dict(bench_design.run())
    elif args.what == "studies":
        from lar_sim_node.bench import studies as bench_studies
        result = dict(bench_studies.run(10, seconds))
    else:
        from lar_sim_node.bench.record import bench_record, bench_record_graph, bench_write

        result = {"writer_msgs_per_s": bench_write()}
        result.update({f"flood_{k}": v for k, v in bench_record().items()})
        result.update({f"lockstep_{k}": v for k, v in
                       bench_record_graph("symmetric", seconds, "pid").items()})
    emit(result, args.json)
    return 0
