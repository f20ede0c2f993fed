"""``lar bench [core|graph|design|record]``: benchmarks that print figures (not tests)."""

from __future__ import annotations

import argparse

from lar_sim_node.cli.common import emit

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("bench", help="measure speed (prints figures)",
                       description="core: plant rtf, µs per right-hand side, full-model rtf; "
                                   "graph: the ROS 2 graph in lockstep and realtime; design: "
                                   "linearize + FF+LQG design time and µs per LQG step; "
                                   "record: recorder throughput and drops.")
    p.add_argument("what", nargs="?", default="core",
                   choices=["core", "graph", "design", "record"])
    p.add_argument("--seconds", type=float, default=20.0, help="simulated seconds to time")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.what == "core":
        from lar_sim_node.bench.core import bench_core

        result: dict[str, object] = dict(bench_core(args.seconds))
    elif args.what == "graph":
        from lar_sim_node.bench import graph as bench_graph
        result = dict(bench_graph.run(json=args.json))
    elif args.what == "design":
        from lar_sim_node.bench import design as bench_design
        result = dict(bench_design.run())
    else:
        from lar_sim_node.bench.record import bench_record, bench_record_graph, bench_write

        result = {"writer_msgs_per_s": bench_write()}
        result.update({f"flood_{k}": v for k, v in bench_record().items()})
        result.update({f"lockstep_{k}": v for k, v in
                       bench_record_graph("symmetric", args.seconds, "pid").items()})
    emit(result, args.json)
    return 0
