"""Replay a flight record through the tether-only model (sections 4.2.1 and 5.2.3).

The aerostat is replaced by the measured leash force of eq. 4.2, w(t) = T_L (r_a − r_p) /
‖r_a − r_p‖, applied at the top leash node (Figure 4.4; ``aerostat.model: prescribed``,
``leash_force.mode: top``). The structure starts from its static equilibrium under the
record's first leash force and runs the in-process multi-rate loop
(:func:`lar_sim_node.sim.loop.run_in_process`) under the controller that flew, or the
opposite scheme (no control ↔ the scenario's PID, as the thesis compares in Tables 5.2
and 5.3). The predicted platform motion and tether tensions are then compared with the
measured ones by their standard deviations (Table 4.3); :mod:`~lar_sim_node.studies.replay.report`
writes the table and :mod:`~lar_sim_node.studies.replay.plots` draws the time histories and
power spectral densities (Figures 4.5, 5.6–5.9).

Choices made here (the thesis leaves them open):

* The tethers see the record's *mean* anemometer wind (speed and circular-mean
  direction at the platform height, the scenario's power-law profile, no turbulence):
  the turbulence reaches the platform through w(t), which is what section 4.2.1 tests.
* The simulated platform position is compared as the rig would have measured it: the
  truth at the record's sample times plus the scenario's GPS noise
  (``simulation.gps_sigma_m``, an independent seeded stream), unless ``sensor_noise`` is
  off. The noise-free standard deviations are reported beside it (``simulated_truth``).
* Percentage differences are (simulated − measured) / measured · 100.
* ``leash_direction="sag"`` (:func:`applied_leash_force`) corrects eq. 4.2's chord
  direction for the leash's weight and mean-wind drag. On the SYNTHETIC reference flights
  (``data/flights/*_synthetic.csv``, made by our complete model) the chord makes the
  replay of the soft configurations (March 23, 2004; May 27, 2005) 20–25 % too mobile and
  the correction brings every one within 4 % (``docs/recording.md``). That is
  self-consistency — our tether-only model against our complete model, whose leash is
  the same lumped leash the correction describes — not evidence that ``sag`` is better
  on the real rig's records, which are not available.
* ``platform_horizontal`` is σ_h = √((σx² + σy²)/2) (docs/definitions.md).

Everything is seeded: the same record, scenario, controller and seed give identical
numbers.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path

import numpy as np

from lar_sim_node.errors import LarConfigError, LarError
from lar_sim_node.io.flight import FlightDataError, FlightRecord, bag_to_flight, read_flight_csv
from lar_sim_node.model.scenario import Scenario
from lar_sim_node.sim.summary import horizontal_sigma

__all__ = [
    "ControllerChoice",
    "LeashDirection",
    "ReplayResult",
    "Statistic",
    "applied_leash_force",
    "load_flight",
    "replay_flight",
    "replay_overrides",
    "resolve_controller",
]

#: Seed-sequence key of the replay's simulated GPS noise (independent of the run streams).
_NOISE_KEY = 0x4C415252


class ControllerChoice(StrEnum):
    """Special values of ``--controller``."""

    AS_FLOWN = "as-flown"
    OPPOSITE = "opposite"


@dataclass(frozen=True)
class Statistic:
    """One compared quantity.

    Attributes
    ----------
    name : str  e.g. ``platform_x`` or ``tether_1``.
    unit : str  ``m`` or ``N``.
    measured_std, simulated_std : float  Standard deviations in the window [unit].
    simulated_truth_std : float  Without sensor noise (positions), else = simulated_std.
    measured_mean, simulated_mean : float  Means in the window [unit].
    """

    name: str
    unit: str
    measured_std: float
    simulated_std: float
    simulated_truth_std: float
    measured_mean: float
    simulated_mean: float

    @property
    def diff_pct(self) -> float:
        """(σ_sim − σ_meas) / σ_meas · 100 [%] (Table 4.3); NaN if σ_meas = 0."""
        if self.measured_std == 0.0:
            return math.nan
        return 100.0 * (self.simulated_std - self.measured_std) / self.measured_std

    def as_dict(self) -> dict[str, float | str]:
        return {"name": self.name, "unit": self.unit, "measured_std": self.measured_std,
                "simulated_std": self.simulated_std,
                "simulated_truth_std": self.simulated_truth_std,
                "diff_pct": self.diff_pct, "measured_mean": self.measured_mean,
                "simulated_mean": self.simulated_mean}


@dataclass(frozen=True)
class ReplayResult:
    """What :func:`replay_flight` produced.

    Attributes
    ----------
    source : str  The replayed file.
    scenario : str  Scenario name.
    controller : str  Controller simulated.
    controller_flown : str  Controller the record says flew (or the scenario's).
    seed : int
    t : numpy.ndarray, shape (k,)  Record times relative to its first sample [s].
    window : tuple[float, float]  Statistics window in ``t`` [s].
    measured_position, simulated_position, simulated_truth : numpy.ndarray, shape (k, 3)
        Platform positions [m] (the simulated one with GPS noise unless it was off).
    measured_tension, simulated_tension : numpy.ndarray, shape (k, n)  Tether tensions
        at the platform [N].
    stats : tuple[Statistic, ...]
    detrend_z : bool  Whether a linear trend was removed from z before σ_z (creep).
    sensor_noise : bool
    leash_force_initial : numpy.ndarray, shape (3,)  w(t_0), the static equilibrium's
        top force [N].
    overrides : tuple[str, ...]  ``--set`` strings that made the tether-only scenario.
    wall_time : float  Wall-clock time of the simulation [s] (not part of the numbers).
    """

    source: str
    scenario: str
    controller: str
    controller_flown: str
    seed: int
    t: np.ndarray
    window: tuple[float, float]
    measured_position: np.ndarray
    simulated_position: np.ndarray
    simulated_truth: np.ndarray
    measured_tension: np.ndarray
    simulated_tension: np.ndarray
    stats: tuple[Statistic, ...]
    detrend_z: bool
    sensor_noise: bool
    leash_force_initial: np.ndarray
    overrides: tuple[str, ...] = ()
    wall_time: float = 0.0
    leash_direction: str = "chord"
    metadata: Mapping[str, str] = field(default_factory=dict)

    def stat(self, name: str) -> Statistic:
        """The :class:`Statistic` called ``name``."""
        for s in self.stats:
            if s.name == name:
                return s
        raise KeyError(name)

    def numbers(self) -> dict[str, object]:
        """The deterministic part of the report (what ``report.json`` holds but timing)."""
        return {
            "source": self.source, "scenario": self.scenario, "controller": self.controller,
            "controller_flown": self.controller_flown, "seed": self.seed,
            "duration_s": float(self.t[-1] - self.t[0]) if self.t.size else 0.0,
            "samples": int(self.t.size), "window_s": list(self.window),
            "detrend_z": self.detrend_z, "sensor_noise": self.sensor_noise,
            "leash_direction": self.leash_direction,
            "leash_force_initial_N": [float(v) for v in self.leash_force_initial],
            "overrides": list(self.overrides),
            "stats": [s.as_dict() for s in self.stats],
            "metadata": dict(self.metadata),
        }


# -- input ----------------------------------------------------------------------------
def load_flight(path: str | Path) -> FlightRecord:
    """Read a flight CSV (file) or a bag (folder, or its ``.mcap`` / ``.db3`` file).

    Raises
    ------
    FlightDataError
        A missing file, a CSV that breaks the schema, a bag without the flight topics.
    LarError
        A damaged bag (``BagCorruptError`` from :mod:`lar_sim_node.io.bag`).
    """
    p = Path(path)
    if not p.exists():
        raise FlightDataError(f"flight record {p} does not exist")
    if p.is_file() and p.suffix in (".mcap", ".db3"):
        p = p.parent
    if p.is_dir():
        rec = bag_to_flight(p)
    else:
        rec = read_flight_csv(p)
    if rec.n_samples < 16:
        raise FlightDataError(f"flight record {path}: {rec.n_samples} samples; replay needs "
                              "at least 16 (file cut off?)")
    return rec


def resolve_controller(choice: str, scenario: Scenario,
                       record: FlightRecord) -> tuple[str, str]:
    """(controller to simulate, controller that flew).

    The flown one is the record's ``controller`` metadata if present, else the
    scenario's. ``as-flown`` simulates it; ``opposite`` simulates ``none`` if it was a
    controller and the scenario's controller (``pid`` if the scenario has none) if it was
    ``none`` (section 5.2.3); any other value is a controller name.
    """
    sc_name = str(scenario.controller.get("name", "none"))
    flown = str(record.metadata.get("controller", sc_name)).strip() or sc_name
    if choice == ControllerChoice.AS_FLOWN.value:
        return flown, flown
    if choice == ControllerChoice.OPPOSITE.value:
        if flown != "none":
            return "none", flown
        return (sc_name if sc_name != "none" else "pid"), flown
    return choice, flown


def _mean_wind(record: FlightRecord) -> tuple[float, float]:
    """Mean horizontal wind speed [m/s] and its direction θ_w [deg] (vector mean)."""
    v = record.wind_velocity()[:, :2].mean(axis=0)
    speed = float(np.mean(record.wind_speed))  # a Python float (repr in --set)
    direction = math.degrees(math.atan2(v[1], v[0])) % 360.0 if np.hypot(*v) > 0 else 0.0
    return speed, direction


class LeashDirection(StrEnum):
    """How the direction of the measured leash tension is estimated."""

    CHORD = "chord"  # eq. 4.2: along the platform → aerostat GPS baseline
    SAG = "sag"  # the tangent at the top: eq. 4.2 plus half the leash weight and drag


def _leash_drag(c: np.ndarray, mid: np.ndarray, scenario: Scenario) -> np.ndarray:
    """Drag [N] (k, 3) of the whole leash, at rest along ``c``, in the mean wind at
    ``mid`` (eqs. 3.1–3.2 with the kernel's loading functions)."""
    from lar_sim_node.kernels.tethers import loading
    from lar_sim_node.plant import build_scenario_wind

    wind = build_scenario_wind(scenario, duration=1.0, steady=True)
    U = np.asarray(wind.mean_velocity(mid, t=0.0), dtype=float).reshape(-1, 3)
    ln = scenario.leash
    out = np.zeros_like(c)
    for k in range(c.shape[0]):
        v = -U[k]  # velocity of the leash relative to the air
        v2 = float(v @ v)
        if v2 <= 1e-24:
            continue
        q = c[k]
        vq = float(v @ q)
        n = v - vq * q
        vn = float(np.linalg.norm(n))
        fp, fq = loading(abs(vq) / math.sqrt(v2), vn / math.sqrt(v2))
        K = 0.5 * scenario.environment.rho_air * ln.drag_coefficient * ln.diameter \
            * scenario.leash_length * v2
        out[k] = (-K * fp / vn * n if vn > 1e-12 else 0.0) - K * fq * math.copysign(1.0, vq) * q
    return out


def applied_leash_force(record: FlightRecord, scenario: Scenario,
                        direction: LeashDirection | str = LeashDirection.CHORD) -> np.ndarray:
    r"""The force w(t) applied at the top leash node, shape (k, 3) [N].

    ``chord``: eq. 4.2, T_L along the chord ĉ = (r_a − r_p)/‖r_a − r_p‖. ``sag``: the
    leash's weight W = μ g L and its drag D in the mean wind bend it, so its tangent at
    the aerostat is not the chord. For a line under a uniform load the moment balance
    makes the difference of the end forces parallel to the chord, so the pull at the
    top is w = s ĉ + (W ẑ − D)/2, with s chosen so that ‖w‖ = T_L (the load cell).
    ``scenario`` gives the leash (μ, L, d, C_d) and the mean wind (profile eq. 3.26).
    """
    try:
        direction = LeashDirection(direction)
    except ValueError:
        raise LarConfigError(f"replay: leash direction must be chord or sag, got "
                             f"{direction!r}") from None
    w = record.leash_force()
    if direction is LeashDirection.CHORD:
        return w
    T = record.leash_tension
    c = w / np.maximum(T, 1e-12)[:, None]
    weight = scenario.leash.linear_density * scenario.leash_length * scenario.environment.g
    mid = 0.5 * (record.platform_position + record.aerostat_position)
    g = 0.5 * (np.array([0.0, 0.0, weight]) - _leash_drag(c, mid, scenario))
    cg = np.einsum("ij,ij->i", c, g)
    s = -cg + np.sqrt(np.maximum(cg**2 - np.einsum("ij,ij->i", g, g) + T**2, 0.0))
    return s[:, None] * c + g


def replay_overrides(record: FlightRecord, series_file: Path, *, duration: float,
                     seed: int, w0: np.ndarray | None = None) -> list[str]:
    """``--set`` strings that turn a full-model scenario into the replay's tether-only one.

    ``series_file`` must already hold w(t) (columns t, wx, wy, wz, t from 0); ``w0`` is
    its first row (default: eq. 4.2 at the first sample), the static equilibrium's force.
    """
    w0 = [float(v) for v in (record.leash_force()[0] if w0 is None else w0)]
    speed, direction = _mean_wind(record)
    return [
        "aerostat.model=prescribed",
        "leash_force.mode=top",
        f"leash_force.steady_N=[{w0[0]!r},{w0[1]!r},{w0[2]!r}]",
        f"leash_force.series_file={series_file.resolve()}",
        f"wind.speed_mps={speed!r}",
        f"wind.direction_deg={direction!r}",
        "wind.turbulence_intensity=0.0",
        "wind.trend=[]",
        f"simulation.duration_s={duration!r}",
        f"simulation.seed={int(seed)}",
    ]


# -- statistics -----------------------------------------------------------------------
def _detrend(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    a, b = np.polyfit(t, y, 1)
    return y - (a * t + b)


def _std(t: np.ndarray, y: np.ndarray, detrend: bool) -> float:
    return float(np.std(_detrend(t, y) if detrend else y))


def _hold(t_rows: np.ndarray, t_query: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Latest row at or before each query time (first row before the start)."""
    idx = np.clip(np.searchsorted(t_rows, t_query + 1e-9, side="right") - 1, 0, len(t_rows) - 1)
    return values[idx]


def _statistics(t: np.ndarray, sel: np.ndarray, meas_p: np.ndarray, sim_p: np.ndarray,
                truth_p: np.ndarray, meas_T: np.ndarray, sim_T: np.ndarray,
                detrend_z: bool) -> tuple[Statistic, ...]:
    tw = t[sel]
    out: list[Statistic] = []
    for j, ax in enumerate("xyz"):
        dz = detrend_z and ax == "z"
        out.append(Statistic(
            f"platform_{ax}", "m", _std(tw, meas_p[sel, j], dz), _std(tw, sim_p[sel, j], dz),
            _std(tw, truth_p[sel, j], dz), float(np.mean(meas_p[sel, j])),
            float(np.mean(sim_p[sel, j]))))
    hm = horizontal_sigma(out[0].measured_std, out[1].measured_std)
    hs = horizontal_sigma(out[0].simulated_std, out[1].simulated_std)
    ht = horizontal_sigma(out[0].simulated_truth_std, out[1].simulated_truth_std)
    out.insert(3, Statistic("platform_horizontal", "m", hm, hs, ht, math.nan, math.nan))
    for i in range(meas_T.shape[1]):
        sm = _std(tw, sim_T[sel, i], False)
        out.append(Statistic(f"tether_{i + 1}", "N", _std(tw, meas_T[sel, i], False), sm, sm,
                             float(np.mean(meas_T[sel, i])), float(np.mean(sim_T[sel, i]))))
    return tuple(out)


# -- the replay -----------------------------------------------------------------------
def replay_flight(record: FlightRecord, scenario: str | Path, *,
                  controller: str = ControllerChoice.AS_FLOWN.value, seed: int = 0,
                  skip: float = 0.0, detrend_z: bool = False, sensor_noise: bool = True,
                  overrides: Sequence[str] = (), workdir: str | Path | None = None,
                  source: str = "",
                  leash_direction: LeashDirection | str = LeashDirection.CHORD,
                  progress: Callable[[float, float], None] | None = None) -> ReplayResult:
    """Drive the tether-only plant with the record's leash force and compare.

    Parameters
    ----------
    record : FlightRecord
        The flight (:func:`load_flight`).
    scenario : str or Path
        The flight's scenario (name or file); its aerostat is replaced by w(t).
    controller : str
        ``as-flown``, ``opposite`` or a controller name (:func:`resolve_controller`).
    seed : int
        Seed of the run (GPS, encoder and the replay's GPS-noise streams).
    skip : float
        Seconds at the start left out of the statistics [s].
    detrend_z : bool
        Remove a linear trend from z (measured and simulated) before σ_z, as the thesis
        did for the tether creep (section 4.2.1).
    sensor_noise : bool
        Compare the simulated positions with GPS noise added (default) or the truth.
    overrides : sequence of str
        Extra ``--set`` strings for the scenario (applied after the replay's own).
    workdir : str or Path, optional
        Folder for the leash-force series file (default: a temporary folder).
    source : str
        Name of the replayed file, for the report.
    leash_direction : LeashDirection or str
        ``chord`` (eq. 4.2, default) or ``sag`` (:func:`applied_leash_force`).
    progress : callable, optional
        ``progress(t, T)`` after each control period of the run (simulated seconds).

    Returns
    -------
    ReplayResult

    Notes
    -----
    Eq. 4.2 and Figure 4.4 (section 4.2.1): w(t) at the top leash node; the static
    equilibrium (section 3.7) under w(t_0) is the initial state, so the series starts
    without a step. Section 5.2.3: the matching and the opposite control scheme.
    """
    import tempfile

    from lar_sim_node.config.loader import load_scenario
    from lar_sim_node.sim.loop import run_in_process

    if str(leash_direction) not in {d.value for d in LeashDirection}:
        raise LarConfigError(f"replay: leash direction must be chord or sag, got "
                             f"{leash_direction!r}")
    t = record.t - record.t[0]
    duration = float(t[-1])
    if not duration > 0.0:
        raise FlightDataError("flight record: a single sample instant; nothing to replay")
    if not 0.0 <= skip < duration:
        raise LarConfigError(f"replay: skip must be in [0, {duration:g}) s, got {skip!r}")
    base = load_scenario(scenario, list(overrides))
    name, flown = resolve_controller(controller, base, record)
    rate = float(base.controller.get("rate_hz", 10.0))  # type: ignore[arg-type]
    run_T = math.ceil(duration * rate - 1e-9) / rate + 1.0 / rate
    with tempfile.TemporaryDirectory(prefix="lar_replay_") as tmp:
        wdir = Path(workdir) if workdir is not None else Path(tmp)
        wdir.mkdir(parents=True, exist_ok=True)
        series = wdir / "leash_force.npz"
        w = record.leash_force()
        np.savez(series, t=t, w=w)
        ovr = replay_overrides(record, series, duration=run_T, seed=seed) + list(overrides)
        sc = load_scenario(scenario, ovr)
        if LeashDirection(leash_direction) is not LeashDirection.CHORD:
            w = applied_leash_force(record, sc, leash_direction)  # mean wind of the replay
            np.savez(series, t=t, w=w)
            ovr = replay_overrides(record, series, duration=run_T, seed=seed,
                                   w0=w[0]) + list(overrides)
            sc = load_scenario(scenario, ovr)
        wall0 = time.perf_counter()
        run = run_in_process(sc, duration=run_T, seed=seed, controller=name, progress=progress)
        wall = time.perf_counter() - wall0
    h = run.histories
    truth = _hold(h["t"], t, h["platform_position"])
    sim_T = _hold(h["t"], t, h["tether_tension_top"])
    if not (np.all(np.isfinite(truth)) and np.all(np.isfinite(sim_T))):
        raise LarError("replay: the simulation produced non-finite values")
    sim_p = truth.copy()
    if sensor_noise and sc.simulation.gps_sigma > 0.0:
        rng = np.random.default_rng([int(seed), _NOISE_KEY])
        sim_p += rng.normal(0.0, 1.0, truth.shape) * sc.simulation.gps_sigma
    sel = t >= skip
    stats = _statistics(t, sel, record.platform_position, sim_p, truth,
                        record.tether_tension, sim_T, detrend_z)
    return ReplayResult(
        source=source, scenario=base.name, controller=name, controller_flown=flown,
        seed=int(seed), t=t, window=(float(t[sel][0]), float(t[-1])),
        measured_position=record.platform_position.copy(), simulated_position=sim_p,
        simulated_truth=truth, measured_tension=record.tether_tension.copy(),
        simulated_tension=sim_T, stats=stats, detrend_z=detrend_z,
        sensor_noise=sensor_noise, leash_force_initial=w[0].copy(),
        leash_direction=LeashDirection(leash_direction).value,
        overrides=tuple(o for o in ovr if not o.startswith("leash_force.series_file=")),
        wall_time=wall, metadata=dict(record.metadata))
