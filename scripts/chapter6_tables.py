#!/usr/bin/env python3
"""Regenerate the numbers of docs/chapter6.md (Tables 6.1, 6.2, 6.4, 6.5, 5.4 and the
non-ideal LQG of Figure 6.23) on our model and the synthetic records.

Linear study (:func:`lar_sim_node.chapter6.simulate_linear`): the reference scenario
``config/scenarios/chapter6_may27.yaml`` linearised (tether-only, 168 states), eq. 6.3
winches, controllers at 10/100/2000 Hz through a ZOH, 600 s of the synthetic May 27
record, statistics after the first 30 s. "noise" = GPS 5 mm and payout 1 mm on the
measurements (section 6.3.5); without it, the LQG is designed with R_k ≈ 10⁻¹⁰ I as
eq. 6.13. Drive limits (0.23 m/s, 5 m/s²) on unless stated.

Usage: ``.venv/bin/python scripts/chapter6_tables.py [--duration 600] [--out FILE.json]``
(about 15 minutes on a quiet 2-core machine; the 2000 Hz LQG runs 150 s).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

from lar_sim_node.studies.chapter6 import (
    closed_loop_spectral_radius,
    read_force_record,
    simulate_linear,
)
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.design.gain_design import DesignOptions, design_for_scenario
from lar_sim_node.analysis.linearize import linearize, modes

ROOT = Path(__file__).resolve().parents[1]
REF = ROOT / "config" / "scenarios" / "chapter6_may27.yaml"
MAY27 = ROOT / "data" / "chapter6_may27_synthetic.csv"
MAR11 = ROOT / "data" / "chapter6_mar11_fullmodel.csv"
PID = {"kp": 0.4, "ki": 0.05, "kd": 0.05}
# eq. 6.13: R_k = 1e-10 I, and the thesis' plant-only K (lqgreg); with the disturbance
# feedback a nearly dead-beat estimator saturates the drives (the 100 Hz loop runs away)
NOISE_FREE = DesignOptions(sigma_gps=1e-5, sigma_u=1e-5, disturbance_feedback=False)


def noise_free(rate: float) -> DesignOptions:
    """Table 6.1's designs: NOISE_FREE with a light acceleration weight above 10 Hz (the
    0.3 of the noisy default costs the noise-free 100 Hz LQR half its gain)."""
    return dataclasses.replace(NOISE_FREE, accel_weight=0.0 if rate <= 10.0 else 1e-2)
PLANT_ONLY = DesignOptions(disturbance_feedback=False)


def _row(run: object, skip: float, rho: float | None) -> dict[str, object]:
    st = run.stats(skip_s=skip)  # type: ignore[attr-defined]
    st["closed_loop_max_abs_eig"] = rho
    return st


def linear_tables(duration: float, skip: float) -> dict[str, object]:
    sc = load_scenario(REF)
    lm = linearize(sc)
    rec = read_force_record(MAY27)
    out: dict[str, object] = {"n_states": lm.n_states}

    def design(kind: str, rate: float, opt: DesignOptions | None = None) -> object:
        t0 = time.perf_counter()
        g, _ = design_for_scenario(sc, kind, rate_hz=rate, lm=lm, options=opt)
        print(f"  designed {kind} at {rate:g} Hz in {time.perf_counter() - t0:.1f} s",
              file=sys.stderr, flush=True)
        return g

    def run(tag: str, kind: str, rate: float = 10.0, gains: object = None,
            noise: bool = True, limits: bool = True, params: dict | None = None,
            record: object = rec, duration: float = duration) -> None:
        t0 = time.perf_counter()
        step = 0.0005 if rate > 100 else None
        r = simulate_linear(lm, kind, record, rate_hz=rate, duration=duration, gains=gains,  # type: ignore[arg-type]
                            params=params, gps_sigma=0.005 if noise else 0.0,
                            payout_sigma=0.001 if noise else 0.0, limits=limits, step_s=step)
        rho = None if kind == "none" else closed_loop_spectral_radius(
            lm, kind, rate_hz=rate, gains=gains, params=params)  # type: ignore[arg-type]
        out[tag] = _row(r, skip, rho)
        print(f"  {tag}: sigma {np.round(out[tag]['sigma_mm'], 2)} mm, "  # type: ignore[index]
              f"vmax {out[tag]['max_speed_mps']:.3f} m/s ({time.perf_counter() - t0:.0f} s)",  # type: ignore[index]
              file=sys.stderr, flush=True)

    # Table 6.1: discrete LQG without measurement noise, three rates
    run("none", "none")
    for rate in (10.0, 100.0, 2000.0):
        try:
            g = design("lqg", rate, noise_free(rate))
            # 2000 Hz: 20 steps of the Python controller per 10 ms, so only 150 s
            run(f"lqg_{rate:g}hz_v0", "lqg", rate, g, noise=False,
                duration=min(duration, 150.0) if rate > 100 else duration)
            if rate <= 100:
                run(f"lqr_{rate:g}hz", "lqr", rate, g, noise=False)
        except Exception as exc:
            out[f"lqg_{rate:g}hz_v0"] = {"error": str(exc)}
    # Tables 6.2 / 6.4: 10 Hz LQG and PID with and without noise
    g10 = design("lqg", 10.0)
    run("lqg_10hz", "lqg", 10.0, g10)
    run("lqg_10hz_nolimits", "lqg", 10.0, g10, limits=False)
    run("lqg_10hz_plant_only", "lqg", 10.0, design("lqg", 10.0, PLANT_ONLY))
    run("lqg_10hz_noise_free_design_df", "lqg", 10.0,
        design("lqg", 10.0, DesignOptions(sigma_gps=1e-5, sigma_u=1e-5)), noise=False)
    g10_true = design("lqg", 10.0, DesignOptions(sigma_gps=0.005, payout_noise=1e-4))
    run("lqg_10hz_true_noise_design_nolimits", "lqg", 10.0, g10_true, limits=False)
    run("pid_10hz", "pid", params=PID)
    run("pid_10hz_v0", "pid", params=PID, noise=False)
    g100 = design("lqg", 100.0)
    run("lqg_100hz", "lqg", 100.0, g100)
    run("lqg_100hz_nolimits", "lqg", 100.0, g100, limits=False)
    run("lqg_2000hz", "lqg", 2000.0, design("lqg", 2000.0), duration=min(duration, 150.0))
    # Table 6.5: feedforward
    gff = design("ff_lqg", 10.0)
    run("ff_lqr_10hz_v0", "ff_lqr", 10.0, design("ff_lqg", 10.0, NOISE_FREE), noise=False)
    run("ff_lqg_10hz", "ff_lqg", 10.0, gff)
    gffpid = design("ff_pid", 10.0)
    run("ff_pid_10hz", "ff_pid", 10.0, gffpid, params=PID)
    run("ff_pid_velocity_10hz", "ff_pid", 10.0, gffpid, params={**PID, "ff_mode": "velocity"})
    out["Kff_ff_lqg"] = gff.Kff.round(3).tolist()  # type: ignore[attr-defined]
    out["Kff_ff_pid"] = gffpid.Kff.round(3).tolist()  # type: ignore[attr-defined]
    # Figure 6.23: the alternative (complete-model, flight-1) disturbance, same designs
    if MAR11.exists():
        alt = read_force_record(MAR11)
        alt = type(alt)(alt.t, alt.w - alt.w.mean(axis=0) + lm.w0)
        run("alt_none", "none", record=alt)
        run("alt_lqr_10hz_v0", "lqr", 10.0, g10, noise=False, record=alt)
        run("alt_lqg_10hz", "lqg", 10.0, g10, record=alt)
        run("alt_ff_lqg_10hz", "ff_lqg", 10.0, gff, record=alt)
    return out


def bounce_mode() -> dict[str, object]:
    """Table 5.4 from the complete model (186 states) and the leash-stiffness study."""
    res: dict[str, object] = {}
    for tag, ov in (("flight_2005_05_06", []),
                    ("flight_2005_05_06_leash_5GPa", ["leash.youngs_modulus_Pa=5e9"]),
                    ("flight_2004_03_11", []), ("symmetric", [])):
        name = tag.split("_leash")[0]
        try:
            sc = load_scenario(name, ov)
            lm = linearize(sc, full=True)
        except Exception as exc:
            res[tag] = {"error": str(exc)}
            continue
        ms = [m for m in modes(lm, fmax=0.5) if m["platform_share_xyz"][2] > 0.8]  # type: ignore[index]
        b = max(ms, key=lambda m: m["platform_amplitude"])  # type: ignore[arg-type, return-value]
        rows = lm.platform_rows
        ev, V = np.linalg.eig(lm.A)
        k = int(np.argmin(np.abs(ev - complex(*b["eigenvalue"]))))  # type: ignore[misc]
        v = V[:, k]
        n_t = lm.n_states - 12  # aerostat body states last: (u, x, v, y, w, z, p, phi, ...)
        ratio = abs(v[rows[5]]) / max(abs(v[n_t + 5]), 1e-30)
        res[tag] = {"n_states": lm.n_states, "freq_hz": b["freq_hz"],
                    "damping_ratio": b["damping_ratio"], "eigenvalue": b["eigenvalue"],
                    "zp_over_zA": float(ratio), "wind_mps": sc.wind.speed}
        print(f"  {tag}: {res[tag]}", file=sys.stderr, flush=True)
    return res


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--skip", type=float, default=30.0)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "chapter6_results.json")
    ap.add_argument("--only", choices=["linear", "bounce"])
    args = ap.parse_args(argv)
    res: dict[str, object] = {}
    if args.out.exists():
        res = json.loads(args.out.read_text())
    if args.only in (None, "bounce"):
        res["bounce"] = bounce_mode()
    if args.only in (None, "linear"):
        res["linear"] = linear_tables(args.duration, args.skip)
        res["linear_duration_s"] = args.duration
    args.out.write_text(json.dumps(res, indent=1, default=float))
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
