"""``lar run SCENARIO``: the rig as a multi-process ROS 2 graph
(:mod:`lar_sim_node.launch.launcher`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lar_msgs.inbox import ClockMode
from lar_sim_node.cli.args import (
    MAX_DURATION_S,
    MAX_WAIT_S,
    RECORD_IN_RUN_DIR,
    add_foxglove_arguments,
    add_output_arguments,
    add_scenario_arguments,
    check_domain,
    check_peers,
    check_run_window,
    domain_id,
    float_in,
    int_in,
    nonnegative_float,
    nonnegative_int,
    peer_hosts,
    positive_seconds,
    run_controller,
    run_seed,
    seconds_in,
)
from lar_sim_node.cli.common import Progress, bag_output, emit, output_folder, replace_bag

__all__ = ["register", "run", "stall_seconds"]


def stall_seconds(text: str) -> float:
    """``--stall-timeout``: wall seconds in 1..86400 (below 1 s a busy machine's pause
    would end a healthy run)."""
    value = positive_seconds(text)
    if not 1.0 <= value <= 86400.0:
        raise argparse.ArgumentTypeError(f"must be in 1..86400 s, got {value:g}")
    return value


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``lar run``."""
    p = sub.add_parser("run", help="run the rig as a ROS 2 graph (one process per node)",
                       description="Start plant, GPS, winch-drive and controller nodes as "
                                   "separate processes over Fast DDS (loopback), run the "
                                   "scenario, stop them and print the summary. Across hosts: "
                                   "each host runs 'lar run SCENARIO --nodes ROLES --graph-id "
                                   "ID --network' with the same scenario, options and "
                                   "ROS_DOMAIN_ID, one of them with --lead (docs/graph.md, "
                                   "'Across hosts').")
    add_scenario_arguments(p)
    p.add_argument("--clock", choices=[m.value for m in ClockMode], default="lockstep",
                   help="lockstep: deterministic, as fast as the graph goes (default); "
                        "realtime: wall-clock paced")
    p.add_argument("--controller", type=run_controller, default=None,
                   help="controller name (default: scenario's); 'external': start no "
                        "controller node, wait for your own (docs/controller_contract.md)")
    p.add_argument("--controller-timeout", type=seconds_in(MAX_WAIT_S), default=120.0, metavar="S",
                   help="with --controller external: wall seconds to wait for your node "
                        "(120); then exit 2 naming what is missing")
    p.add_argument("--duration", type=seconds_in(MAX_DURATION_S),
                   default=None, help="simulated time [s]")
    p.add_argument("--seed", type=run_seed, default=None, help="run seed (default: scenario's)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--run-dir", type=Path, default=None,
                   help="folder for the node logs and histories (default runs/<name>-<time>)")
    add_output_arguments(p, what="record every /lar topic")
    p.add_argument("--domain-id", type=domain_id, default=None,
                   help="ROS_DOMAIN_ID, 0-101 (default: a free one; DDS stays on loopback); "
                        "the graph claims it alone: exit 2 when another graph or a foreign "
                        "ROS node is on it")
    p.add_argument("--network", action="store_true",
                   help="do not force LOCALHOST discovery (a real network setup): "
                        "multicast discovery by default, see --peers")
    p.add_argument("--peers", type=peer_hosts, default=None, metavar="HOST[,HOST...]",
                   help="with --network: the other hosts (IPv4 addresses or hostnames) as "
                        "static discovery peers of every process (ROS_STATIC_PEERS; discovery "
                        "range SUBNET unless ROS_AUTOMATIC_DISCOVERY_RANGE is set), for "
                        "networks that do not carry multicast")
    p.add_argument("--nodes", type=node_list, default=None, metavar="ROLES",
                   help="across hosts: start only these roles here, a comma list of plant, "
                        "gps, winch, controller (needs --graph-id; the other hosts start the "
                        "rest)")
    p.add_argument("--graph-id", type=graph_id_arg, default=None, metavar="ID",
                   help="the graph's id (default: a fresh one); with --nodes the same on "
                        "every host: a letter, then letters, digits, '_'")
    p.add_argument("--lead", action="store_true",
                   help="with --nodes: this host leads the handshake (exactly one host): it "
                        "starts the graph once every role is ready on some host and prints "
                        "the summary; the others wait for its start")
    p.add_argument("--host-name", type=host_label, default=None, metavar="NAME",
                   help="with --nodes: this host's name in the handshake and its messages "
                        "(default <hostname>-<pid>)")
    p.add_argument("--ready-timeout", type=seconds_in(MAX_WAIT_S), default=180.0, metavar="S",
                   help="wall seconds for every node to be ready (180); across hosts the "
                        "lead then names the roles no host started, a follower the missing "
                        "start (exit 1)")
    p.add_argument("--stall-timeout", type=stall_seconds, default=60.0, metavar="S",
                   help="end the run as stalled (exit 1, naming the nodes that look stuck) "
                        "when the sim time has not advanced for S wall seconds after the "
                        "start (60; 1-86400)")
    p.add_argument("--grace", type=nonnegative_float, default=3.0,
                   help="wall seconds the graph keeps running after a node died (3)")
    p.add_argument("--rt-priority", type=nonnegative_int, default=None, metavar="N",
                   help="realtime: SCHED_FIFO priority N (1-99) of plant and drives, the plant "
                        "pinned to one CPU; default 20 where permitted (a one-line notice "
                        "where not); 0 = the default scheduler")
    p.add_argument("--respawn", type=int_in(0, 100), default=0, metavar="N",
                   help="restart a dead node other than the plant up to N times (0: a dead "
                        "node ends the run)")
    p.add_argument("--gps-latency", type=seconds_in(5.0, zero=True), default=0.0, metavar="S",
                   help="GPS latency [s], a multiple of 0.01 (default 0)")
    p.add_argument("--no-plot", action="store_true",
                   help="do not write RUN_DIR/summary.png")
    add_foxglove_arguments(p)
    p.add_argument("--foxglove-max-rate", type=float_in(0.0, 1e4, low_open=False, unit="Hz"),
                   default=100.0, metavar="HZ",
                   help="live view: at most HZ messages per channel and wall second (default "
                        "100; a faster-than-real-time run is thinned; 0 = every message)")
    p.add_argument("--dry-run", action="store_true",
                   help="validate, write RUN_DIR/params.yaml for nodes started by hand and "
                        "print their command lines; start nothing")
    p.set_defaults(func=run)


