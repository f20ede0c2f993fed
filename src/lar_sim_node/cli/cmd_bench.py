"""``lar bench [core|graph|design|record|studies|cli]``: benchmarks that print figures (not
tests)."""

from __future__ import annotations

import argparse

from lar_msgs.errors import UserError, shown
from lar_sim_node.cli.args import MAX_WAIT_S, int_in, seconds_in
from lar_sim_node.cli.common import emit

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("bench", help="measure speed (prints figures)",
                       description="core: plant rtf, µs per right-hand side, full-model rtf; "
                                   "graph: the ROS 2 graph in lockstep and realtime; design: "
                                   "linearize + FF+LQG design time and µs per LQG step; "
                                   "record: recorder throughput and drops; studies: the study "
                                   "engine's speed-up (--workers 1, local pool, Ray) on a "
                                   "10-case study of --seconds passive runs; cli: wall time "
                                   "(min, median of --runs) of 'lar --help' and other short "
                                   "command lines.")
    p.add_argument("what", nargs="?", default="core",
                   choices=["core", "graph", "design", "record", "studies", "cli"])
    p.add_argument("--seconds", type=seconds_in(MAX_WAIT_S), default=None,
                   help="simulated seconds to time (default 20; studies: 240 per case)")
    p.add_argument("--compare", action="store_true",
                   help="core: also run MoorDyn (pip moordyn, dev extra) on the same three "
                        "tethers and end motions at its stable step, and print our/its "
                        "real-time factor")
    p.add_argument("--runs", type=int_in(1, 10_000), default=10,
                   help="cli: processes per command line (10)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--foxglove", action="store_true",
                   help="graph: also the live view's cost (lockstep without / with "
                        "the Foxglove bridge and a subscribed client, paired)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    seconds = args.seconds if args.seconds is not None else (240.0 if args.what == "studies"
                                                             else 20.0)
    if args.compare and args.what != "core":
        raise UserError(f"--compare goes with 'lar bench core', not {shown(args.what)}")
    if args.what == "core":
        from lar_sim_node.bench.core import bench_core

        if args.compare:
            from lar_sim_node.bench.compare import compare, require_moordyn

            require_moordyn()  # before the long core run
        result: dict[str, object] = dict(bench_core(seconds))
        if args.compare:
            result.update({f"compare_{k}": v for k, v in compare(seconds).items()})
    elif args.what == "graph":
        from lar_sim_node.bench import graph as bench_graph
        result = dict(bench_graph.run(json=args.json, foxglove=args.foxglove))
    elif args.what == "design":
        from lar_sim_node.bench import design as bench_design
        result = dict(bench_design.run())
    elif args.what == "cli":
        from lar_sim_node.bench import startup as bench_startup
        result = dict(bench_startup.run(args.runs))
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
