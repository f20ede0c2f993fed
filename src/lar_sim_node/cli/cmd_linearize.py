"""``lar linearize SCENARIO``: the linear model about the static equilibrium (section 3.8)
and its oscillatory modes."""

from __future__ import annotations

import argparse
from pathlib import Path

from lar_sim_node.cli.args import add_scenario_arguments, float_in
from lar_sim_node.cli.common import emit, output_file

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("linearize", help="linear model and modes about the equilibrium",
                       description="Central-difference linearisation (eq. 3.33). Default: the "
                                   "tether-only model with the leash force at the platform "
                                   "(eq. 6.1, 168 states for 3x10); --full: with the leash and "
                                   "the aerostat (186 states).")
    add_scenario_arguments(p)
    p.add_argument("--full", action="store_true", help="complete model with the aerostat")
    p.add_argument("--out", type=Path, help="save A, B, G, C, x0 to this file (.npz, or .mat "
                   "with --format mat)")
    p.add_argument("--format", choices=["npz", "mat"], default=None,
                   help="file format of --out: NumPy .npz, or MATLAB .mat (scipy.io.savemat); "
                        "default from the suffix of --out (.mat: mat, else npz)")
    p.add_argument("--fmax", type=float_in(0.0, 1000.0, unit="Hz"), default=2.0,
                   help="list modes up to this frequency [Hz]")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lar_sim_node.analysis.linearize import linearize, modes
    from lar_sim_node.config.loader import scenario_from_args

    sc = scenario_from_args(args)
    if args.out:
        output_file(args.out)
    lm = linearize(sc, full=args.full)
    ms = modes(lm, fmax=args.fmax)
    bounce = max(ms, key=lambda m: m["platform_share_xyz"][2] * m["platform_amplitude"],
                 default=None)
    out: dict[str, object] = {"scenario": sc.name, "model": "full" if args.full else "tether-only",
                              "n_states": lm.n_states, "n_inputs": lm.B.shape[1],
                              "platform_state_rows_1based": (lm.platform_rows + 1).tolist(),
                              "geometry_hash": lm.geometry_hash, "modes": ms}
    if bounce is not None:
        out["vertical_mode"] = bounce
    if args.out:
        fmt = args.format or ("mat" if args.out.suffix == ".mat" else "npz")
        if fmt == "mat":
            lm.save_mat(str(args.out))
        else:
            lm.save(str(args.out))
        out["out"] = str(args.out)
        out["format"] = fmt
    emit(out, args.json)
    return 0
