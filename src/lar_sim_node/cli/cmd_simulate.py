"""``lar simulate SCENARIO``: the in-process run (plant 1 kHz; with a controller, the same
multi-rate loop as the ROS 2 graph: drives 500 Hz, GPS and controller 10 Hz)."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from lar_sim_node.cli.args import (
    MAX_DURATION_S,
    MAX_WAIT_S,
    RECORD_IN_RUN_DIR,
    add_foxglove_arguments,
    add_output_arguments,
    add_scenario_arguments,
    check_run_window,
    controller_name,
    float_in,
    nonnegative_float,
    run_seed,
    seconds_in,
)
from lar_sim_node.cli.common import (
    Progress,
    bag_output,
    emit,
    new_output_file,
    output_folder,
    replace_bag,
)

if TYPE_CHECKING:
    import numpy as np

    from lar_sim_node.io.live.feed import SimFeed

__all__ = ["register", "save_histories"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("simulate", help="run a scenario in-process",
                       description="Run the scenario in one process from its static "
                                   "equilibrium and print summary statistics.")
    add_scenario_arguments(p)
    p.add_argument("--duration", type=seconds_in(MAX_DURATION_S),
                   help="simulated time [s] (default: scenario)")
    p.add_argument("--seed", type=run_seed, help="random seed (default: scenario)")
    p.add_argument("--controller", type=controller_name,
                   help="controller name (default: the scenario's)")
    p.add_argument("--skip", type=nonnegative_float, default=0.0,
                   help="seconds at the start left out of the statistics")
    p.add_argument("--out", type=Path, help="save the full time histories (.npz)")
    add_output_arguments(p, what="write the run as a bag (the topics, layout and log "
                                 "times of `lar run --record`, with its provenance)")
    p.add_argument("--run-dir", type=Path, default=None,
                   help="folder for summary.png (and, with --record, params.yaml and "
                        "provenance.json); default runs/<name>-<time>")
    p.add_argument("--no-plot", action="store_true", help="do not write summary.png")
    p.add_argument("--json", action="store_true", help="print JSON")
    add_foxglove_arguments(p)
    p.add_argument("--pace", type=float_in(0.0, 1e6, low_open=False), default=1.0, metavar="X",
                   help="with --foxglove: sim seconds per wall second (1 = real time; "
                        "0 = as fast as it goes)")
    p.add_argument("--foxglove-hold", type=seconds_in(MAX_WAIT_S, zero=True),
                   default=0.0, metavar="S",
                   help="with --foxglove: keep serving S wall seconds after the run")
    p.set_defaults(func=run)


def save_histories(path: Path, histories: dict[str, np.ndarray], meta: dict[str, object]) -> None:
    """Write histories as ``.npz``: one array per key (SI units, world frame, see
    docs/outputs.md) plus ``meta_json`` (scenario, seed, duration, units, version) and
    ``lar_sim_version``."""
    import numpy as np

    from lar_sim_node.errors import LarError
    from lar_sim_node.io.jsonable import to_jsonable, version_array, with_version

    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(path, **histories, **version_array(),
                            meta_json=np.array(json.dumps(to_jsonable(with_version(meta)))))
    except OSError as exc:  # e.g. the disk filled up during the run
        raise LarError(f"--out {path}: cannot write ({exc.strerror or exc})") from None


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
    from lar_sim_node.config.loader import scenario_from_args
    from lar_sim_node.sim.summary import histories_of, summarize
    from lar_sim_node.studies.passive import run_passive

    sc = scenario_from_args(args)
    duration = sc.simulation.duration if args.duration is None else args.duration
    seed = sc.simulation.seed if args.seed is None else args.seed
    controller = args.controller or str(sc.controller.get("name", "none"))
    check_run_window(sc, duration, args.skip)  # before anything is computed
    if args.out:
        new_output_file(args.out, overwrite=args.overwrite)
    if args.run_dir is not None:
        output_folder(args.run_dir, "--run-dir")
    run_dir = (args.run_dir or Path("runs") / f"{sc.name}-{time.strftime('%Y%m%d-%H%M%S')}")
    if not args.no_plot or args.record is not None:  # the default folder, before the run
        output_folder(run_dir, "--run-dir" if args.run_dir else "the run folder")
    if args.record is not None:
        if args.record == RECORD_IN_RUN_DIR:
            from lar_sim_node.io.run_folder import DEFAULT_BAG_NAME, default_run_dir

            args.run_dir = run_dir = args.run_dir or default_run_dir(sc.name)
            args.record = Path(run_dir) / DEFAULT_BAG_NAME
        bag_output(args.record, "--record", overwrite=args.overwrite)
    recorder = _bag_recorder(args, sc, controller, seed, duration, run_dir) \
        if args.record else None
    progress = Progress(duration, f"lar simulate {sc.name}")
    t0 = time.perf_counter()
    live = _live_view(args, sc) if args.foxglove else None
    if live is not None:
        from lar_sim_node.sim.loop import run_in_process

        try:
            result = run_in_process(sc, duration=duration, seed=seed, controller=controller,
                                    progress=progress, on_period=live, observer=recorder)
            live.finish()
            time.sleep(args.foxglove_hold)
        finally:
            live.server.close()
            if recorder is not None:
                recorder.close()
        hist = histories_of(result.histories)
    elif controller == "none" and recorder is None:
        hist = histories_of(run_passive(sc, duration=duration, seed=seed, progress=progress))
    else:  # the graph's composition (a recorded run with "none": zero commands, as lar run)
        from lar_sim_node.sim.loop import run_in_process

        try:
            result = run_in_process(sc, duration=duration, seed=seed, controller=controller,
                                    progress=progress, observer=recorder)
        finally:
            if recorder is not None:
                recorder.close()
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
    if recorder is not None:
        summary["bag"] = str(args.record)
    if not args.no_plot:
        from lar_sim_node.cli.cmd_plot import save_summary_png
        from lar_sim_node.studies.run_figure import series_from_histories

        series = series_from_histories(hist, sc.geometry.platform_target(),
                                       f"lar simulate {sc.name}, {controller}, seed {seed}")
        summary["summary_png"] = str(save_summary_png(series, run_dir / "summary.png"))
    emit(summary, args.json)
    return 0


def _bag_recorder(args: argparse.Namespace, sc: object, controller: str, seed: int,
                  duration: float, run_dir: Path) -> Any:
    """The bag writer of ``--record``: the graph's ``params.yaml`` for this run written
    into ``run_dir`` (as ``lar run --dry-run`` would) and the provenance stored."""
    from lar_sim_node.io.provenance import PROVENANCE, provenance_of
    from lar_sim_node.io.sim_bag import SimBagRecorder
    from lar_sim_node.launch.plan import LaunchOptions, prepare

    source = getattr(sc, "source_path", None)  # a --config-dir scenario by its path
    plan = prepare(LaunchOptions(str(source) if source else args.scenario,
                                 overrides=tuple(args.overrides or ()),
                                 controller=controller, duration=duration, seed=seed,
                                 run_dir=run_dir, record=args.record))
    replace_bag(args.record)  # --overwrite: after the last check (prepare), before the run
    prov = provenance_of(plan.scenario, producer="lar simulate",
                         overrides=tuple(args.overrides or ()), seed=seed,
                         controller=controller, duration_s=plan.duration, clock="in-process",
                         params_yaml=(plan.run_dir / "params.yaml").read_text())
    (plan.run_dir / "provenance.json").write_text(json.dumps({PROVENANCE: prov.to_metadata()},
                                                             indent=1))
    return SimBagRecorder(args.record, metadata={PROVENANCE: prov.to_metadata()},
                          drive_rate_hz=plan.scenario.winch.rate_hz,
                          control_rate_hz=float(plan.params["controller"]["rate_hz"]),  # type: ignore[arg-type]
                          winches=plan.params["controller"]["winch_positions"])  # type: ignore[arg-type]
