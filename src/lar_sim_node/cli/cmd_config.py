"""``lar config SCENARIO [--set k=v ...] [--json]``: show a scenario as the simulator sees it.

Loads and validates the scenario exactly as every other command does (parts, ``--set``
overrides, ranges), then prints the resolved values in SI units and radians with a few
derived ones (tether EA, winch and platform positions). ``lar config --list`` lists the
scenarios of every directory searched (``--config-dir``, ``$LAR_CONFIG_PATH``, the shipped
``config/``), each directory with the number of scenarios taken from it. A bad file is one
error line and exit status 2.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

__all__ = ["register"]


def _description(path: Path) -> str:
    """The ``description`` of a scenario file, or what is wrong with the file (one line)."""
    from lar_sim_node.config.parts import read_mapping
    from lar_sim_node.errors import LarConfigError

    try:
        return str(read_mapping(path).get("description", ""))
    except LarConfigError as exc:
        return f"(cannot be read: {exc})"


def _list(config_dirs: list[str], as_json: bool) -> int:
    """Print each searched directory, how many scenarios it gives, and their descriptions.

    A name already found in an earlier directory is hidden there (listed as shadowed).
    """
    from lar_sim_node import version
    from lar_sim_node.config.search import scenario_dir, scenario_files, search_dirs

    seen: set[str] = set()
    listing = []
    for d in search_dirs(config_dirs):
        files = scenario_files(d.path)
        used = {n: f for n, f in files.items() if n not in seen}
        seen |= set(files)
        listing.append({"directory": str(scenario_dir(d.path)), "origin": d.origin,
                        "scenarios": {n: _description(f) for n, f in used.items()},
                        "shadowed": sorted(set(files) - set(used))})
    if as_json:
        print(json.dumps({"search_path": listing, "lar_sim_version": version()}, indent=2))
        return 0
    for entry in listing:
        n, hidden = len(entry["scenarios"]), entry["shadowed"]
        note = f", {len(hidden)} shadowed by an earlier directory" if hidden else ""
        print(f"{entry['directory']} ({entry['origin']}): {n} scenario{'s' * (n != 1)}{note}")
        for name, description in entry["scenarios"].items():
            print(f"  {name:20s} {description}")
    return 0


def _show(args: argparse.Namespace) -> int:
    from lar_sim_node.config.loader import scenario_from_args, scenario_to_dict

    if args.list:
        return _list(list(args.config_dirs), args.json)
    if args.scenario is None:
        from lar_sim_node.errors import LarConfigError

        raise LarConfigError("give a SCENARIO (a file or a name), or --list")
    sc = scenario_from_args(args)
    data = scenario_to_dict(sc)
    if args.json:
        from lar_sim_node import version

        print(json.dumps({**data, "lar_sim_version": version()}, indent=2))
        return 0
    g, w = sc.geometry, sc.wind
    print(f"{sc.name}: {sc.description}")
    print(f"  file          {sc.source_path}")
    print(f"  geometry      {g.n_tethers} tethers, R_B {g.base_radius:g} m, zenith "
          f"{math.degrees(g.zenith):g} deg, azimuth {math.degrees(g.azimuth):g} deg, "
          f"R {g.focal_length:g} m")
    print(f"  tether        {sc.tether.name}: EA {sc.tether.EA / 1e3:.1f} kN, "
          f"{sc.tether.linear_density:g} kg/m, C_d {sc.tether.drag_coefficient:g}")
    print(f"  leash         {sc.leash.name}, {sc.leash_length:g} m, EA {sc.leash.EA / 1e3:.1f} kN")
    print(f"  aerostat      {sc.aerostat.name} ({sc.aerostat.model.value}): net lift "
          f"{sc.aerostat.net_lift:g} N, drag area {sc.aerostat.drag_area:.2f} m^2")
    print(f"  wind          {w.speed:g} m/s at {w.reference_height:g} m toward "
          f"{math.degrees(w.direction):g} deg, turbulence intensity {w.turbulence_intensity:g}")
    print(f"  controller    {sc.controller}")
    print(f"  simulation    {sc.simulation.duration:g} s, seed {sc.simulation.seed}, "
          f"dt {sc.simulation.dt:g} s")
    return 0


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``config`` subcommand."""
    from lar_sim_node.cli.args import add_config_dir_argument

    p = subparsers.add_parser(
        "config",
        help="validate a scenario and show its resolved values",
        description="Load a scenario with its parts and --set overrides, validate it, and "
        "print the values the simulator will use (SI, radians). Keys: config/README.md "
        "(shipped in the package, lar_sim_node/resources/config/README.md).",
    )
    p.add_argument("scenario", metavar="SCENARIO", nargs="?", default=None,
                   help="scenario YAML file, or a scenario name (see lar config --list)")
    p.add_argument("--set", dest="overrides", metavar="KEY=VALUE", action="append", default=[],
                   help="override a scenario key, e.g. --set wind.speed_mps=3.2 (repeatable)")
    p.add_argument("--json", action="store_true", help="print every value as JSON")
    p.add_argument("--list", action="store_true",
                   help="list the scenarios of every directory searched, and where they are")
    add_config_dir_argument(p)
    p.set_defaults(func=_show)
