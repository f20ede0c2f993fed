"""``lar wind``: generate a scenario's wind, plot its PSD, fit a measured record.

- ``lar wind generate SCENARIO --duration S [--seed K] [--out FILE] [--set k=v ...]``
  builds the scenario's wind exactly as ``lar simulate`` does (same seed, same random
  stream, :func:`lar_sim_node.plant.build_scenario_wind`) and writes it sampled on a
  vertical line through the platform target to a ``.npz`` file:

  ========================  ==============  ==============================================
  key                       shape           content
  ========================  ==============  ==============================================
  ``t``                     (T,)            time [s]
  ``points``                (P, 3)          query points, world frame [m]
  ``heights``               (P,)            their heights [m]
  ``wind``                  (T, P, 3)       wind velocity, world frame (X north, Y west,
                                            Z up) [m/s]
  ``components``            (T, P, 3)       the same in the mean-wind frame: along-wind
                                            u, lateral v (90° left), vertical w [m/s]
  ``mean_speed``            (P,)            mean speed U(h) of eq. 3.26 (no trend) [m/s]
  ``sigma_target``          (P, 3)          target σ_u, σ_v, σ_w (eq. 3.27) [m/s]
  ``length_scale``          (P, 3)          L_u, L_v, L_w (eq. 3.28) [m]
  ``reference_index``       ()              index of the point at the reference height
  ``metadata``              ()              JSON string: scenario, seed, parameters
  ========================  ==============  ==============================================

- ``lar wind psd FILE [--out PNG] [--height H]``: Welch PSD of the along-wind and
  lateral (and vertical) gusts at one height of a generated file against the von
  Kármán target (eq. 3.29), log-log with the −5/3 line, like Figure 4.6; prints the
  fitted inertial-range slope.
- ``lar wind fit RECORD.csv [--height H] [--degree N] [--json]``: the statistics of a
  measured record (section 4.2.2, :mod:`lar_wind.fit`) and the scenario ``wind:``
  keys that recreate it.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from lar_msgs.errors import UserError, shown
from lar_sim_node.cli.args import (
    MAX_DURATION_S,
    add_scenario_arguments,
    float_in,
    int_in,
    run_seed,
    seconds_in,
)
from lar_sim_node.errors import LarConfigError, LarError

if TYPE_CHECKING:
    import numpy as np

__all__ = ["register"]

DEFAULT_HEIGHTS = (25.0, 50.0, 100.0, 150.0, 200.0, 250.0, 300.0, 350.0)


class WindCommandError(LarError, UserError, ValueError):
    """A ``lar wind`` input (file, option) is unusable: a user error (exit 2)."""


def _wind_errors(fn: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
    """Turn lar_wind's ValueErrors into one-line configuration errors."""

    def run(args: argparse.Namespace) -> int:
        from lar_wind.errors import WindError  # lar_wind imports numba: only when run

        try:
            return int(fn(args))
        except WindError as exc:
            raise LarConfigError(str(exc)) from exc

    return run


#: Most samples of ``lar wind generate`` (--duration / --dt, times the heights; 3
#: components of 8 bytes each: 240 MB)
MAX_SAMPLES = 10_000_000
#: Most heights, and the highest one [m], of ``lar wind generate --heights``
MAX_HEIGHTS, MAX_HEIGHT_M = 100, 10000.0


def _heights(text: str | None, h_ref: float) -> np.ndarray:
    import numpy as np

    if text is None:
        base = list(DEFAULT_HEIGHTS)
    else:
        try:
            base = [float(v) for v in text.split(",") if v.strip()]
        except ValueError as exc:
            raise LarConfigError(
                f"--heights: expected comma-separated metres, got {shown(text)}") from exc
        if not base or any(not math.isfinite(h) or h < 0.0 for h in base):
            raise LarConfigError(f"--heights: heights must be finite and >= 0 m, got {shown(text)}")
        if max(base) > MAX_HEIGHT_M or len(base) > MAX_HEIGHTS:
            raise LarConfigError(f"--heights: at most {MAX_HEIGHTS} heights of at most "
                                 f"{MAX_HEIGHT_M:g} m, got {len(base)} up to {max(base):g} m")
    if text is None:  # drop a default height that nearly duplicates the reference height
        base = [h for h in base if abs(h - h_ref) > 2.0]
    return np.array(sorted(set([*base, h_ref])))


