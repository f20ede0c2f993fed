"""``lar bode SCENARIO --winch I --out FILE.png``: frequency response winch I → platform.

Magnitude and phase of the platform position x, y, z per unit length change of tether I's
bottom element (the winch payout u_I, eq. 3.25), from the linear model about the static
equilibrium (section 3.8) — Figure 5.1 of the thesis (winch #1 at the zenith). Default the
tether-only model (leash force held at its steady value); ``--full`` the complete model
with the leash and the aerostat (186 states), which carries the vertical bounce mode.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from lar_msgs.errors import shown
from lar_sim_node.cli.args import (
    add_scenario_arguments,
    float_in,
    int_in,
)
from lar_sim_node.cli.common import emit, output_file
from lar_sim_node.errors import LarConfigError, LarError

if TYPE_CHECKING:
    import numpy as np

    from lar_sim_node.analysis.linearize import LinearModel

__all__ = ["frequency_response", "register", "run"]


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("bode", help="Bode plot winch I -> platform x, y, z (Figure 5.1)",
                       description="Frequency response of the platform position to a payout "
                                   "of winch I (1-based, the thesis' tether #I) from the "
                                   "linear model; writes a PNG like Figure 5.1.")
    add_scenario_arguments(p)
    p.add_argument("--winch", type=int_in(1, 6), required=True, metavar="I", help="winch 1..n")
    p.add_argument("--out", type=Path, required=True, metavar="FILE.png", help="figure file")
    p.add_argument("--full", action="store_true", help="complete model with the aerostat")
    p.add_argument("--fmin", type=float_in(0.0, 1000.0, unit="Hz"),
                   default=0.01, help="lowest frequency [Hz]")
    p.add_argument("--fmax", type=float_in(0.0, 1000.0, unit="Hz"),
                   default=3.0, help="highest frequency [Hz]")
    p.add_argument("--points", type=int_in(2, 100_000),
                   default=400, help="frequencies (log spaced)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def frequency_response(lm: LinearModel, winch: int, freqs_hz: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
    """``H(j2πf) = C (j2πf I − A)⁻¹ B[:, winch]`` via python-control.

    Parameters
    ----------
    lm : LinearModel
    winch : int
        0-based winch index.
    freqs_hz : numpy.ndarray
        Frequencies [Hz].

    Returns
    -------
    mag : numpy.ndarray, shape (3, k)
        |Δx/Δu|, |Δy/Δu|, |Δz/Δu| [m/m].
    phase_deg : numpy.ndarray, shape (3, k)
        Phase [deg], unwrapped along frequency.
    """
    import control
    import numpy as np

    sys = control.ss(lm.A, lm.B[:, [winch]], lm.C, np.zeros((3, 1)))
    resp = sys.frequency_response(2.0 * np.pi * np.asarray(freqs_hz, dtype=float))
    H = np.asarray(resp.complex).reshape(3, -1)
    return np.abs(H), np.degrees(np.unwrap(np.angle(H), axis=1))


def _plot(path: Path, f: np.ndarray, mag: np.ndarray, ph: np.ndarray, title: str) -> None:
    from lar_sim_node.studies.figures import bode_figure

    fig = bode_figure(f, mag, ph, title)
    try:
        fig.savefig(path, dpi=110)
    except OSError as exc:
        raise LarError(f"cannot write {path}: {exc}") from None


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from lar_sim_node.analysis.linearize import linearize
    from lar_sim_node.config.loader import scenario_from_args

    sc = scenario_from_args(args)
    n = sc.geometry.n_tethers
    if not 1 <= args.winch <= n:
        raise LarConfigError(f"--winch must be in 1..{n}, got {args.winch}")
    if not (0.0 < args.fmin < args.fmax) or args.points < 2:
        raise LarConfigError(f"need 0 < --fmin < --fmax and --points >= 2, got "
                             f"{args.fmin}, {args.fmax}, {args.points}")
    if args.out.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise LarConfigError(f"--out must end in .png, .svg or .pdf, got {shown(args.out.name)}")
    output_file(args.out)
    lm = linearize(sc, full=args.full)
    f = np.logspace(np.log10(args.fmin), np.log10(args.fmax), args.points)
    mag, ph = frequency_response(lm, args.winch - 1, f)
    model = "complete model" if args.full else "tether-only model"
    _plot(args.out, f, mag, ph, f"{sc.name}: winch {args.winch} payout -> platform position "
                                f"({model}, {lm.n_states} states)")
    peaks = {}
    for k, name in enumerate("xyz"):
        i = int(np.argmax(mag[k]))
        peaks[name] = {"freq_hz": float(f[i]), "magnitude_db": float(20 * np.log10(mag[k, i]))}
    emit({"scenario": sc.name, "model": "full" if args.full else "tether-only",
          "winch": args.winch, "n_states": lm.n_states, "static_gain_m_per_m":
          mag[:, 0].tolist(), "peaks": peaks, "out": str(args.out)}, args.json)
    return 0
