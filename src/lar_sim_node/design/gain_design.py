"""Composition of the chapter-6 design pipeline: linearize a scenario, design, cache.

``lar design`` and the automatic gains of ``lar simulate`` both come through here:

1. :func:`lar_sim_node.analysis.linearize.linearize` — the tether-only model of eq. 6.1 about the
   scenario's static equilibrium (168 states for 3×10 tethers);
2. :func:`lar_controller.design.pipeline.design_gains` — winch augmentation (6.3–6.8), ZOH at the
   control rate (6.15), LQR with output weighting (6.9), Kalman filter with the
   Gauss–Markov shaping filter (6.16–6.23), Friedland feedforward (6.33);
3. a :class:`~lar_controller.gains.GainSet` that records the scenario, its geometry hash,
   the rate and the weights.

Gains for ``lqg``, ``ff_lqg`` and ``ff_pid`` in a run (:func:`resolve_controller_params`):

* ``controller.gains: PATH`` — a gain set written by ``lar design``; a relative path is
  relative to the scenario file (like ``leash_force.series_file``);
* ``controller.gains: auto``, or no ``gains`` at all — designed on the fly with the
  defaults of :data:`AUTO_WEIGHTS` and cached in :func:`cache_dir` under a key of
  everything the design depends on (model, operating point, rate, weights, noise,
  pipeline version), so the second run starts at once.

Either way the scenario's geometry hash is passed to the controller, which then refuses
gains designed for another geometry, rate or operating point unless ``force: true``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
import os
import time
from collections.abc import Callable, Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lar_controller.design.gauss_markov import TABLE_6_3, GaussMarkov
from lar_controller.design.pipeline import DEFAULT_WEIGHTS, GainDesigner
from lar_controller.errors import ControllerError
from lar_controller.gains import DesignKind, GainSet, check_compatible
from lar_controller.registry import CONTROLLERS
from lar_sim_node import version
from lar_sim_node.analysis.linearize import LinearModel, geometry_hash, linearize
from lar_sim_node.errors import LarConfigError, LarError
from lar_sim_node.model.scenario import Scenario

__all__ = [
    "AUTO_WEIGHTS",
    "DESIGN_KINDS",
    "GAIN_CONTROLLERS",
    "NOISE_BUDGET",
    "DesignOptions",
    "auto_detune",
    "cache_dir",
    "cache_path",
    "cached_gains",
    "design_for_scenario",
    "design_model",
    "resolve_controller_params",
]

logger = logging.getLogger(__name__)

DESIGN_KINDS = tuple(k.value for k in DesignKind)
"""Designs ``lar design`` makes (``lqr``: the full-state gain only, for studies)."""

GAIN_CONTROLLERS = {c.name: c.design for c in CONTROLLERS.values() if c.design is not None}
"""Controllers that need a gain set, and the design each gets automatically (from their
:class:`~lar_controller.registry.ControllerInfo` records)."""

AUTO_WEIGHTS: dict[str, float] = dict(DEFAULT_WEIGHTS)
"""Output weight ``Q_y = q·I`` of the automatic designs (R = I): the thesis' values,
10⁶ for LQR/LQG (section 6.3.2), 10³ for FF+LQG (6.4.1), 10² for FF+PID (6.4.2)."""

PIPELINE_VERSION = 4
"""Bumped when the design pipeline changes what it produces (invalidates the cache)."""

_SIGMA_FLOOR = 1e-5  # [m] the noise-free design of eq. 6.13 uses R_k = 1e-10 I


@dataclass(frozen=True)
class DesignOptions:
    """Weights and models of a design (defaults: the thesis' choices).

    Attributes
    ----------
    q : float or None
        Output weight ``Q_y = q·I`` [1/m²]; ``None`` = :data:`AUTO_WEIGHTS` of the kind.
    q_xyz : tuple of 3 floats or None
        Per-axis output weight ``diag(q_x, q_y, q_z)`` (section 6.3.2's 10⁶, 10⁶, 10⁹);
        overrides ``q``.
    r : float
        Input weight ``R = r·I`` [s²/m²] (eq. 6.9; 1).
    accel_weight : float or None
        LQR weight on the winch accelerations [s⁴/m²] (not in the thesis); ``None`` =
        0 up to 10 Hz, 0.3 above (keeps faster designs within the 5 m/s² limit).
    payout_noise : float
        Fictitious process noise on the payout states of the Kalman model [m²/s]
        (``lar_controller.design.pipeline.design_gains``); 10⁻⁶ here.
    shaping : tuple of GaussMarkov or None
        Shaping filter of the disturbance (``None`` = Table 6.3).
    sigma_gps, sigma_u : float or None
        Measurement noise assumed by the Kalman design [m]. ``sigma_u`` ``None`` = the
        scenario's ``payout_sigma_m``. ``sigma_gps`` ``None`` = **automatic detuning**
        (:func:`auto_detune`): the smallest of ``2^(k/2)`` × the scenario's
        ``gps_sigma_m`` (k = 0 … 12, up to 64 ×) whose closed loop, driven by the true
        measurement noise, asks for commands within :data:`NOISE_BUDGET` of the drive
        limits. Both floored at 10⁻⁵ m (a noise-free scenario gets the R_k ≈ 10⁻¹⁰ I of
        eq. 6.13).

        **Not the thesis' choice** (eq. 6.16 uses the true 5 mm): with it, the 10 Hz
        LQG of our 177-state model passes the GPS noise to the winches at up to
        1.6 m/s, and the loop clipped at 0.23 m/s saturates and runs away
        (docs/chapter6.md). ``lar design --sigma-gps 0.005`` gives the thesis'.
    disturbance_feedback : bool
        ``lqg``: the LQR also acts on the Kalman filter's estimate of the shaping-filter
        states (``K = [K_x K_s]``, see ``lar_controller.design.pipeline.design_gains``); True
        here. ``lar design --no-disturbance-feedback`` gives the plant-only ``K``.
    """

    q: float | None = None
    q_xyz: tuple[float, float, float] | None = None
    r: float = 1.0
    accel_weight: float | None = None
    payout_noise: float = 1e-6
    shaping: tuple[GaussMarkov, ...] | None = None
    sigma_gps: float | None = None
    sigma_u: float | None = None
    disturbance_feedback: bool = True

    def resolved(self, sc: Scenario, rate_hz: float) -> DesignOptions:
        """The options with the rate- and scenario-dependent defaults filled in."""
        sg = self.sigma_gps  # None stays None: chosen by the design (auto detuning)
        su = sc.simulation.payout_sigma if self.sigma_u is None else self.sigma_u
        aw = (0.0 if rate_hz <= 10.0 else 0.3) if self.accel_weight is None \
            else self.accel_weight
        return dataclasses.replace(self, sigma_gps=None if sg is None else max(sg, _SIGMA_FLOOR),
                                   sigma_u=max(su, _SIGMA_FLOOR), accel_weight=aw)

    def output_weight(self, kind: str) -> np.ndarray:
        """``Q_y`` (3 × 3) for design ``kind``."""
        if self.q_xyz is not None:
            return np.diag(np.asarray(self.q_xyz, dtype=float))
        q = AUTO_WEIGHTS[kind] if self.q is None else float(self.q)
        return q * np.eye(3)

    def as_dict(self, kind: str) -> dict[str, object]:
        """JSON-safe description (weights resolved for ``kind``)."""
        shaping = [{k: (None if isinstance(v, float) and math.isnan(v) else v)
                    for k, v in vars(s).items()} for s in (self.shaping or TABLE_6_3)]
        return {"Q_y_diag": np.diag(self.output_weight(kind)).tolist(), "r": self.r,
                "accel_weight": self.accel_weight, "payout_noise": self.payout_noise,
                "shaping": shaping, "shaping_source": "table_6_3" if self.shaping is None
                else "fitted", "sigma_gps": self.sigma_gps, "sigma_u": self.sigma_u,
                "disturbance_feedback": self.disturbance_feedback}


def _rate_of(sc: Scenario, rate_hz: float | None) -> float:
    rate = float(sc.controller.get("rate_hz", 10.0)) if rate_hz is None else float(rate_hz)  # type: ignore[arg-type]
    if not (math.isfinite(rate) and rate > 0.0):
        raise LarConfigError(f"control rate must be > 0 Hz, got {rate!r}")
    return rate


def design_model(lm: LinearModel) -> dict[str, np.ndarray]:
    """The matrices in the units of :func:`lar_controller.design.pipeline.design_gains`.

    The linear model's ``G`` takes the leash force in N (1/m_lumped on the platform
    velocity rows); the design takes ``w = F/m_p`` [m/s²] (eq. 6.2), so ``G·m_p``.
    """
    return {"A": lm.A, "B": lm.B, "G": lm.G * lm.platform_mass, "C": lm.C}


NOISE_BUDGET = (0.22, 0.4)
"""Fractions of the drive's speed and acceleration limits that the predicted standard
deviations of the command and of its change over 0.1 s may reach (auto detuning; the
sources are the true measurement noise and the shaping-filter disturbance).

Calibrated on the linear study of the reference case (docs/chapter6.md): every design at
10–2000 Hz with σ(u̇_c) ≤ 0.051 m/s stayed off the limits over 600 s; designs above it
ran into the limits, and most of those ran away."""

_DETUNE_FACTORS = tuple(2.0 ** (k / 2.0) for k in range(13))  # 1 ... 64


def auto_detune(
    sc: Scenario, kind: str, rate: float, lm: LinearModel, opt: DesignOptions,
    progress: Callable[[float], None] | None = None,
) -> tuple[GainSet, dict[str, object]]:
    """Design ``kind`` with the smallest GPS-noise factor whose loop stays within budget.

    For a candidate ``σ_design = F·σ_GPS`` the command statistics under the scenario's
    true measurement noise (eq. 6.16) and the design's shaping-filter disturbance (Table
    6.3 by default) come from the closed-loop Lyapunov equation
    (:func:`lar_controller.design.closed_loop.lqg_command_std`); a factor passes when
    ``σ(u̇_c) ≤ NOISE_BUDGET[0]·max_speed`` [m/s] and the σ of the command's change over
    0.1 s ≤ ``NOISE_BUDGET[1]·max_accel`` [m/s²] on every winch. Bisection over
    :data:`_DETUNE_FACTORS` (four designs), assuming larger factors are quieter (they
    are: the filter trusts the GPS less). On a machine with several cores the search
    probes two factors at a time (splitting the bracket in three, the same boundary under
    that assumption) in threads; the LQR, the feedforward and the estimator model are
    computed once for all factors (:class:`~lar_controller.design.pipeline.GainDesigner`),
    so each probe costs one Kalman filter and one Lyapunov equation.

    ``progress`` (optional) is called with the share of the bracket of factors closed
    so far, 0 → 1, after each round of probes.

    Returns
    -------
    (GainSet, dict)
        The design and a report (factor, σ_design, predicted σ of command and of its
        change, the budget).

    Raises
    ------
    LarError
        Even 64 × the GPS noise leaves the loop over budget (or unstable).
    """
    from lar_controller.design.closed_loop import loop_plant, lqg_command_std

    true = max(sc.simulation.gps_sigma, _SIGMA_FLOOR)
    su = float(opt.sigma_u)  # type: ignore[arg-type]
    v_max, a_max = NOISE_BUDGET[0] * sc.winch.max_speed, NOISE_BUDGET[1] * sc.winch.max_accel
    m = design_model(lm)
    shaping = opt.shaping or TABLE_6_3
    designer = _designer(sc, kind, rate, lm, opt)  # LQR, feedforward, estimator model: once
    plant = loop_plant(m["A"], m["B"], m["G"], m["C"], rate_hz=rate, zeta=sc.winch.zeta,
                       omega_n=sc.winch.omega_n, shaping=shaping,
                       discrete=(designer.Ad, designer.Bd, designer.Gd))
    tried: dict[int, tuple[GainSet, dict[str, object]]] = {}

    def attempt(k: int) -> tuple[GainSet, dict[str, object]]:
        if k not in tried:
            f = _DETUNE_FACTORS[k]
            g = _finish(sc, kind, rate, designer, f * true, su)
            try:
                st = lqg_command_std(g, m["A"], m["B"], m["G"], m["C"], sigma_gps=true,
                                     sigma_u=su, shaping=shaping, plant=plant)
                sv, sa = st["command_mps"], st["change_mps2"]
                ok = bool(np.all(sv <= v_max) and np.all(sa <= a_max))
                rep = {"factor": f, "sigma_gps_design": f * true,
                       "command_std_mps": float(np.max(sv)),
                       "command_change_std_mps2": float(np.max(sa)), "ok": ok}
            except ControllerError as exc:  # unstable loop
                rep = {"factor": f, "sigma_gps_design": f * true, "ok": False,
                       "error": str(exc)}
            rep["budget"] = {"command_std_mps": v_max, "command_change_std_mps2": a_max}
            tried[k] = (g, rep)
        return tried[k]

    lo, hi = -1, len(_DETUNE_FACTORS)  # virtual: factor index lo fails, hi passes
    workers = _detune_workers()
    with ThreadPoolExecutor(workers) as pool:
        if workers > 1:  # the LQR beside the first filter (LAPACK releases the GIL)
            started = [pool.submit(designer.regulator), pool.submit(designer.estimator_model)]
        while hi - lo > 1:  # ~4 designs in 2 rounds of 2 (2 cores), 4 rounds of 1 (1 core)
            probes = _probes(lo, hi, workers)
            for k, (_, rep) in zip(probes, pool.map(attempt, probes), strict=True):
                if rep["ok"]:
                    hi = k
                    break
                lo = k
            if progress is not None:
                progress(1.0 - (hi - lo - 1) / len(_DETUNE_FACTORS))
        if workers > 1:
            for f in started:
                f.result()
    if hi == len(_DETUNE_FACTORS):
        rep = tried[hi - 1][1]
        raise LarError(
            f"design {kind} for {sc.name} at {rate:g} Hz: even {rep['factor']:g} x the GPS "
            f"noise in the Kalman filter leaves the predicted commands over budget "
            f"({rep.get('command_std_mps', float('nan')):.3f} m/s, "
            f"{rep.get('command_change_std_mps2', float('nan')):.2f} m/s^2 against "
            f"{v_max:.3f}, {a_max:.2f}); lower --q or raise --accel-weight")
    return tried[hi]


def _detune_workers() -> int:
    """Threads of the detuning search: ``LAR_DESIGN_THREADS`` (1 or 2) if set; else 2 when
    the process may use 2 cores or more and they are not already busy (1-minute load
    average below the core count: on an overloaded machine the two threads and their
    BLAS threads only contend), else 1. Either way the same gains (see
    :func:`auto_detune`)."""
    env = os.environ.get("LAR_DESIGN_THREADS", "").strip()
    if env in ("1", "2"):
        return int(env)
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not Linux
        cores = os.cpu_count() or 1
    try:
        busy = os.getloadavg()[0] >= cores
    except OSError:
        busy = False
    return 2 if cores >= 2 and not busy else 1


def _probes(lo: int, hi: int, n: int) -> list[int]:
    """Up to ``n`` factor indices strictly inside ``(lo, hi)``, splitting it evenly
    (``n = 1``: the midpoint of plain bisection)."""
    if n == 1:
        return [(lo + hi) // 2]
    span = hi - lo
    return sorted({min(hi - 1, max(lo + 1, lo + round(span * (i + 1) / (n + 1))))
                   for i in range(n)})


def _designer(sc: Scenario, kind: str, rate: float, lm: LinearModel,
              opt: DesignOptions) -> GainDesigner:
    """The noise-independent stage of :func:`design_gains` with resolved options."""
    try:
        return GainDesigner(
            kind, **design_model(lm), rate_hz=rate,
            platform_position=lm.platform_position, leash_force=lm.w0,
            platform_mass=lm.platform_mass, winch_positions=lm.winch_positions,
            scenario=sc.name, geometry_hash=lm.geometry_hash,
            Q_y=opt.output_weight(kind), R=opt.r * np.eye(lm.B.shape[1]),
            shaping=opt.shaping or TABLE_6_3, zeta=sc.winch.zeta, omega_n=sc.winch.omega_n,
            payout_noise=opt.payout_noise, accel_weight=float(opt.accel_weight),  # type: ignore[arg-type]
            disturbance_feedback=opt.disturbance_feedback)
    except ControllerError as exc:
        raise LarError(f"design {kind} for {sc.name} at {rate:g} Hz: {exc}") from None


def _finish(sc: Scenario, kind: str, rate: float, designer: GainDesigner,
            sigma_gps: float, sigma_u: float) -> GainSet:
    """The gain set of ``designer`` for the measurement noise ``σ_GPS``, ``σ_u`` [m]."""
    try:
        return designer.design(sigma_gps=sigma_gps, sigma_u=sigma_u)
    except ControllerError as exc:
        raise LarError(f"design {kind} for {sc.name} at {rate:g} Hz: {exc}") from None


def _design(sc: Scenario, kind: str, rate: float, lm: LinearModel,
            opt: DesignOptions) -> GainSet:
    """One design (the same as :func:`design_gains`) with resolved options (σ_GPS given)."""
    return _finish(sc, kind, rate, _designer(sc, kind, rate, lm, opt),
                   float(opt.sigma_gps), float(opt.sigma_u))  # type: ignore[arg-type]


def design_for_scenario(
    sc: Scenario,
    kind: str,
    *,
    rate_hz: float | None = None,
    options: DesignOptions | None = None,
    lm: LinearModel | None = None,
    progress: Callable[[float], None] | None = None,
) -> tuple[GainSet, LinearModel]:
    """Linearize ``sc`` (tether-only, eq. 6.1) and design ``kind`` at ``rate_hz``.

    Parameters
    ----------
    sc : Scenario
    kind : {"lqr", "lqg", "ff_lqg", "ff_pid"}
    rate_hz : float, optional, keyword-only
        Control rate [Hz]; default the scenario's ``controller.rate_hz``.
    options : DesignOptions, optional, keyword-only
    lm : LinearModel, optional, keyword-only
        Reuse a linearisation of ``sc`` (must be the tether-only model).
    progress : callable, optional, keyword-only
        Called with the share of the work done, 0 → 1 (the linearisation counts for
        0.4, the design and its detuning search for the rest), for a progress bar.

    Returns
    -------
    (GainSet, LinearModel)

    Raises
    ------
    LarConfigError
        Unknown kind or bad rate; a failed design (``DesignError``) as ``LarError``.
    """
    from threadpoolctl import threadpool_limits

    # one BLAS thread: on these 170–360-state dense problems (DAREs, Lyapunov equations,
    # Schur forms) OpenBLAS's threads cost more than they give — `lar bench design`
    # 3.4–3.8 s with its default threads against 2.3–2.4 s with one, on 2 cores; the
    # detuning search's own threads (two probes at a time) are the parallelism here
    with threadpool_limits(1, user_api="blas"):
        return _design_for_scenario(sc, kind, rate_hz=rate_hz, options=options, lm=lm,
                                    progress=progress)


def _design_for_scenario(
    sc: Scenario,
    kind: str,
    *,
    rate_hz: float | None,
    options: DesignOptions | None,
    lm: LinearModel | None,
    progress: Callable[[float], None] | None,
) -> tuple[GainSet, LinearModel]:
    """:func:`design_for_scenario` under its BLAS thread limit."""
    if kind not in DESIGN_KINDS:
        raise LarConfigError(f"design kind must be one of {', '.join(DESIGN_KINDS)}, "
                             f"got {kind!r}")
    kind = DesignKind(kind)
    rate = _rate_of(sc, rate_hz)
    opt = options or DesignOptions()
    if lm is None:
        lm = linearize(sc)
    if progress is not None:
        progress(0.4)
    if lm.mode != "platform":
        raise LarConfigError(f"design needs the tether-only model, got mode {lm.mode!r}")
    opt = opt.resolved(sc, rate)
    detune: dict[str, object] | None = None
    if opt.sigma_gps is not None or not kind.estimates:
        gains = _design(sc, kind, rate, lm, dataclasses.replace(
            opt, sigma_gps=opt.sigma_gps or max(sc.simulation.gps_sigma, _SIGMA_FLOOR)))
    else:
        gains, detune = auto_detune(
            sc, kind, rate, lm, opt,
            None if progress is None else (lambda f: progress(0.4 + 0.6 * f)))
    if progress is not None:
        progress(1.0)
    notes = json.loads(gains.notes or "{}")
    notes.update({"design": {**opt.as_dict(kind), "sigma_gps": gains.sigma_gps},
                  "pipeline_version": PIPELINE_VERSION, "source": sc.source_path,
                  "lar_sim_version": version()})
    if detune is not None:
        notes["auto_detune"] = detune
    return dataclasses.replace(gains, notes=json.dumps(notes)), lm


# --------------------------------------------------------------------------------------
# the cache of automatic designs
# --------------------------------------------------------------------------------------
def cache_dir() -> Path:
    """Directory of the automatic gain sets: ``$LAR_GAINS_CACHE``, else
    ``$XDG_CACHE_HOME/lar/gains`` (``~/.cache/lar/gains``)."""
    env = os.environ.get("LAR_GAINS_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "lar" / "gains"


def _design_key(sc: Scenario, kind: str, rate: float, opt: DesignOptions) -> str:
    """Hash of everything the design depends on (not the run: duration, seed, series)."""
    d = dataclasses.asdict(sc)
    for k in ("name", "description", "source_path", "controller"):
        d.pop(k, None)
    d["simulation"] = {k: d["simulation"][k] for k in ("gps_sigma", "payout_sigma")}
    d["leash_force"] = {k: v for k, v in d["leash_force"].items() if k != "series_file"}
    d["wind"] = {k: v for k, v in d["wind"].items() if k != "turbulence_intensity"}
    blob = json.dumps({"scenario": d, "kind": kind, "rate_hz": rate,
                       "options": opt.resolved(sc, rate).as_dict(kind),
                       "version": PIPELINE_VERSION},
                      sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:12]


def cache_path(sc: Scenario, kind: str, *, rate_hz: float | None = None,
               options: DesignOptions | None = None) -> Path:
    """``<cache_dir>/<scenario>-<kind>-<rate>hz-<key>.npz`` of a design (may not exist)."""
    rate = _rate_of(sc, rate_hz)
    key = _design_key(sc, kind, rate, options or DesignOptions())
    return cache_dir() / f"{sc.name}-{kind}-{rate:g}hz-{key}.npz"


def cached_gains(sc: Scenario, kind: str, *, rate_hz: float | None = None,
                 options: DesignOptions | None = None, quiet: bool = False) -> Path:
    """Path of the automatic gain set of ``kind`` for ``sc``, designing it if needed.

    The file is ``<cache_dir>/<scenario>-<kind>-<rate>hz-<key>.npz`` and is written
    atomically; while designing, two progress lines go to the ``logging`` logger of this
    module at INFO level (unless ``quiet``); the ``lar`` command shows them on stderr.
    """
    rate = _rate_of(sc, rate_hz)
    opt = options or DesignOptions()
    path = cache_path(sc, kind, rate_hz=rate, options=opt)
    if path.exists():
        return path
    if not quiet:
        logger.info("lar: designing %s gains for %s at %g Hz (cached in %s)", kind, sc.name,
                    rate, path.parent)
    t0 = time.perf_counter()
    gains, _ = design_for_scenario(sc, kind, rate_hz=rate, options=opt)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.stem}.{os.getpid()}.npz")
        gains.save(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        raise LarError(f"cannot write the gain cache {path}: {exc} (set LAR_GAINS_CACHE "
                       "to a writable directory)") from None
    if not quiet:
        logger.info("lar: %s gains designed in %.1f s", kind, time.perf_counter() - t0)
    return path


def _resolve_path(sc: Scenario, value: str) -> Path:
    p = Path(value).expanduser()
    if not p.is_absolute() and sc.source_path:
        p = Path(sc.source_path).resolve().parent / p
    return p


def resolve_controller_params(sc: Scenario, name: str,
                              params: Mapping[str, object]) -> dict[str, object]:
    """Fill in the gains of a model-based controller and check they fit the scenario.

    For ``lqg``, ``ff_lqg`` and ``ff_pid``: ``gains`` missing, ``""`` or ``"auto"`` →
    the cached automatic design (:func:`cached_gains`); a relative path → relative to
    the scenario file; ``geometry_hash`` defaults to the scenario's; ``ff_pid`` on a
    scenario whose controller is ``pid`` takes that PID's gains (section 6.4.2 adds the
    feedforward to the field PID). The gain set is
    then checked against the scenario's rate, geometry, winches and set point
    (:func:`lar_controller.gains.check_compatible`) unless ``force`` is true. Other
    controllers' parameters are returned unchanged.

    Raises
    ------
    LarConfigError
        Missing gain file, a gain set that does not fit (naming both sides), or gains of
        the wrong kind.
    """
    out = dict(params)
    if name not in GAIN_CONTROLLERS:
        return out
    base = CONTROLLERS[name].extends
    if base is not None and sc.controller.get("name") == base:
        # section 6.4.2: FF+PID adds the feedforward to the field PID, with its gains
        for spec in getattr(CONTROLLERS[base].load(), "schema", ()):
            if spec.name in sc.controller and spec.name not in out:
                out[spec.name] = sc.controller[spec.name]
    rate = _rate_of(sc, None)
    value = out.get("gains")
    if value is None or (isinstance(value, str) and value.strip() in ("", "auto")):
        out["gains"] = str(cached_gains(sc, GAIN_CONTROLLERS[name], rate_hz=rate))
    elif isinstance(value, str | Path):
        p = _resolve_path(sc, str(value))
        if not p.exists():
            raise LarConfigError(f"controller.gains: {p} does not exist (write it with "
                                 f"'lar design {sc.name} --controller "
                                 f"{GAIN_CONTROLLERS[name]} --out {value}', or use "
                                 "gains: auto)")
        out["gains"] = str(p)
    if not out.get("geometry_hash"):
        out["geometry_hash"] = geometry_hash(sc)
    gains = out["gains"] if isinstance(out["gains"], GainSet) else _load(str(out["gains"]))
    try:
        check_compatible(gains, str(out["geometry_hash"]), rate, bool(out.get("force", False)),
                         winch_positions=sc.geometry.winch_positions(),
                         setpoint=sc.geometry.platform_target())
    except ControllerError as exc:
        raise LarConfigError(str(exc)) from None
    return out


def _load(path: str) -> GainSet:
    try:
        return GainSet.load(path)
    except ControllerError as exc:
        raise LarConfigError(str(exc)) from None
