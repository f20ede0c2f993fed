"""``lar bench [core|graph|design|record|studies|cli|soak]``: benchmarks that print figures
(not tests)."""

from __future__ import annotations

import argparse

from lar_msgs.errors import UserError, shown
from lar_sim_node.cli.args import MAX_WAIT_S, float_in, int_in, seconds_in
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
                                   "command lines; soak: RSS of every node over a realtime "
                                   "run of --minutes (start, end, peak, growth per hour).")
    p.add_argument("what", nargs="?", default="core",
                   choices=["core", "graph", "design", "record", "studies", "cli", "soak"])
    p.add_argument("--seconds", type=seconds_in(MAX_WAIT_S), default=None,
                   help="simulated seconds to time (default 20; studies: 240 per case)")
    p.add_argument("--compare", action="store_true",
                   help="core: also run MoorDyn (pip moordyn, dev extra) on the same three "
                        "tethers and end motions at its stable step, and print our/its "
                        "real-time factor")
    p.add_argument("--runs", type=int_in(1, 10_000), default=10,
                   help="cli: processes per command line (10)")
    p.add_argument("--minutes", type=float_in(0.0, 24 * 60.0, unit="min"), default=None,
                   metavar="N",
                   help="soak: wall (= sim) minutes of the realtime run (60)")
    p.add_argument("--record", action="store_true",
                   help="soak: also record every topic (the recorder's RSS too)")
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
    if (args.minutes is not None or args.record) and args.what != "soak":
        raise UserError(f"--minutes and --record go with 'lar bench soak', not {shown(args.what)}")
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
    elif args.what == "soak":
        from lar_sim_node.bench import soak as bench_soak
        result = dict(bench_soak.run(60.0 if args.minutes is None else args.minutes,
                                     record=args.record))
        if not args.json:  # one line per process
            result.update(bench_soak.rss_lines(result.pop("rss")))  # type: ignore[arg-type]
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
