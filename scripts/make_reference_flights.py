#!/usr/bin/env python3
"""Regenerate the SYNTHETIC reference flight records in the shipped ``data/flights/``.

The thesis' flight logs are not available. Each record here is what the field rig would
have logged (10 Hz GPS fixes, load cells, anemometer, winch encoders; schema of
:mod:`lar_sim_node.io.flight`) during a run of our *complete* model: the rigid-body
aerostat BOB, the leash and tethers, the turbulent wind of the flight's scenario, and the
controller as flown (none in 2004; the field PID in 2005). They exist to exercise
``lar replay`` (sections 4.2.1 and 5.2.3); they are not measurements.

Two details make the log what the rig's sensors see rather than model internals:

* the aerostat GPS antenna is taken at the leash attachment (the harness confluence
  point, ``confluence_x_m``/``confluence_z_m`` of the aerostat part), not at the hull's
  centre of mass: eq. 4.2 needs the attachment;
* the leash load cell reads the whole pull of the leash on the aerostat. The lumped model
  gives half of the top leash element's weight to the attachment node, so the reading is
  |T_e q + ½ m_e g ẑ| with T_e the top element's tension along the platform→attachment
  direction q (the element's share of drag is neglected).

Usage::

    .venv/bin/python scripts/make_reference_flights.py [--seed K] [--duration S]
        [--only NAME ...] [--out DIR]

Defaults: seed 2004, 300 s per flight after a 20 s warm-up (dropped), all six
scenarios ``flight_2004_*`` and ``flight_2005_*``. ``--replay-table [--reports DIR]``
replays the records instead and prints the agreement table of ``docs/recording.md``.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from lar_sim_node.config.loader import load_scenario
from lar_sim_node.config.search import shipped_data_dir
from lar_sim_node.io.flight import FlightRecord, flight_from_histories, write_flight_csv
from lar_sim_node.model import aerostat as aero_model
from lar_sim_node.model import layout
from lar_sim_node.model.scenario import Scenario
from lar_sim_node.sim.loop import run_in_process

ROOT = Path(__file__).resolve().parents[1]
OUT = shipped_data_dir() / "flights"  # src/lar_sim_node/resources/data/flights
FLIGHTS = ("flight_2004_03_11", "flight_2004_03_23", "flight_2004_04_21",
           "flight_2004_06_15", "flight_2005_05_06", "flight_2005_05_27")
DEFAULT_SEED = 2004
DEFAULT_DURATION_S = 300.0
WARMUP_S = 20.0
GENERATOR = "scripts/make_reference_flights.py"


def _attachment_offsets(sc: Scenario, euler: np.ndarray) -> np.ndarray:
    """World vectors cm → leash attachment [m] for rows of Euler angles (n, 3)."""
    P = aero_model.pack_params(sc.aerostat, sc.environment, sc.leash.drag_coefficient)
    r_a = P[layout.P_RA:layout.P_RA + 3]
    return np.array([aero_model.rotation_matrix(*row) @ r_a for row in euler])


def rig_record(sc: Scenario, histories: dict[str, np.ndarray], *,
               metadata: dict[str, str]) -> FlightRecord:
    """The run as the rig's sensors would log it (see the module docstring)."""
    rec = flight_from_histories(histories, metadata=metadata)
    t_plant = histories["t"]
    idx = np.clip(np.searchsorted(t_plant, rec.t + 1e-12, side="right") - 1, 0,
                  t_plant.size - 1)
    off = _attachment_offsets(sc, histories["aerostat_euler"][idx])
    aerostat = rec.aerostat_position + off  # GPS fix of the cm moved to the attachment
    q = aerostat - rec.platform_position
    q /= np.linalg.norm(q, axis=1)[:, None]
    half_weight = (0.5 * sc.leash.linear_density * sc.leash_length
                   / sc.discretization.leash_elements * sc.environment.g)
    pull = rec.leash_tension[:, None] * q + np.array([0.0, 0.0, half_weight])
    return dataclasses.replace(rec, aerostat_position=aerostat,
                               leash_tension=np.linalg.norm(pull, axis=1))


def _rounded(rec: FlightRecord) -> FlightRecord:
    """Round to sensor-like resolutions (keeps the CSVs small)."""
    r = np.round
    return dataclasses.replace(
        rec, t=r(rec.t, 3), platform_position=r(rec.platform_position, 4),
        aerostat_position=r(rec.aerostat_position, 4),
        tether_tension=r(rec.tether_tension, 2), leash_tension=r(rec.leash_tension, 2),
        wind_speed=r(rec.wind_speed, 3), wind_direction=np.deg2rad(
            r(np.rad2deg(rec.wind_direction), 2)), payout=r(rec.payout, 5),
        wind_up=r(rec.wind_up, 3))


