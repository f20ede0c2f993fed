"""``lar static SCENARIO``: the static equilibrium (section 3.7) of a scenario."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from lar_sim_node.cli.args import add_scenario_arguments
from lar_sim_node.cli.common import emit

if TYPE_CHECKING:
    from lar_sim_node.statics.equilibrium import StaticSolution

__all__ = ["register", "static_report"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("static", help="static equilibrium of a scenario (section 3.7)",
                       description="Solve and print the static equilibrium: node positions, "
                                   "tether lengths and tensions holding the platform at the "
                                   "commanded point under the steady wind.")
    add_scenario_arguments(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--nodes", action="store_true", help="include every node position")
    p.add_argument("--stability", action="store_true",
                   help="also report the Jacobian spectrum against the RK4 stability region "
                        "(at the equilibrium and with the bottom elements reeled in to 20 m "
                        "and 10 m)")
    p.set_defaults(func=run)


def static_report(sol: StaticSolution, sc: object, *, nodes: bool = False) -> dict[str, object]:
    """The ``lar static`` keys of a solution."""
    import numpy as np

    out: dict[str, object] = {
        "scenario": getattr(sc, "name", ""),
        "mode": sol.mode.value,
        "winch_positions_m": sol.winch_positions,
        "platform_position_m": sol.platform_position,
        "tether_unstretched_length_m": sol.tether_lengths,
        "tether_tension_top_N": sol.tether_tension_top,
        "tether_tension_bottom_N": sol.tether_tension_bottom,
        "leash_tension_N": sol.leash_tension,
        "top_force_N": sol.top_force,
        "max_residual_N": sol.max_residual_N,
        "tether_EA_N": sc.tether.EA,  # type: ignore[attr-defined]
        "tether_linear_density_kg_m": sc.tether.linear_density,  # type: ignore[attr-defined]
        "iterations": sol.iterations,
    }
    if sol.leash_nodes is not None:
        d = sol.leash_nodes[-1] - sol.leash_nodes[0]
        out["leash_angle_deg"] = float(np.degrees(np.arctan2(np.hypot(d[0], d[1]), d[2])))
        out["leash_top_position_m"] = sol.leash_nodes[-1]
    if sol.aerostat is not None:
        out["aerostat_position_m"] = sol.aerostat.position
        out["aerostat_euler_deg"] = np.degrees(sol.aerostat.euler)
    if nodes:
        out["tether_nodes_m"] = sol.tether_nodes
        if sol.leash_nodes is not None:
            out["leash_nodes_m"] = sol.leash_nodes
    return out


def run(args: argparse.Namespace) -> int:
    from lar_sim_node.config.loader import scenario_from_args
    from lar_sim_node.errors import SlackTetherError, UnreachableGeometryError
    from lar_sim_node.model.wind import build_scenario_wind
    from lar_sim_node.statics.equilibrium import solve_static

    sc = scenario_from_args(args)
    wind = build_scenario_wind(sc, duration=1.0, steady=True)
    try:
        sol = solve_static(sc, wind=lambda pts: wind.mean_velocity(pts, t=0.0))
    except (UnreachableGeometryError, SlackTetherError) as exc:  # the scenario's doing
        raise type(exc)(f"{sc.source_path or sc.name}: {exc}") from None
    report = static_report(sol, sc, nodes=args.nodes)
    if args.stability:
        from lar_sim_node.analysis.stability import stability_report
        from lar_sim_node.plant import Plant

        plant = Plant(sc, duration=1.0, wind=wind, static=sol)
        lu = float(sol.tether_lengths.min() / sc.discretization.tether_elements)
        report["stability"] = stability_report(plant, (0.0, 20.0 - lu, 10.0 - lu))
    emit(report, args.json)
    return 0