def node_list(text: str) -> tuple[str, ...]:
    """``--nodes``: a comma list of the rig's roles, each once."""
    from lar_sim_node.errors import LarConfigError
    from lar_sim_node.launch.hosts import parse_nodes

    roles = ("plant", "gps", "winch", "controller")  # lar_sim_node.launch.plan.ROLES
    try:
        return parse_nodes(text, roles)
    except LarConfigError as exc:
        why = str(exc).partition(": ")[2].partition(";")[0]
        raise argparse.ArgumentTypeError(f"must be a comma list of {', '.join(roles)}, each "
                                         f"once, got {text[:80]!r} ({why})") from None


def graph_id_arg(text: str) -> str:
    """``--graph-id``: a letter, then letters, digits, ``_`` (at most 64)."""
    from lar_sim_node.errors import LarConfigError
    from lar_sim_node.launch.hosts import check_graph_id

    try:
        return check_graph_id(text)
    except LarConfigError:
        raise argparse.ArgumentTypeError(f"must be a letter, then letters, digits or '_' (at "
                                         f"most 64), got {text[:80]!r}") from None


def host_label(text: str) -> str:
    """``--host-name``: letters, digits, ``_ . -`` (at most 64)."""
    import re

    if not re.fullmatch(r"[A-Za-z0-9_.-]{1,64}", text):
        raise argparse.ArgumentTypeError(f"must be letters, digits, '_', '.' or '-' (at most "
                                         f"64), got {text[:80]!r}")
    return text


def _bag_in_run_dir(args: argparse.Namespace, name: str) -> Path:
    """A bare ``--record``: ``RUN_DIR/bag``, in a fresh default run folder created now
    unless ``--run-dir`` names one."""
    from lar_sim_node.io.run_folder import DEFAULT_BAG_NAME, default_run_dir

    if args.run_dir is None:
        args.run_dir = default_run_dir(name)
    return Path(args.run_dir) / DEFAULT_BAG_NAME


def run(args: argparse.Namespace) -> int:
    """Run the graph; exit 0 when it completed, 1 when a node died, 130 on Ctrl-C."""
    from lar_sim_node.config.loader import resolve_scenario_path, scenario_from_args
    from lar_sim_node.launch import LaunchOptions, launch, node_command, prepare

    check_domain(args.domain_id, args.network)
    check_peers(args.peers, args.network)
    sc = scenario_from_args(args)  # every value checked before a process starts
    check_run_window(sc, sc.simulation.duration if args.duration is None else args.duration)
    if args.run_dir is not None:
        output_folder(args.run_dir, "--run-dir")
    if args.record is not None:
        if args.record == RECORD_IN_RUN_DIR:
            args.record = _bag_in_run_dir(args, sc.name)
        bag_output(args.record, "--record", overwrite=args.overwrite)
    progress = Progress(1.0, "lar run")
    scenario = resolve_scenario_path(args.scenario, args.config_dirs)  # --config-dir first
    opts = LaunchOptions(
        scenario=str(scenario), overrides=tuple(args.overrides or ()),
        clock=ClockMode(args.clock), controller=args.controller, duration=args.duration,
        seed=args.seed, run_dir=args.run_dir, record=args.record, domain_id=args.domain_id,
        network=args.network, peers=args.peers or (), grace_s=args.grace,
        rt_priority=args.rt_priority,
        respawn=args.respawn, gps_latency=args.gps_latency, by_hand=args.dry_run,
        progress=progress, controller_timeout_s=args.controller_timeout,
        stall_timeout_s=args.stall_timeout,
        foxglove=(args.foxglove_host, args.foxglove_port) if args.foxglove else None,
        foxglove_max_rate_hz=args.foxglove_max_rate, nodes=args.nodes,
        graph_id=args.graph_id, lead=args.lead, host=args.host_name,
        ready_timeout_s=args.ready_timeout)
    plan = prepare(opts)  # the last check (controller parameters): nothing started yet
    if args.dry_run:
        for role in (*plan.roles, *(["foxglove"] if args.foxglove else [])):
            print(" ".join(node_command(role, plan.run_dir / "params.yaml")))
        return 0
    if args.record is not None:
        replace_bag(args.record)  # --overwrite: after every check, before any process
    out = launch(plan)
    progress.close()
    if not args.no_plot and out.result is not None and len(out.result.histories["t"]):
        from lar_sim_node.cli.cmd_plot import save_summary_png
        from lar_sim_node.studies.run_figure import series_from_histories

        plan = out.plan
        series = series_from_histories(
            out.result.histories, plan.scenario.geometry.platform_target(),
            f"lar run {plan.scenario.name}, {plan.controller}, seed {plan.seed}")
        out.summary["summary_png"] = str(save_summary_png(series, plan.run_dir / "summary.png"))
    emit(out.summary, args.json)
    if out.message == "interrupted":  # Ctrl-C: the graph was stopped, partial results kept
        print("lar run: interrupted", file=sys.stderr)
        return 130
    if out.message:
        print(f"lar run: error: {out.message}", file=sys.stderr)
        return 1
    return 0
