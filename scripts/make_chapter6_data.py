#!/usr/bin/env python3
"""Regenerate the SYNTHETIC leash-force records of chapter 6 in the shipped ``data/``.

The thesis' measured records (May 27, 2005, Figure 6.5; March 11, 2004, Figure 6.22) are
not available. This script writes two stand-ins, labelled synthetic:

``data/chapter6_may27_synthetic.csv``
    Gauss–Markov processes with the statistics of Table 6.3 (w_x: 1st order σ² = 1.15,
    τ = 120 s; w_y: 2nd order σ² = 3.26, ζ = 0.1, ω_n from Table 6.3's a and c; w_z:
    1st order σ² = 6.66, τ = 15 s; σ² in (m/s²)² of w = F/m_p), times m_p = 17.9 kg,
    about the mean leash force of ``config/scenarios/chapter6_may27.yaml``; 3600 s at
    10 Hz, 20 s fade-in. Seed ``MAY27_SEED``.
``data/chapter6_mar11_fullmodel.csv``
    The leash force on the platform from our complete nonlinear model (rigid-body BOB,
    leash, tethers) in the turbulent flight-1 wind of ``flight_2004_03_11`` (passive,
    tether lengths fixed), 900 s, block-averaged from 1 kHz to 10 Hz. Seed ``MAR11_SEED``.

Usage: ``.venv/bin/python scripts/make_chapter6_data.py [--only may27|mar11]``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from lar_controller.design.gauss_markov import TABLE_6_3
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.config.search import shipped_data_dir
from lar_sim_node.studies.chapter6 import ForceRecord, gauss_markov_record, write_force_record

DATA = shipped_data_dir()  # src/lar_sim_node/resources/data of the checkout
MAY27_SEED = 20050527
MAR11_SEED = 20040311
MAY27_DURATION_S = 3600.0
MAR11_DURATION_S = 900.0
RATE_HZ = 10.0


def make_may27() -> Path:
    """The Table 6.3 record about the chapter6_may27 scenario's steady leash force."""
    sc = load_scenario("chapter6_may27")
    mean = sc.leash_force.steady
    assert mean is not None, "chapter6_may27.yaml must give leash_force.steady_N"
    rec = gauss_markov_record(TABLE_6_3, duration=MAY27_DURATION_S, rate_hz=RATE_HZ,
                              mass=sc.platform.mass, mean_N=mean,
                              rng=np.random.default_rng(MAY27_SEED), fade_in_s=20.0)
    comment = (
        "SYNTHETIC leash force on the platform [N], world frame (X north, Y west, Z up).\n"
        "Not a measurement: Gauss-Markov processes with the statistics of Table 6.3 of the\n"
        "thesis (May 27, 2005 record), times m_p = 17.9 kg, about the mean\n"
        f"{list(mean)} N; 10 Hz, 3600 s, 20 s fade-in.\n"
        f"Generator: scripts/make_chapter6_data.py, seed {MAY27_SEED}.")
    return write_force_record(DATA / "chapter6_may27_synthetic.csv", rec, comment=comment)


def make_mar11() -> Path:
    """The complete model's leash force in the flight-1 wind (passive)."""
    from lar_sim_node.studies.passive import run_passive

    sc = load_scenario("flight_2004_03_11")
    out = run_passive(sc, duration=MAR11_DURATION_S, seed=MAR11_SEED)
    k = round(1.0 / (RATE_HZ * sc.simulation.dt))
    n = len(out.t) // k
    t = out.t[: n * k].reshape(n, k)[:, 0] - sc.simulation.dt
    w = out.leash_force_platform[: n * k].reshape(n, k, 3).mean(axis=1)
    comment = (
        "SYNTHETIC leash force on the platform [N], world frame (X north, Y west, Z up).\n"
        "Not a measurement: the complete nonlinear model (rigid-body BOB, 2-element leash,\n"
        "3x10-element 6-mm Plasma tethers) in the turbulent wind of scenario\n"
        "flight_2004_03_11 (Tables 4.1/4.2, flight 1: 4.94 m/s, intensity 0.14), tether\n"
        f"lengths fixed; 1 kHz block-averaged to 10 Hz, {MAR11_DURATION_S:.0f} s.\n"
        f"Generator: scripts/make_chapter6_data.py, seed {MAR11_SEED}.")
    return write_force_record(DATA / "chapter6_mar11_fullmodel.csv", ForceRecord(t, w),
                              comment=comment, decimals=2)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=["may27", "mar11"])
    args = ap.parse_args(argv)
    if args.only in (None, "may27"):
        print(make_may27())
    if args.only in (None, "mar11"):
        print(make_mar11())
    return 0


if __name__ == "__main__":
    sys.exit(main())
