#!/usr/bin/env python3
"""Plot the vertical platform motion of the chapter-6 controllers (cf. Figures 6.15, 6.16).

Linear study of docs/chapter6.md (tether-only model, eq. 6.3 winches, 10 Hz, GPS 5 mm and
payout 1 mm noise, drive limits on, the synthetic May 27 record): z(t) over 60 s and the
PSD of z for none, the field PID, the plant-only LQG (the thesis' ``lqgreg`` structure),
our default LQG with disturbance feedback, and FF+LQG.

Usage: ``.venv/bin/python scripts/chapter6_figure.py [--duration 300] [--out PNG]``
(about a minute).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import scipy.signal

from lar_sim_node.analysis.linearize import linearize
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.config.search import shipped_config_dir, shipped_data_dir
from lar_sim_node.design.gain_design import DesignOptions, design_for_scenario
from lar_sim_node.studies.chapter6 import read_force_record, simulate_linear

ROOT = Path(__file__).resolve().parents[1]
REF = shipped_config_dir() / "scenarios" / "chapter6_may27.yaml"
MAY27 = shipped_data_dir() / "chapter6_may27_synthetic.csv"
PID = {"kp": 0.4, "ki": 0.05, "kd": 0.05}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=300.0, help="simulated time [s]")
    ap.add_argument("--skip", type=float, default=30.0, help="start-up left out [s]")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "img" / "chapter6_z.png")
    args = ap.parse_args(argv)
    sc = load_scenario(REF)
    lm = linearize(sc)
    rec = read_force_record(MAY27)
    plain = DesignOptions(disturbance_feedback=False)
    g_plain = design_for_scenario(sc, "lqg", lm=lm, options=plain)[0]
    cases = [("none", "none", None, None),
             ("PID 0.4/0.05/0.05", "pid", None, PID),
             ("LQG, plant-only K", "lqg", g_plain, None),
             ("LQG (disturbance feedback)", "lqg", design_for_scenario(sc, "lqg", lm=lm)[0], None),
             ("FF+LQG", "ff_lqg", design_for_scenario(sc, "ff_lqg", lm=lm)[0], None)]
    fig, (ax_t, ax_f) = plt.subplots(2, 1, figsize=(9, 8))
    for label, kind, gains, params in cases:
        run = simulate_linear(lm, kind, rec, duration=args.duration, gains=gains, params=params)
        keep = run.t >= args.skip
        z = 1e3 * (run.y[keep, 2] - run.y[keep, 2].mean())
        t = run.t[keep]
        sig = float(z.std())
        win = t < args.skip + 60.0
        ax_t.plot(t[win], z[win], lw=0.8, label=f"{label}: σ_z = {sig:.1f} mm")
        fs = 1.0 / float(run.t[1] - run.t[0])
        f, pz = scipy.signal.welch(z, fs=fs, nperseg=min(len(z), int(60 * fs)))
        ax_f.loglog(f[1:], pz[1:], lw=0.8, label=label)
        print(f"{label}: sigma_z {sig:.2f} mm", file=sys.stderr)
    ax_t.set_xlabel("t [s]")
    ax_t.set_ylabel("platform z [mm]")
    ax_t.set_title("chapter6_may27, linear study, 10 Hz, measurement noise on")
    ax_t.legend(fontsize=8, loc="upper right")
    ax_f.set_xlabel("f [Hz]")
    ax_f.set_ylabel("PSD of z [mm²/Hz]")
    ax_f.set_xlim(1e-2, 5.0)
    ax_f.set_ylim(1e-3, 1e5)
    ax_f.grid(True, which="both", alpha=0.3)
    ax_f.legend(fontsize=8)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
