"""``lar fit-gm RECORD``: Gauss–Markov parameters of a leash-disturbance record (Table 6.3).

The record (CSV ``t_s,wx_N,wy_N,wz_N``, or ``.npz`` with ``t`` and ``w`` or
``leash_force_platform`` as ``lar simulate --out`` writes) is resampled to ``--rate``
(block averages of faster records), its mean removed and divided by the platform mass
(eq. 6.2: ``w`` in m/s²); each component is then fitted by a first- or second-order
Gauss–Markov autocorrelation (eqs. 6.17–6.20, Figure 6.19) with
:func:`lar_controller.design.gauss_markov.fit_disturbance`. The output has Table 6.3's columns:
σ², τ and Q = 2σ²/τ (first order); σ², a, c, ζ, ω_n and Q = 1 (second order).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from lar_msgs.errors import shown
from lar_sim_node.cli.args import (
    MAX_DURATION_S,
    float_in,
    seconds_in,
)
from lar_sim_node.cli.common import emit
from lar_sim_node.errors import LarConfigError

__all__ = ["register", "run"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("fit-gm", help="fit Gauss-Markov models to a leash-force record",
                       description="First/second-order Gauss-Markov fit of each component of "
                                   "a leash-force record (Table 6.3, Figure 6.19).")
    p.add_argument("record", type=Path, help="CSV t_s,wx_N,wy_N,wz_N or .npz (t, w)")
    p.add_argument("--orders", default="1,2,1",
                   help="model order per axis x,y,z (Table 6.3: 1,2,1)")
    p.add_argument("--mass", type=float_in(0.0, 1000.0, unit="kg"), default=17.9,
                   help="platform mass m_p [kg]: w = F/m_p (eq. 6.2); 1 keeps newtons")
    p.add_argument("--rate", type=float_in(0.0, 10000.0, unit="Hz"), default=10.0,
                   help="resample to this rate [Hz]")
    p.add_argument("--max-lag", type=seconds_in(MAX_DURATION_S),
                   help="longest lag fitted [s] (default: a tenth of the record)")
    p.add_argument("--skip", type=seconds_in(MAX_DURATION_S, zero=True), default=0.0,
                   help="seconds left out at the start")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def _orders(text: str) -> tuple[int, ...]:
    try:
        orders = tuple(int(v) for v in text.split(","))
    except ValueError:
        raise LarConfigError(f"--orders: expected three of 1 or 2 like 1,2,1, got {shown(text)}") \
            from None
    if len(orders) != 3 or any(o not in (1, 2) for o in orders):
        raise LarConfigError(f"--orders: expected three of 1 or 2 like 1,2,1, got {shown(text)}")
    return orders


def _row(gm: object) -> dict[str, object]:
    d: dict[str, object] = {"order": gm.order, "sigma2": gm.sigma2, "Q": gm.Q}  # type: ignore[attr-defined]
    if gm.order == 1:  # type: ignore[attr-defined]
        d["tau_s"] = gm.tau  # type: ignore[attr-defined]
    else:
        a, _, c = gm.abc  # type: ignore[attr-defined]
        d.update({"zeta": gm.zeta, "omega_n_rad_s": gm.omega_n, "a": a, "c": c})  # type: ignore[attr-defined]
    return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in d.items()}


def run(args: argparse.Namespace) -> int:
    from lar_controller.design.gauss_markov import TABLE_6_3, fit_disturbance
    from lar_controller.errors import ControllerError
    from lar_sim_node.studies.chapter6 import read_force_record

    orders = _orders(args.orders)
    if not (args.mass > 0 and args.rate > 0 and args.skip >= 0):
        raise LarConfigError(f"--mass and --rate must be > 0 and --skip >= 0, got "
                             f"{args.mass}, {args.rate}, {args.skip}")
    rec = read_force_record(args.record).resampled(args.rate)
    keep = rec.t >= rec.t[0] + args.skip
    if keep.sum() < 16:
        raise LarConfigError(f"{args.record}: fewer than 16 samples left after --skip "
                             f"{args.skip} s at {args.rate:g} Hz")
    F = rec.w[keep]
    w = (F - F.mean(axis=0)) / args.mass
    try:
        fits = fit_disturbance(w, 1.0 / args.rate, orders=orders, max_lag=args.max_lag)
    except ControllerError as exc:
        raise LarConfigError(f"{args.record}: {exc}") from None
    out: dict[str, object] = {
        "record": str(args.record), "samples": int(keep.sum()), "rate_hz": args.rate,
        "duration_s": float(rec.t[keep][-1] - rec.t[keep][0]), "mass_kg": args.mass,
        "units": "sigma2 in (m/s^2)^2 of w = (F - mean)/m_p" if args.mass != 1.0 else
                 "sigma2 in N^2", "mean_N": F.mean(axis=0).tolist(),
        "std_N": F.std(axis=0).tolist()}
    for axis, gm in zip("xyz", fits, strict=True):
        out[f"w{axis}"] = _row(gm)
    out["table_6_3"] = {f"w{axis}": _row(gm) for axis, gm in zip("xyz", TABLE_6_3, strict=True)}
    emit(out, args.json)
    return 0