def make_flight(name: str, *, seed: int, duration: float, out: Path) -> Path:
    """Run the complete model for ``name`` and write ``out/<name>_synthetic.csv``."""
    sc = load_scenario(name)
    ctrl = str(sc.controller.get("name", "none"))
    gains = ", ".join(f"{k}={v}" for k, v in sc.controller.items() if k != "name")
    t0 = time.perf_counter()
    run = run_in_process(sc, duration=duration + WARMUP_S, seed=seed)
    wall = time.perf_counter() - t0
    meta = {
        "synthetic": "true",
        "generator": GENERATOR,
        "seed": str(seed),
        "flight": name,
        "scenario": f"config/scenarios/{name}.yaml",
        "model": "complete (rigid-body aerostat BOB, turbulent wind), not measured data",
        "controller": ctrl,
        "controller_settings": gains,
        "warmup_dropped_s": f"{WARMUP_S:g}",
        "sensors": "10 Hz GPS fixes (aerostat antenna at the leash attachment), load "
                   "cells, anemometer, encoder payouts",
    }
    rec = rig_record(sc, run.histories, metadata=meta)
    keep = rec.t >= WARMUP_S - 1e-9
    rec = dataclasses.replace(
        rec, **{f.name: getattr(rec, f.name)[keep] for f in dataclasses.fields(rec)
                if f.name != "metadata"})
    path = out / f"{name}_synthetic.csv"
    write_flight_csv(_rounded(rec), path)
    print(f"{path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}: "
          f"{rec.n_samples} rows, controller {ctrl}, {duration + WARMUP_S:g} s simulated "
          f"in {wall:.0f} s", flush=True)
    return path


def replay_table(names: tuple[str, ...] | list[str], *, src: Path, seed: int = 0,
                 out: Path | None = None) -> str:
    """Replay every record (as flown with eq. 4.2 and with the sag-corrected direction,
    and the opposite scheme with the sag correction); return a markdown table of the
    % differences of σ (Table 4.3 layout) and the replay wall times."""
    from lar_sim_node.studies.replay import load_flight, replay_flight, write_report

    cases = (("as-flown", "chord"), ("as-flown", "sag"), ("opposite", "sag"))
    rows = ["| flight | controller | leash direction | σx meas → sim [mm] | σy [mm] | σz [mm] "
            "| Δσx % | Δσy % | Δσz % | ΔσT1 % | ΔσT2 % | ΔσT3 % | replay wall [s] |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name in names:
        rec = load_flight(src / f"{name}_synthetic.csv")
        for ctrl, direction in cases:
            res = replay_flight(rec, name, controller=ctrl, seed=seed,
                                leash_direction=direction, source=f"{name}_synthetic.csv")
            if out is not None:
                write_report(res, out / f"{name}_{ctrl}_{direction}")
            st = {s.name: s for s in res.stats}
            mm = [f"{1e3 * st[f'platform_{a}'].measured_std:.1f} → "
                  f"{1e3 * st[f'platform_{a}'].simulated_std:.1f}" for a in "xyz"]
            d = [f"{st[k].diff_pct:+.1f}" for k in ("platform_x", "platform_y", "platform_z",
                                                    "tether_1", "tether_2", "tether_3")]
            rows.append(f"| {name} | {res.controller} ({ctrl}) | {direction} | "
                        + " | ".join(mm + d) + f" | {res.wall_time:.0f} |")
            print(rows[-1], flush=True)
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, default=DEFAULT_SEED, help="run seed (all flights)")
    ap.add_argument("--duration", type=float, default=DEFAULT_DURATION_S,
                    help="logged seconds per flight (after the warm-up)")
    ap.add_argument("--only", nargs="+", choices=FLIGHTS, help="generate only these")
    ap.add_argument("--out", type=Path, default=OUT, help="output folder")
    ap.add_argument("--replay-table", action="store_true",
                    help="do not generate: replay the records in --out and print the "
                         "agreement table of docs/recording.md")
    ap.add_argument("--reports", type=Path, help="with --replay-table: write each report here")
    args = ap.parse_args(argv)
    if args.replay_table:
        replay_table(args.only or FLIGHTS, src=args.out, out=args.reports)
        return 0
    args.out.mkdir(parents=True, exist_ok=True)
    for name in args.only or FLIGHTS:
        make_flight(name, seed=args.seed, duration=args.duration, out=args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