def _generate(args: argparse.Namespace) -> int:
    import numpy as np

    from lar_sim_node.cli.common import output_file
    from lar_sim_node.config.loader import scenario_from_args
    from lar_sim_node.io.jsonable import version_array, with_version
    from lar_sim_node.plant import build_scenario_wind
    from lar_wind.statistics import scale_lengths

    sc = scenario_from_args(args)
    seed = sc.simulation.seed if args.seed is None else args.seed
    w = sc.wind
    heights = _heights(args.heights, w.reference_height)
    samples = (args.duration / args.dt + 1.0) * heights.size
    if args.dt > args.duration or samples > MAX_SAMPLES:
        raise LarConfigError(f"--dt {args.dt:g} s must be <= --duration {args.duration:g} s "
                             f"and give at most {MAX_SAMPLES} samples over the "
                             f"{heights.size} heights, got {samples:.3g}")
    out = output_file(args.out if args.out else f"wind_{sc.name}_seed{seed}.npz")
    field = build_scenario_wind(sc, duration=args.duration, seed=seed)
    xy = sc.geometry.platform_target()[:2]
    pts = np.column_stack([np.full(heights.size, xy[0]), np.full(heights.size, xy[1]), heights])
    t = np.arange(0.0, args.duration + 0.5 * args.dt, args.dt)
    wind = field.series(t, pts)
    c, s = math.cos(w.direction), math.sin(w.direction)
    comps = np.stack([wind[..., 0] * c + wind[..., 1] * s, -wind[..., 0] * s + wind[..., 1] * c,
                      wind[..., 2]], axis=-1)
    U = np.linalg.norm(field.mean_velocity(pts), axis=1)
    if not w.steady:
        sig = w.sigmas(heights, U)
    else:
        sig = np.zeros((heights.size, 3))
    L = np.column_stack(scale_lengths(heights, w.boundary_layer_height))
    meta = {
        "scenario": sc.name, "source": sc.source_path, "seed": int(seed),
        "duration_s": float(args.duration), "dt_s": float(args.dt),
        "speed_mps": w.speed, "reference_height_m": w.reference_height,
        "direction_deg": math.degrees(w.direction), "gamma": w.gamma,
        "boundary_layer_height_m": w.boundary_layer_height,
        "turbulence_intensity": w.turbulence_intensity, "vertical_ratio": w.vertical_ratio,
        "lateral_ratio": w.lateral_ratio,
        "trend": [list(k) for k in w.trend], "overrides": list(args.overrides),
        "field": {k: v for k, v in field.metadata.items()
                  if k not in ("sigma_target", "scale_lengths", "level_heights",
                               "variance_captured")},
    }
    np.savez_compressed(out, t=t, points=pts, heights=heights, wind=wind, components=comps,
                        mean_speed=U, sigma_target=sig, length_scale=L,
                        reference_index=np.int64(np.argmin(np.abs(heights - w.reference_height))),
                        metadata=np.array(json.dumps(with_version(meta), default=float)),
                        **version_array())
    print(f"wrote {out}: {t.size} samples x {heights.size} heights "
          f"({', '.join(f'{h:g}' for h in heights)} m), seed {seed}")
    return 0


def _load_npz(path: str) -> dict[str, np.ndarray]:
    import numpy as np

    try:
        with np.load(path) as z:
            data = {k: z[k] for k in z.files}
    except (OSError, ValueError) as exc:
        raise WindCommandError(f"{path}: not a readable wind .npz file ({exc})") from exc
    missing = {"t", "heights", "components", "mean_speed", "sigma_target",
               "length_scale"} - set(data)
    if missing:
        raise WindCommandError(f"{path}: missing arrays {', '.join(sorted(missing))}; "
                               "make it with 'lar wind generate'")
    return data


