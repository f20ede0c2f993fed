"""``lar replay BAG_OR_CSV --scenario S``: a flight record through the tether-only model.

The measured leash force (eq. 4.2) drives the scenario's tethers and leash with the
aerostat removed (section 4.2.1), under the controller that flew or the opposite scheme
(section 5.2.3); the report (``report.md``, ``report.json``, PNG figures) compares the
measured and simulated standard deviations (Tables 4.3, 5.2, 5.3). See
:mod:`lar_sim_node.studies.replay` and ``docs/recording.md``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lar_sim_node.cli.args import (
    MAX_DURATION_S,
    replay_controller,
    run_seed,
    seconds_in,
)
from lar_sim_node.cli.common import Progress, emit, output_folder

__all__ = ["register"]


def _run(args: argparse.Namespace) -> int:
    from lar_sim_node.config.loader import resolve_scenario_path
    from lar_sim_node.studies.replay import load_flight, replay_flight, write_report

    scenario = resolve_scenario_path(args.scenario, args.config_dirs)  # --config-dir first
    record = load_flight(args.input)
    out = output_folder(args.out if args.out is not None
                        else Path(f"replay_{Path(args.input).stem}"))
    progress = Progress(1.0, f"lar replay {Path(args.input).name}")
    res = replay_flight(record, str(scenario), controller=args.controller, seed=args.seed,
                        skip=args.skip, detrend_z=args.detrend_z,
                        sensor_noise=not args.no_sensor_noise, overrides=args.overrides,
                        source=Path(args.input).name,
                        leash_direction=args.leash_direction, progress=progress)
    progress.close()
    paths = write_report(res, out)
    if args.json:
        emit({**res.numbers(), "report": str(paths["md"]), "wall_s": res.wall_time}, True)
        return 0
    print(f"replay of {res.source}: scenario {res.scenario}, controller {res.controller} "
          f"(flown: {res.controller_flown}), {res.t.size} samples, "
          f"{res.t[-1]:.1f} s simulated in {res.wall_time:.1f} s")
    print(f"{'quantity':<24} {'measured σ':>12} {'simulated σ':>12} {'diff %':>8}")
    for s in res.stats:
        fmt = "{:12.4f}" if s.unit == "m" else "{:12.1f}"
        print(f"{s.name + ' [' + s.unit + ']':<24} {fmt.format(s.measured_std)} "
              f"{fmt.format(s.simulated_std)} {s.diff_pct:+8.1f}")
    print(f"report: {paths['md']} (+ report.json, positions.png, psd.png, tensions.png)")
    return 0


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``replay`` subcommand."""
    from lar_sim_node.cli.args import add_config_dir_argument

    p = subparsers.add_parser(
        "replay",
        help="replay a flight record (bag or CSV) through the tether-only model",
        description="Drive the scenario's tethers and leash with the record's measured "
        "leash force (eq. 4.2, aerostat removed, section 4.2.1) under the controller "
        "that flew or the opposite scheme (section 5.2.3), from the static equilibrium "
        "under the first leash force, and write a report comparing measured and "
        "simulated standard deviations (report.md, report.json, PNG figures).",
    )
    p.add_argument("input", metavar="BAG_OR_CSV", help="flight CSV, or bag folder")
    p.add_argument("--scenario", required=True,
                   help="the flight's scenario (YAML file or a scenario name, see lar config "
                        "--list)")
    add_config_dir_argument(p)
    p.add_argument("--set", dest="overrides", metavar="KEY=VALUE", action="append",
                   default=[], help="override a scenario key after the replay's own "
                                    "settings (repeatable)")
    p.add_argument("--controller", type=replay_controller, default="as-flown",
                   help="as-flown (default: the record's 'controller' metadata, else the "
                        "scenario's), opposite (none <-> the scenario's PID), or a "
                        "controller name")
    p.add_argument("--leash-direction", choices=["chord", "sag"], default="chord",
                   help="direction of the measured leash tension: chord = eq. 4.2 (the GPS "
                        "baseline, default); sag = the tangent at the aerostat, eq. 4.2 "
                        "plus half the leash weight and mean-wind drag")
    p.add_argument("--seed", type=run_seed, default=0, help="seed of the run and its GPS noise")
    p.add_argument("--skip", type=seconds_in(MAX_DURATION_S, zero=True), default=0.0,
                   help="seconds at the start left out of the statistics")
    p.add_argument("--detrend-z", action="store_true",
                   help="remove a linear trend from z before sigma_z (tether creep, "
                        "section 4.2.1)")
    p.add_argument("--no-sensor-noise", action="store_true",
                   help="compare the simulated truth instead of simulated GPS fixes")
    p.add_argument("--out", type=Path, help="report folder (default: ./replay_<input name>)")
    p.add_argument("--json", action="store_true", help="print the report numbers as JSON")
    p.set_defaults(func=_run)
