"""``lar design SCENARIO --controller KIND``: linearize the scenario and design gains.

The tether-only model of eq. 6.1 about the scenario's equilibrium (``lar_sim_node``), then
the chapter-6 design of ``lar_controller`` (winch augmentation 6.3–6.8, ZOH 6.15, LQR
with output weighting 6.9, Kalman filter with the Gauss–Markov shaping filter 6.16–6.23,
Friedland feedforward 6.33). The gain set is written with the scenario name, its
geometry hash, the rate and the weights; controllers refuse it for another geometry or
rate unless ``force: true``.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path
from typing import TYPE_CHECKING

from lar_sim_node.cli.args import (
    DESIGN_CHOICES,
    add_scenario_arguments,
    check_control_rate,
    float_in,
)
from lar_sim_node.cli.common import Progress, emit, output_file
from lar_sim_node.errors import LarConfigError

if TYPE_CHECKING:
    from lar_sim_node.design.gain_design import DesignOptions

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "design", help="design LQR/LQG/feedforward gains from the linear model",
        description="Linearize SCENARIO (tether-only model, eq. 6.1) and design the gains of "
                    "a chapter-6 controller at the control rate; write them as a gain set "
                    "(.npz) that the lqg, ff_lqg and ff_pid controllers load "
                    "(controller.gains: PATH in a scenario).",
        epilog="Defaults are the thesis' weights: Q_y = 1e6 I for lqr/lqg, 1e3 I for ff_lqg, "
               "1e2 I for ff_pid (the fictitious LQR of section 6.4.2); R = I.")
    add_scenario_arguments(p)
    p.add_argument("--controller", required=True, choices=DESIGN_CHOICES,
                   help="what to design (lqr: the full-state gain only)")
    p.add_argument("--rate", type=float_in(0.0, 10000.0, unit="Hz"), metavar="HZ",
                   help="control rate [Hz] (default: the scenario's controller.rate_hz)")
    p.add_argument("--q", type=float_in(0.0, 1e12), nargs="+", metavar="Q",
                   help="output weight: one value (Q_y = q I) or three (diag q_x q_y q_z) [1/m^2]")
    p.add_argument("--r", type=float_in(0.0, 1e12),
                   default=1.0, help="input weight R = r I [s^2/m^2]")
    p.add_argument("--accel-weight", type=float_in(0.0, 1e12, low_open=False),
                   help="LQR weight on the winch accelerations (not in the thesis; default "
                        "0 up to 10 Hz, 0.3 above)")
    p.add_argument("--sigma-gps", type=float_in(0.0, 10.0, unit="m"), metavar="M",
                   help="GPS noise assumed by the Kalman filter [m] (default: automatic "
                        "detuning, the smallest multiple of the scenario's gps_sigma_m whose "
                        "loop keeps the predicted commands within budget; the thesis' eq. "
                        "6.16 uses the true 0.005)")
    p.add_argument("--payout-noise", type=float_in(0.0, 10.0, low_open=False),
                   default=1e-6, metavar="M2_PER_S",
                   help="fictitious process noise on the payout states [m^2/s]")
    p.add_argument("--shaping", default="table6.3", metavar="table6.3|RECORD",
                   help="disturbance shaping filter: Table 6.3 or a fit to a leash-force "
                        "record (CSV t_s,wx_N,wy_N,wz_N or .npz; see lar fit-gm)")
    p.add_argument("--no-disturbance-feedback", dest="disturbance_feedback",
                   action="store_false",
                   help="lqg: feed back the plant states only (the thesis' lqgreg K); by "
                        "default the LQR also acts on the estimated disturbance states")
    p.add_argument("--out", type=Path, metavar="GAINS",
                   help="gain-set file (default: <scenario>_<kind>_<rate>hz.npz here)")
    p.add_argument("--format", choices=["npz", "mat"], default=None,
                   help="file format of --out: the gain-set .npz (what the controllers read), "
                        "or MATLAB .mat (scipy.io.savemat; for MATLAB users, not readable by "
                        "the controllers); default from the suffix of --out")
    p.add_argument("--cache", action="store_true",
                   help="write into the automatic-gains cache used by 'controller.gains: "
                        "auto' instead (default designs only)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def _options(args: argparse.Namespace, platform_mass: float) -> DesignOptions:
    from lar_sim_node.design.gain_design import DesignOptions
    from lar_sim_node.studies.chapter6 import shaping_from_record

    q = args.q
    if q is not None and len(q) not in (1, 3):
        raise LarConfigError(f"--q takes one or three values, got {len(q)}")
    shaping = None
    if args.shaping != "table6.3":
        shaping = shaping_from_record(args.shaping, platform_mass)
    return DesignOptions(q=q[0] if q is not None and len(q) == 1 else None,
                         q_xyz=tuple(q) if q is not None and len(q) == 3 else None,  # type: ignore[arg-type]
                         r=args.r, accel_weight=args.accel_weight, shaping=shaping,
                         sigma_gps=args.sigma_gps, payout_noise=args.payout_noise,
                         disturbance_feedback=args.disturbance_feedback)


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from lar_sim_node.config.loader import scenario_from_args
    from lar_sim_node.design.gain_design import DesignOptions, cache_path, design_for_scenario
    from lar_sim_node.studies.chapter6 import closed_loop_spectral_radius

    sc = scenario_from_args(args)
    opt = _options(args, sc.platform.mass)
    rate = float(sc.controller.get("rate_hz", 10.0)) if args.rate is None else args.rate  # type: ignore[arg-type]
    if not (math.isfinite(rate) and rate > 0):
        raise LarConfigError(f"--rate must be > 0 Hz, got {rate}")
    check_control_rate(sc, rate, "--rate" if args.rate is not None else "controller.rate_hz")
    fmt = args.format or ("mat" if args.out is not None and args.out.suffix == ".mat"
                          else "npz")
    if args.cache and fmt == "mat":
        raise LarConfigError("--cache stores .npz gain sets only (no --format mat)")
    if args.cache and (args.out is not None or opt != DesignOptions()):
        raise LarConfigError("--cache stores the default design only (no --out, --q, --r, "
                             "--accel-weight, --sigma-gps, --payout-noise, --shaping or "
                             "--no-disturbance-feedback)")
    if args.cache:
        out = cache_path(sc, args.controller, rate_hz=rate, options=opt)
        out.parent.mkdir(parents=True, exist_ok=True)
    else:  # checked before the design (it takes up to a minute)
        out = output_file(args.out or Path(f"{sc.name}_{args.controller}_{rate:g}hz.{fmt}"))
    progress = Progress(1.0, f"lar design {sc.name} {args.controller}", unit="",
                        show_rate=False)  # the share of the design done, 0 -> 1
    t0 = time.perf_counter()
    try:
        gains, lm = design_for_scenario(sc, args.controller, rate_hz=rate, options=opt,
                                        progress=progress)
    finally:
        progress.close()
    t_design = time.perf_counter() - t0
    path = gains.save_mat(out) if fmt == "mat" else gains.save(out)
    result: dict[str, object] = {
        "scenario": sc.name, "controller": args.controller, "rate_hz": rate,
        "geometry_hash": gains.geometry_hash, "n_states": lm.n_states, "n_aug": gains.n_aug,
        "Q_y_diag": np.diag(gains.Q_y).tolist(), "R_diag": np.diag(gains.R).tolist(),
        "operating_point_m": lm.platform_position.tolist(),
        "leash_force_N": lm.w0.tolist(), "design_s": t_design, "out": str(path),
        "format": fmt}
    if gains.has_estimator:
        result["sigma_gps_design_m"] = gains.sigma_gps  # auto detuning: notes.auto_detune
    if gains.K.size:
        result["K_norm"] = float(np.linalg.norm(gains.K))
    if gains.Kff.size:
        result["Kff"] = gains.Kff.round(4).tolist()
    if gains.Kff_payout.size:
        result["Kff_payout"] = gains.Kff_payout.round(4).tolist()
    kind = {"lqr": "lqr", "lqg": "lqg", "ff_lqg": "lqg", "ff_pid": None}[args.controller]
    if kind is not None:
        result["closed_loop_max_abs_eig"] = closed_loop_spectral_radius(
            lm, kind, rate_hz=rate, gains=gains)
    result["notes"] = json.loads(gains.notes)
    emit(result, args.json)
    return 0
