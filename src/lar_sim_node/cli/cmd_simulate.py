"""``lar simulate SCENARIO``: the in-process run (plant 1 kHz; with a controller, the same
multi-rate loop as the ROS 2 graph: drives 500 Hz, GPS and controller 10 Hz)."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from lar_sim_node.cli.args import (
    add_foxglove_arguments,
    controller_name,
    nonnegative_float,
    positive_seconds,
    run_seed,
)
from lar_sim_node.cli.common import Progress, emit
from lar_sim_node.config.loader import add_scenario_arguments, scenario_from_args
from lar_sim_node.io.jsonable import to_jsonable
from lar_sim_node.sim.summary import histories_of, summarize
from lar_sim_node.studies.passive import run_passive

if TYPE_CHECKING:
    from lar_sim_node.io.live.feed import SimFeed

__all__ = ["register", "save_histories"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("simulate", help="run a scenario in-process",
                       description="Run the scenario in one process from its static "
                                   "equilibrium and print summary statistics.")
    add_scenario_arguments(p)
    p.add_argument("--duration", type=positive_seconds,
                   help="simulated time [s] (default: scenario)")
    p.add_argument("--seed", type=run_seed, help="random seed (default: scenario)")
    p.add_argument("--controller", type=controller_name,
                   help="controller name (default: the scenario's)")
    p.add_argument("--skip", type=nonnegative_float, default=0.0,
                   help="seconds at the start left out of the statistics")
    p.add_argument("--out", type=Path, help="save the full time histories (.npz)")
    p.add_argument("--json", action="store_true", help="print JSON")
    add_foxglove_arguments(p)
    p.add_argument("--pace", type=nonnegative_float, default=1.0, metavar="X",
                   help="with --foxglove: sim seconds per wall second (1 = real time; "
                        "0 = as fast as it goes)")
    p.add_argument("--foxglove-hold", type=nonnegative_float, default=0.0, metavar="S",
                   help="with --foxglove: keep serving S wall seconds after the run")
    p.set_defaults(func=run)


def save_histories(path: Path, histories: dict[str, np.ndarray], meta: dict[str, object]) -> None:
    """Write histories as ``.npz``: one array per key (SI units, world frame, see
    docs/outputs.md) plus ``meta_json`` (scenario, seed, duration, units)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **histories, meta_json=np.array(json.dumps(to_jsonable(meta))))


def _live_view(args: argparse.Namespace, sc: object) -> SimFeed:
    """The live view's server and feed (``--foxglove``); a busy port is a user error."""
    from lar_msgs.errors import UserError
    from lar_sim_node.io.live.feed import LIVE_TOPICS, SimFeed
    from lar_sim_node.io.live.server import LiveServer

    try:
        server = LiveServer(LIVE_TOPICS, sc.geometry.winch_positions(),  # type: ignore[attr-defined]
                            host=args.foxglove_host, port=args.foxglove_port)
    except Exception as exc:  # foxglove-sdk raises its own error types for bind failures
        raise UserError(f"--foxglove: cannot listen on {args.foxglove_host}:"
                        f"{args.foxglove_port}: {exc}") from None
    print(f"lar simulate: Foxglove live view on ws://{args.foxglove_host}:{server.port}",
          file=sys.stderr, flush=True)
    return SimFeed(server, pace=args.pace)


def run(args: argparse.Namespace) -> int:
    sc = scenario_from_args(args)
    duration = sc.simulation.duration if args.duration is None else args.duration
    seed = sc.simulation.seed if args.seed is None else args.seed
    controller = args.controller or str(sc.controller.get("name", "none"))
    progress = Progress(duration, f"lar simulate {sc.name}")
    t0 = time.perf_counter()
    live = _live_view(args, sc) if args.foxglove else None
    if live is not None:
        from lar_sim_node.sim.loop import run_in_process

        try:
            result = run_in_process(sc, duration=duration, seed=seed, controller=controller,
                                    progress=progress, observer=live)
            live.finish()
            time.sleep(args.foxglove_hold)
        finally:
            live.server.close()
        hist = histories_of(result.histories)
    elif controller == "none":
        hist = histories_of(run_passive(sc, duration=duration, seed=seed, progress=progress))
    else:
        from lar_sim_node.sim.loop import run_in_process

        result = run_in_process(sc, duration=duration, seed=seed, controller=controller,
                                progress=progress)
        hist = histories_of(result.histories)
    wall = time.perf_counter() - t0
    progress.close()
    summary = summarize(hist, skip_s=args.skip)
    summary.update({"scenario": sc.name, "controller": controller, "seed": seed,
                    "rtf": duration / wall, "wall_s": wall})
    if args.out:
        save_histories(args.out, hist, {"scenario": sc.name, "source": sc.source_path,
                                        "seed": seed, "duration_s": duration,
                                        "controller": controller,
                                        "scenario_record": dataclasses.asdict(sc)})
        summary["out"] = str(args.out)
    emit(summary, args.json)
    return 0