def _psd(args: argparse.Namespace) -> int:
    import numpy as np
    from scipy import signal

    from lar_sim_node.cli.common import output_file
    from lar_sim_node.studies.figures import gust_psd_figure, inertial_slope
    from lar_wind.spectra import psd

    d = _load_npz(args.file)
    out = output_file(args.out if args.out else Path(args.file).with_suffix(".png"))
    heights = d["heights"]
    if args.height is None:
        k = int(d["reference_index"]) if "reference_index" in d else heights.size // 2
    else:
        k = int(np.argmin(np.abs(heights - args.height)))
    t, X = d["t"], d["components"][:, k, :]
    if t.size < 256:
        raise WindCommandError(f"{args.file}: {t.size} samples is too short for a PSD (>= 256)")
    fs = 1.0 / float(t[1] - t[0])
    sig, L, U = d["sigma_target"][k], d["length_scale"][k], float(d["mean_speed"][k])
    if not np.any(sig > 0.0):
        raise WindCommandError(f"{args.file}: steady wind (no turbulence) has no gust PSD")
    nper = min(4096, 2 ** int(math.log2(t.size // 4)))
    meta = json.loads(str(d["metadata"])) if "metadata" in d else {}
    f, S = signal.welch(X, fs=fs, nperseg=nper, axis=0, detrend="linear")
    # inertial range: well above the spectral knee U/(2π a L), and below 0.1/dt of the
    # gust records, where the lookup's linear interpolation in time (power response
    # sinc²(f dt)) still passes > 97 % of the power
    dt_rec = float(meta.get("field", {}).get("dt", 0.05))
    f_hi = min(0.4 * fs, 0.1 / dt_rec)
    band = (f >= 10.0 * U / (2.0 * math.pi * 1.339 * float(L.min()))) & (f <= f_hi)
    targets = np.array([psd(f[1:], float(sig[c]), float(L[c]), U, "uvw"[c]) for c in range(3)])
    slopes = [inertial_slope(f, S[:, c], band) for c in range(3)]
    fig = gust_psd_figure(f, S, X, targets, sig, band,
                          f"Gust PSD at {heights[k]:g} m — {meta.get('scenario', '')} "
                          f"(seed {meta.get('seed', '?')}, {t[-1] - t[0]:g} s)")
    fig.savefig(out, dpi=110)
    print(f"wrote {out}: height {heights[k]:g} m, inertial-range slopes "
          f"u {slopes[0]:.3f}, v {slopes[1]:.3f}, w {slopes[2]:.3f} (von Kármán -1.667)")
    return 0


def _fit(args: argparse.Namespace) -> int:
    import numpy as np

    from lar_sim_node.cli.common import emit
    from lar_wind.fit import fit_record, read_record

    rec = read_record(args.record)
    fit = fit_record(rec, reference_height=args.height, trend_degree=args.degree,
                     trend_knots=args.knots)
    heights = np.array([50.0, 100.0, args.height, 250.0, 340.0])
    prof = fit.profile(heights)
    result: dict[str, object] = dict(fit.summary())
    result["intensity_by_height"] = {f"{h:g} m": {"sigma_u/U": p[0], "sigma_v/U": p[1],
                                                  "sigma_w/U": p[2]}
                                     for h, p in zip(heights, prof, strict=True)}
    result["scenario_wind"] = {
        "speed_mps": fit.speed, "reference_height_m": fit.reference_height,
        "direction_deg": math.degrees(fit.direction),
        "turbulence_intensity": fit.turbulence_intensity,
        "trend": [list(k) for k in fit.trend],
    }
    emit(result, args.json)
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``lar wind generate | psd | fit``."""
    p = subparsers.add_parser("wind", help="generate, inspect and fit winds (section 3.6, 4.2.2)",
                              description="Wind model tools: generate a scenario's seeded "
                                          "turbulent wind, plot its PSD, fit a measured record.")
    sub = p.add_subparsers(dest="wind_command", metavar="ACTION", required=True)
    g = sub.add_parser("generate", help="sample a scenario's wind to a .npz file",
                       description="Build the scenario's wind as 'lar simulate' does and write "
                                   "it on a vertical line through the platform to .npz.")
    add_scenario_arguments(g)
    g.add_argument("--duration", type=seconds_in(MAX_DURATION_S), required=True, help="length [s]")
    g.add_argument("--seed", type=run_seed, default=None, help="run seed (default: the scenario's)")
    g.add_argument("--out", default=None, help="output .npz (default wind_<scenario>_seed<K>.npz)")
    g.add_argument("--dt", type=seconds_in(3600.0), default=0.1,
                   help="output sample interval [s] (0.1)")
    g.add_argument("--heights", default=None,
                   help="comma-separated heights [m] (default 25,50,...,350 and the "
                        "reference height)")
    g.set_defaults(func=_wind_errors(_generate))
    q = sub.add_parser("psd", help="PNG of the simulated gust PSD vs the von Kármán target",
                       description="Welch PSD of a 'lar wind generate' file at one height, "
                                   "against eq. 3.29 and the -5/3 slope (like Figure 4.6).")
    q.add_argument("file", metavar="FILE", help=".npz written by 'lar wind generate'")
    q.add_argument("--out", default=None, help="output PNG (default FILE with .png)")
    q.add_argument("--height", type=float_in(0.0, 10000.0, low_open=False, unit="m"), default=None,
                   help="height [m] to analyse (default: the reference height)")
    q.set_defaults(func=_wind_errors(_psd))
    f = sub.add_parser("fit", help="fit a measured wind record (section 4.2.2)",
                       description="Mean trend, mean direction and turbulence intensity of a "
                                   "CSV record (time_s, speed_mps, direction_deg or "
                                   "direction_from_deg), and the scenario wind keys.")
    f.add_argument("record", metavar="RECORD.csv")
    f.add_argument("--height", type=float_in(0.0, 10000.0, unit="m"), default=175.0,
                   help="measurement height [m] (175, the platform)")
    f.add_argument("--degree", type=int_in(0, 10), default=2, help="trend polynomial degree (2)")
    f.add_argument("--knots", type=int_in(1, 1000), default=11,
                   help="trend knots for the scenario (11)")
    f.add_argument("--json", action="store_true", help="print JSON")
    f.set_defaults(func=_wind_errors(_fit))
