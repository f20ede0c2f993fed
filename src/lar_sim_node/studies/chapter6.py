"""Chapter 6 study helpers: leash-disturbance records and the linear closed-loop study.

The thesis evaluates its controllers on the linear tether-only model (section 6.2,
"Linear Simulation"): the aerostat is replaced by the measured leash force ``w(t)`` on the
platform (eq. 6.1), the winches by the second-order drive of eq. 6.3, and the discrete
controller acts through a zero-order hold (Figure 6.12). This module reproduces that
setting with *our* controller classes (:mod:`lar_controller`), so that the numbers of
Tables 6.1, 6.2, 6.4 and 6.5 can be regenerated in seconds:

* :class:`ForceRecord`, :func:`read_force_record`, :func:`write_force_record`,
  :func:`gauss_markov_record` — leash-force records ``t, w`` [s, N] (CSV ``t_s, wx_N,
  wy_N, wz_N`` or ``.npz``), and a synthetic one with given Gauss–Markov statistics
  (Table 6.3; the May 27, 2005 record of Figure 6.5 is not available);
* :func:`simulate_linear` — the sampled-data loop: continuous plant ``[A, B, G, C]``
  with the eq. 6.3 winches, discretised exactly (ZOH) at the simulation step, the
  controller called at its rate with noisy measurements (σ_GPS = 5 mm, σ_u = 1 mm,
  section 6.3.5); controllers ``none``, ``pid``, ``lqg``, ``ff_lqg``, ``ff_pid`` (the
  registry's classes) and the full-state ``lqr``/``ff_lqr`` of sections 6.3.2/6.4.1;
* :func:`closed_loop_spectral_radius` — the eigenvalue check of section 6.3.1 on the
  discrete closed loop (:mod:`lar_controller.design.closed_loop`).

Units: positions and payouts in m, forces in N; the disturbance ``w`` of the design
functions is the force deviation divided by the platform mass m_p (eq. 6.2).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg

from lar_controller.design.augment import augment_winch
from lar_controller.design.closed_loop import lqg_closed_loop, pid_closed_loop
from lar_controller.design.discretize import noise_covariance_zoh
from lar_controller.design.gauss_markov import fit_disturbance
from lar_controller.errors import ControllerError
from lar_controller.interface import ControllerContext, Measurement
from lar_controller.laws.full_state import FullStateLqr
from lar_controller.registry import make_controller
from lar_sim_node.errors import LarConfigError, LarError
from lar_sim_node.model.forcing import read_force_series

if TYPE_CHECKING:
    from lar_controller.design.gauss_markov import GaussMarkov
    from lar_controller.gains import GainSet
    from lar_sim_node.analysis.linearize import LinearModel

__all__ = [
    "ForceRecord",
    "LinearRun",
    "closed_loop_spectral_radius",
    "gauss_markov_record",
    "read_force_record",
    "shaping_from_record",
    "simulate_linear",
    "write_force_record",
]

FULL_STATE = ("lqr", "ff_lqr")
"""Controllers of the linear study that feed back the true state (no estimator, v = 0)."""


# --------------------------------------------------------------------------------------
# leash-force records
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ForceRecord:
    """A leash-force record at the platform.

    Attributes
    ----------
    t : numpy.ndarray, shape (n,)
        Sample times [s], strictly increasing.
    w : numpy.ndarray, shape (n, 3)
        Leash force on the platform in the world frame [N] (absolute, with its mean).
    """

    t: np.ndarray
    w: np.ndarray

    @property
    def dt(self) -> float:
        """Median sample interval [s]."""
        return float(np.median(np.diff(self.t))) if len(self.t) > 1 else math.nan

    @property
    def duration(self) -> float:
        """Record length [s]."""
        return float(self.t[-1] - self.t[0]) if len(self.t) > 1 else 0.0

    def at(self, t: np.ndarray) -> np.ndarray:
        """Linear interpolation of ``w`` at times ``t`` [s] (held beyond the ends)."""
        tt = np.asarray(t, dtype=float)
        return np.column_stack([np.interp(tt, self.t, self.w[:, k]) for k in range(3)])

    def resampled(self, rate_hz: float) -> ForceRecord:
        """The record on a uniform grid at ``rate_hz``, block-averaged if it is faster.

        Used by ``lar fit-gm`` so that a 1 kHz simulation record is fitted like a 10 Hz
        flight record.
        """
        if not rate_hz > 0.0:
            raise LarConfigError(f"resample rate must be > 0 Hz, got {rate_hz!r}")
        step = 1.0 / rate_hz
        if self.dt < step:
            k = max(1, round(step / self.dt))
            n = len(self.t) // k
            t = self.t[: n * k].reshape(n, k).mean(axis=1)
            w = self.w[: n * k].reshape(n, k, 3).mean(axis=1)
            return ForceRecord(t, w)
        grid = np.arange(self.t[0], self.t[-1] + 0.5 * step, step)
        return ForceRecord(grid, self.at(grid))


def read_force_record(path: str | Path) -> ForceRecord:
    """Read a leash-force record.

    Accepted: the series formats of :func:`lar_sim_node.model.forcing.read_force_series`
    (CSV with header ``t_s,wx_N,wy_N,wz_N``, ``#`` comment lines allowed; ``.npz`` with
    ``t`` and ``w``), or an ``.npz`` with ``t`` and ``leash_force_platform`` (a ``lar
    simulate --out`` file). Errors never echo the file's content.

    Raises
    ------
    LarConfigError
        Missing or unreadable file, wrong columns, non-finite or non-increasing times.
    """
    p = Path(path)
    if not p.exists():
        raise LarConfigError(f"{p}: file not found")
    if p.suffix.lower() == ".npz" and p.is_file() and _has_simulate_force(p):
        with np.load(p, allow_pickle=False) as z:
            t, w = np.asarray(z["t"], float), np.asarray(z["leash_force_platform"], float)
        if t.ndim != 1 or w.shape != (len(t), 3):
            raise LarConfigError(f"{p}: expected t of shape (n,) and leash_force_platform of "
                                 f"shape (n, 3), got {t.shape} and {w.shape}")
    else:  # the series format, checked as the scenario loader checks a series_file
        t, w = read_force_series(p)
    if len(t) < 2:
        raise LarConfigError(f"{p}: a record needs at least 2 samples, got {len(t)}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(w))):
        raise LarConfigError(f"{p}: non-finite values in the record")
    if np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0)) + 1
        raise LarConfigError(f"{p}: time must increase strictly (sample {k}: t = {t[k]} "
                             f"after {t[k - 1]})")
    return ForceRecord(np.ascontiguousarray(t), np.ascontiguousarray(w))


def shaping_from_record(path: str | Path, platform_mass: float,
                        orders: Sequence[int] = (1, 2, 1)) -> tuple[GaussMarkov, ...]:
    """Gauss–Markov models fitted to a leash-force record (``lar fit-gm``, Table 6.3)."""
    rec = read_force_record(path).resampled(10.0)
    w = (rec.w - rec.w.mean(axis=0)) / platform_mass
    try:
        return fit_disturbance(w, rec.dt, orders=orders)
    except ControllerError as exc:
        raise LarConfigError(f"{path}: {exc}") from None


def _has_simulate_force(p: Path) -> bool:
    """True for an ``.npz`` with ``t`` and ``leash_force_platform`` and no ``w`` (a
    ``lar simulate --out`` file); False for anything else, readable or not."""
    try:
        with np.load(p, allow_pickle=False) as z:
            return {"t", "leash_force_platform"} <= set(z.files) and "w" not in z.files
    except Exception:  # not an archive: read_force_series says what is wrong
        return False


def write_force_record(path: str | Path, rec: ForceRecord, *, comment: str = "",
                       decimals: int = 3) -> Path:
    """Write ``rec`` as CSV or ``.npz`` (``t``, ``w``), by the suffix of ``path``.

    The CSV starts with the header ``t_s,wx_N,wy_N,wz_N`` followed by ``comment`` as
    ``#`` lines, so that the plant's series loader (:mod:`lar_sim_node.model.forcing`, one
    header row) reads it too.
    """
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    if p.suffix == ".npz":
        np.savez_compressed(p, t=rec.t, w=rec.w, comment=np.array(comment))
        return p
    head = "".join(f"# {line}\n" for line in comment.splitlines())
    body = np.column_stack([rec.t, rec.w])
    with p.open("w") as fh:
        fh.write("t_s,wx_N,wy_N,wz_N\n" + head)
        np.savetxt(fh, body, delimiter=",", fmt=["%.2f"] + [f"%.{decimals}f"] * 3)
    return p


def gauss_markov_record(
    models: Sequence[GaussMarkov],
    *,
    duration: float,
    rate_hz: float,
    mass: float,
    mean_N: Sequence[float],
    rng: np.random.Generator,
    fade_in_s: float = 0.0,
) -> ForceRecord:
    """A synthetic leash-force record whose components are Gauss–Markov processes.

    Each component ``w_i/m_p`` [m/s²] is an exact discretisation (Van Loan) of the
    first- or second-order process of eqs. 6.17–6.20 with the statistics of ``models``
    (Table 6.3), started in its stationary distribution; the record is that times
    ``mass`` with its sample mean removed, plus ``mean_N``. ``fade_in_s`` ramps the
    fluctuation in with a half-cosine so that a simulation started from the static
    equilibrium under ``mean_N`` has no initial jump.

    Parameters
    ----------
    models : sequence of GaussMarkov, length 3
        (w_x, w_y, w_z) processes [(m/s²)²].
    duration : float, keyword-only
        Record length [s].
    rate_hz : float, keyword-only
        Sample rate [Hz].
    mass : float, keyword-only
        Platform mass m_p [kg] (eq. 6.2: the record is in N).
    mean_N : sequence of 3 floats, keyword-only
        Mean leash force [N].
    rng : numpy.random.Generator, keyword-only
    fade_in_s : float, keyword-only
        Length of the fade-in [s].

    Returns
    -------
    ForceRecord
    """
    if len(models) != 3:
        raise LarConfigError(f"gauss_markov_record: need 3 models (x, y, z), got {len(models)}")
    if not (duration > 0.0 and rate_hz > 0.0 and mass > 0.0):
        raise LarConfigError("gauss_markov_record: duration, rate_hz and mass must be > 0, "
                             f"got {duration!r}, {rate_hz!r}, {mass!r}")
    n = round(duration * rate_hz) + 1
    dt = 1.0 / rate_hz
    t = np.arange(n) * dt
    w = np.zeros((n, 3))
    for j, gm in enumerate(models):
        F, H, Cs = gm.state_space()
        W = H @ H.T * gm.Q
        Ad = scipy.linalg.expm(F * dt)
        Qd = noise_covariance_zoh(F, W, rate_hz)
        P = scipy.linalg.solve_continuous_lyapunov(F, -W)
        Ld = np.linalg.cholesky(Qd + 1e-300 * np.eye(len(F)))
        s = np.linalg.cholesky(P) @ rng.standard_normal(len(F))
        e = rng.standard_normal((n, len(F))) @ Ld.T
        out = np.empty(n)
        for k in range(n):
            out[k] = (Cs @ s)[0]
            s = Ad @ s + e[k]
        w[:, j] = out
    w = (w - w.mean(axis=0)) * mass
    if fade_in_s > 0.0:
        ramp = np.clip(t / fade_in_s, 0.0, 1.0)
        w *= (0.5 - 0.5 * np.cos(np.pi * ramp))[:, None]
    return ForceRecord(t, w + np.asarray(mean_N, dtype=float).reshape(1, 3))


# --------------------------------------------------------------------------------------
# the linear closed loop
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LinearRun:
    """Result of :func:`simulate_linear` (deviations from the operating point).

    Attributes
    ----------
    controller : str
    rate_hz : float
    t : (n,) [s]  Simulation samples.
    y : (n, 3) [m]  Platform position deviation (x, y, z).
    payout : (n, m) [m]  Payout deviation u of each winch.
    payout_rate : (n, m) [m/s]  Payout speed u̇.
    payout_accel : (n, m) [m/s²]  Payout acceleration ü.
    commands : (k, m) [m/s]  Controller commands u̇_c at the control instants.
    """

    controller: str
    rate_hz: float
    t: np.ndarray
    y: np.ndarray
    payout: np.ndarray
    payout_rate: np.ndarray
    payout_accel: np.ndarray
    commands: np.ndarray

    def stats(self, *, skip_s: float = 0.0) -> dict[str, object]:
        """σ and max |·| of x, y, z [mm] (Tables 6.1–6.6) after ``skip_s``, the largest
        winch speed [m/s] and acceleration [m/s²] of the eq. 6.3 drive, and the largest
        command [m/s] (the drive overshoots a command step by up to 21 %, ζ = 0.44)."""
        keep = self.t >= self.t[0] + skip_s
        if not np.any(keep):
            msg = (f"stats: skip_s = {skip_s:g} s leaves no sample of the "
                   f"{self.t[-1] - self.t[0]:g} s run")
            raise LarConfigError(msg)
        y = self.y[keep]
        cmd = self.commands[math.ceil(skip_s * self.rate_hz - 1e-9):]
        return {"sigma_mm": (1e3 * y.std(axis=0)).tolist(),
                "max_mm": (1e3 * np.abs(y - y.mean(axis=0)).max(axis=0)).tolist(),
                "max_speed_mps": float(np.abs(self.payout_rate[keep]).max()),
                "max_accel_mps2": float(np.abs(self.payout_accel[keep]).max()),
                "max_payout_m": float(np.abs(self.payout[keep]).max()),
                "max_command_mps": float(np.abs(cmd).max()) if cmd.size else 0.0}


def _context(lm: LinearModel, rate_hz: float, max_speed: float,
             max_accel: float) -> ControllerContext:
    return ControllerContext(winch_positions=np.asarray(lm.winch_positions, float),
                             setpoint=np.asarray(lm.platform_position, float),
                             rate_hz=float(rate_hz), max_speed=max_speed, max_accel=max_accel)


def simulate_linear(
    lm: LinearModel,
    controller: str,
    record: ForceRecord,
    *,
    rate_hz: float = 10.0,
    duration: float | None = None,
    params: Mapping[str, object] | None = None,
    gains: GainSet | None = None,
    seed: int = 0,
    gps_sigma: float = 0.005,
    payout_sigma: float = 0.001,
    step_s: float | None = None,
    zeta: float = 0.44,
    omega_n: float = 200.0,
    max_speed: float = 0.23,
    max_accel: float = 5.0,
    limits: bool = True,
) -> LinearRun:
    """Simulate the sampled-data loop of Figure 6.12 on the linear tether-only model.

    The plant is eq. 6.8 (``lm`` augmented with the eq. 6.3 winches), driven by the
    record's deviation from the linearisation force ``lm.w0``, discretised exactly with a
    zero-order hold at ``step_s`` (both the command and ``w`` held over a step). At each
    control instant ``t_k = k / rate_hz`` the controller receives the platform position
    ``r_eq + y + v_GPS`` and the payouts ``u + v_u`` (zero-mean Gaussian noise of
    ``gps_sigma``, ``payout_sigma``; eq. 6.16), the payout rates and the leash force
    (exact), and its command is held until ``t_{k+1}``. The drive limits act only through
    the controllers' own limiter (:func:`lar_controller.limits.limit_command`).

    Parameters
    ----------
    lm : LinearModel
        Tether-only model (:func:`lar_sim_node.analysis.linearize.linearize`).
    controller : str
        ``none``, ``pid``, ``lqg``, ``ff_lqg``, ``ff_pid`` (the registry's classes), or
        ``lqr``/``ff_lqr``: the gain set's ``K`` (and ``K_ff``) on the true state, no
        noise (sections 6.3.2, 6.4.1).
    record : ForceRecord
        Leash force on the platform [N].
    rate_hz : float, keyword-only
        Control rate [Hz].
    duration : float, optional, keyword-only
        Simulated time [s]; default the record's length.
    params : mapping, optional, keyword-only
        Controller parameters (e.g. ``{"kp": 0.4}``); ``gains`` is added from ``gains``.
    gains : GainSet, optional, keyword-only
        Gains of the model-based controllers.
    seed : int, keyword-only
        Seed of the measurement noise.
    gps_sigma, payout_sigma : float, keyword-only
        Measurement noise [m] (0 for noise-free runs).
    step_s : float, optional, keyword-only
        Simulation step [s]; default ``min(0.01, 1/rate_hz)``.
    zeta, omega_n : float, keyword-only
        Winch model of eq. 6.3 [-], [rad/s].
    max_speed, max_accel : float, keyword-only
        Drive limits given to the controllers [m/s], [m/s²].
    limits : bool, keyword-only
        ``False`` gives the controllers infinite limits: the purely linear loop of the
        thesis' Simulink study, whose winch speeds show whether a design *needs* more
        than the drives can do (section 6.4.1).

    Returns
    -------
    LinearRun
    """
    T = record.duration if duration is None else float(duration)
    h = min(0.01, 1.0 / rate_hz) if step_s is None else float(step_s)
    sub = round(1.0 / (rate_hz * h))
    if sub < 1 or abs(sub * h * rate_hz - 1.0) > 1e-9:
        raise LarConfigError(f"simulate_linear: the step {h} s must divide the control "
                             f"period 1/{rate_hz} s")
    model = augment_winch(lm.A, lm.B, lm.G, lm.C, zeta=zeta, omega_n=omega_n)
    n, m = model.B.shape
    BG = np.hstack([model.B, model.G])
    E = scipy.linalg.expm(np.block([[model.A, BG], [np.zeros((BG.shape[1], n + BG.shape[1]))]])
                          * h)
    Ad, Bd, Gd = E[:n, :n], E[:n, n:n + m], E[:n, n + m:]
    base = n - 3 * m
    i_acc, i_rate, i_pay = base + 3 * np.arange(m), base + 1 + 3 * np.arange(m), \
        base + 2 + 3 * np.arange(m)
    n_steps = round(T / h)
    t = np.arange(n_steps) * h
    w_dev = record.at(t) - np.asarray(lm.w0, float)[None, :]
    rng = np.random.default_rng(seed)
    ctx = _context(lm, rate_hz, max_speed if limits else math.inf,
                   max_accel if limits else math.inf)
    law = _make_law(controller, ctx, params, gains, lm, model)
    x = np.zeros(n)
    y = np.empty((n_steps, 3))
    pay = np.empty((n_steps, m))
    rate = np.empty((n_steps, m))
    acc = np.empty((n_steps, m))
    cmds = []
    u = np.zeros(m)
    Ct = model.C
    r_eq = np.asarray(lm.platform_position, float)
    for k in range(n_steps):
        if k % sub == 0 and k > 0:
            yk = Ct @ x
            meas = Measurement(
                t=float(t[k]), platform_position=r_eq + yk + gps_sigma * rng.standard_normal(3),
                aerostat_position=np.full(3, np.nan),
                payout=x[i_pay] + payout_sigma * rng.standard_normal(m),
                payout_rate=x[i_rate].copy(), tether_tension=np.zeros(m),
                leash_tension=float(np.linalg.norm(lm.w0 + w_dev[k])),
                leash_force=np.asarray(lm.w0, float) + w_dev[k])
            u = law(meas, x, w_dev[k])
            cmds.append(u.copy())
        y[k] = Ct @ x
        pay[k], rate[k], acc[k] = x[i_pay], x[i_rate], x[i_acc]
        x = Ad @ x + Bd @ u + Gd @ w_dev[k]
        if not np.all(np.isfinite(x)):
            raise LarError(f"simulate_linear: {controller} diverged at t = {t[k]:.2f} s")
    return LinearRun(controller, float(rate_hz), t, y, pay, rate, acc,
                     np.array(cmds) if cmds else np.zeros((0, m)))


def _make_law(controller: str, ctx: ControllerContext, params: Mapping[str, object] | None,
              gains: GainSet | None, lm: LinearModel, model: object):  # type: ignore[no-untyped-def]
    """A function ``(measurement, true state, w deviation [N]) -> command [m/s]``."""
    dt = 1.0 / ctx.rate_hz
    if controller in FULL_STATE:
        if gains is None:
            raise LarConfigError(f"{controller}: needs a gain set with a feedback gain K")
        try:
            fs = FullStateLqr(gains, feedforward=controller == "ff_lqr",
                              max_speed=ctx.max_speed, max_accel=ctx.max_accel)
        except ControllerError as exc:
            raise LarConfigError(str(exc)) from None

        def full_state(meas: Measurement, x: np.ndarray, w: np.ndarray) -> np.ndarray:
            return fs.update(x, w, dt)

        return full_state
    p = dict(params or {})
    if gains is not None:
        p.setdefault("gains", gains)
    try:
        c = make_controller(controller)
        c.configure(ctx, p)
    except ControllerError as exc:
        raise LarConfigError(str(exc)) from None
    state = {"active": False}

    def registry_law(meas: Measurement, x: np.ndarray, w: np.ndarray) -> np.ndarray:
        if not state["active"]:
            c.activate(meas)
            state["active"] = True
        return np.asarray(c.update(meas, dt), dtype=float)

    return registry_law


def closed_loop_spectral_radius(
    lm: LinearModel,
    controller: str,
    *,
    rate_hz: float = 10.0,
    gains: GainSet | None = None,
    params: Mapping[str, object] | None = None,
) -> float:
    """Largest |eigenvalue| of the discrete closed loop on ``lm`` (< 1: stable).

    ``lqg``/``ff_lqg`` use :func:`~lar_controller.design.closed_loop.lqg_closed_loop` (the
    feedforward does not change the loop); ``pid``/``ff_pid`` the linearised field PID
    (:func:`~lar_controller.design.closed_loop.pid_closed_loop`; the FF+PID feedforward acts on
    the measured ``w`` only); ``lqr``/``ff_lqr`` ``A_D − B_D K``; ``none`` the plant.
    The drive limits are left out (section 6.3.1).
    """
    G = lm.G * lm.platform_mass
    if controller in ("lqg", "ff_lqg"):
        if gains is None:
            raise LarConfigError(f"{controller}: closed loop needs its gain set")
        M = lqg_closed_loop(gains, lm.A, lm.B, G, lm.C)
    elif controller in ("pid", "ff_pid"):
        p = {"kp": 0.3, "ki": 0.05, "kd": 0.05, "derivative_filter_tau": 0.2}
        p.update({k: v for k, v in (params or {}).items() if k in p})
        M = pid_closed_loop(lm.A, lm.B, G, lm.C, winch_positions=lm.winch_positions,
                            platform_position=lm.platform_position, rate_hz=rate_hz,
                            **{k: float(v) for k, v in p.items()})  # type: ignore[arg-type]
    else:
        model = augment_winch(lm.A, lm.B, G, lm.C)
        n, m = model.B.shape
        E = scipy.linalg.expm(np.block([[model.A, model.B], [np.zeros((m, n + m))]]) / rate_hz)
        Ad, Bd = E[:n, :n], E[:n, n:]
        if controller in FULL_STATE:
            if gains is None:
                raise LarConfigError(f"{controller}: closed loop needs its gain set")
            Ad = Ad - Bd @ gains.K[:, : gains.n_aug or None]
        elif controller != "none":
            raise LarConfigError(f"closed loop of {controller!r} is not defined")
        M = Ad
    return float(np.max(np.abs(np.linalg.eigvals(M))))
