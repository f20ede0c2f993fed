"""Seeded three-component gusts on height levels: spectral synthesis of frozen turbulence.

Method (spectral representation with random phases, Shinozuka & Deodatis 1991, with
the vertical cross-spectrum of Veers 1988 / TurbSim):

1. **Levels.** Gust records are made at heights z_k = k·dz, k = 0..K−1 (level 0 is
   the ground, where the gusts vanish with the mean wind). At each level the target
   σ_u, σ_v, σ_w come from eq. 3.27 scaled to the measured intensity
   (:func:`lar_wind.statistics.turbulence_sigmas`), the scale lengths from eq. 3.28
   and the one-sided PSD from eq. 3.29 for a point in a flow of speed U_k
   (:func:`lar_wind.spectra.psd`).
2. **Frozen turbulence (Taylor).** Each record g_k(τ) is a time series at a point
   fixed in the mean flow; the field at horizontal position (x, y) is
   g_k(t − s/U_k) with s the along-wind coordinate. Points up- and downwind see the
   same gust at different times; points displaced across the wind see the same gust
   at the same time (full lateral coherence: across-wind separations on the rig are
   below L_u ≈ 70–280 m). The level spacing is adjusted so that the reference height
   (where the intensity was measured) is a level. Between levels the lookup
   interpolates linearly in height; since partly coherent records lose variance when
   averaged (up to 5 % of σ_u, 15 % of σ_w at mid-level for dz = 10 m), the
   interpolated gust is multiplied by 1 + 4 β a(1 − a), β chosen from the realised
   variances and covariance of the two records to restore the variance at mid-level
   (:func:`interpolation_boost`).
3. **Vertical coherence** (Davenport): Coh_km(f) = exp(−C f |z_k − z_m| / U_ref), with
   C = ``coherence_decay`` (10) and U_ref the mean speed at the reference height. On
   equally spaced levels this is ρ(f)^{|k−m|}, ρ = exp(−C f dz / U_ref), whose
   Cholesky factor is an AR(1) recursion in height, so the correlated phases cost
   O(K·N) instead of a K×K factorisation per frequency:
   X_1 = e^{iφ_1}, X_k = ρ X_{k−1} + √(1−ρ²) e^{iφ_k}, φ uniform on [0, 2π).
   The u, v, w records are mutually independent.
4. **Synthesis.** g_k(t_n) = Σ_j √(2 S_k(f_j) Δf) Re[X_kj e^{2πi f_j t_n}] on
   f_j = j/(N dt), j = 1..N/2−1, evaluated by one inverse real FFT per record
   (zero mean; content up to the Nyquist frequency 1/(2dt); no DC term).
5. **Length and wrap-around.** The records are periodic with period P = N·dt, with
   N = ``next_fast_len`` of (duration + 2·extent/U_min)/dt, and the kernel reads
   level k at τ = t + extent/U_min − s/U_k, so that every query with t in
   [0, duration] and along-wind position within ±extent reads a stretch that neither
   repeats nor needs wrapping (the cheap path of the lookup); beyond that the field
   repeats seamlessly (no jump at the seam).

Reproducible: all phases are drawn from the given ``numpy.random.Generator`` in one
call, in a fixed (component, level, frequency) order; same seed → same records bit for
bit. Cost: 3·K records of N samples (8·3·K·N bytes: 51 levels × 18 000 samples for a
10-min run at dt = 0.05 s ≈ 22 MB) and 3·K inverse FFTs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import fft as sfft

from lar_wind.errors import WindParameterError
from lar_wind.spec import WindSpec
from lar_wind.spectra import Component, Spectrum, psd, spectrum_from_name
from lar_wind.statistics import H_MIN, scale_lengths

__all__ = [
    "MAX_RECORD_BYTES",
    "GustRecords",
    "generate_gusts",
    "interpolation_boost",
    "level_spacing",
    "record_length",
]

MAX_RECORD_BYTES = 2_000_000_000  # refuse to build records larger than this [bytes]


@dataclass(frozen=True, eq=False)
class GustRecords:
    """Gust records on height levels (see the module docstring).

    Attributes
    ----------
    dz : float  Level spacing [m]; level k at height k·dz.
    t_offset : float  Shift of τ [s] (extent / U_min) keeping τ ≥ 0 over ±extent.
    dt : float  Sample interval [s].
    heights : ndarray, shape (K,)  Level heights [m].
    advection : ndarray, shape (K,)  Taylor advection speed per level [m/s].
    boost : ndarray, shape (K, 3)  β of the variance-preserving height interpolation.
    sigmas : ndarray, shape (K, 3)  Target σ_u, σ_v, σ_w per level [m/s].
    lengths : ndarray, shape (K, 3)  Scale lengths L_u, L_v, L_w per level [m].
    records : ndarray, shape (K, N, 3)  u', v', w' [m/s], periodic with period N·dt.
    metadata : dict  JSON-friendly summary.
    """

    dz: float
    dt: float
    t_offset: float
    heights: np.ndarray
    advection: np.ndarray
    boost: np.ndarray
    sigmas: np.ndarray
    lengths: np.ndarray
    records: np.ndarray
    metadata: dict[str, object] = field(default_factory=dict)


def _positive(name: str, value: float, unit: str) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        msg = f"wind: {name} must be > 0 {unit}, got {value}"
        raise WindParameterError(msg)
    return value


def record_length(duration: float, extent: float, U_min: float, dt: float) -> int:
    """Samples N of a periodic record covering ``duration`` + advection over ±``extent``."""
    span = duration + 2.0 * extent / U_min
    return int(sfft.next_fast_len(max(math.ceil(span / dt) + 2, 16), real=True))


def level_spacing(dz: float, h_ref: float) -> float:
    """Level spacing [m] closest to ``dz`` that puts a level at ``h_ref``."""
    return h_ref / max(1, round(h_ref / dz))


def interpolation_boost(records: np.ndarray) -> np.ndarray:
    """β per level interval and component that restores the variance at mid-level.

    Linear interpolation a·g_{k+1} + (1−a)·g_k of two records with variances σ_a², σ_b²
    and covariance c has, at a = ½, variance (σ_a² + σ_b² + 2c)/4 instead of
    (σ_a² + σ_b²)/2; the kernel multiplies by 1 + 4βa(1−a) with
    β = √((σ_a² + σ_b²)/2 / ((σ_a² + σ_b² + 2c)/4)) − 1 (exact at a = 0, ½, 1;
    within 0.3 % in between). The ground interval (level 0 has no gusts) keeps β = 0
    so the gusts taper linearly to zero at the ground.

    Parameters
    ----------
    records : ndarray, shape (K, N, 3)
        Zero-mean gust records.

    Returns
    -------
    ndarray, shape (K, 3)
        β [-]; the last row is unused (0).
    """
    K = records.shape[0]
    beta = np.zeros((K, 3))
    var = np.mean(records**2, axis=1)  # (K, 3)
    cov = np.mean(records[:-1] * records[1:], axis=1)  # (K-1, 3)
    target = 0.5 * (var[:-1] + var[1:])
    got = 0.25 * (var[:-1] + var[1:] + 2.0 * cov)
    ok = got > 0.0
    beta[:-1][ok] = np.sqrt(target[ok] / got[ok]) - 1.0
    beta[0] = 0.0
    return beta


def _coherent_phasors(rng: np.random.Generator, K: int, f: np.ndarray, dz: float,
                      U_c: float, decay: float) -> np.ndarray:
    """Unit-variance complex coefficients X (3, K, F) with coherence ρ(f)^|k−m| in height."""
    phases = rng.uniform(0.0, 2.0 * math.pi, size=(3, K, f.size))
    e = np.exp(1j * phases)
    rho = np.exp(-decay * f * dz / U_c)
    innov = np.sqrt(1.0 - rho**2)
    X: np.ndarray = np.empty_like(e)
    X[:, 0] = e[:, 0]
    for k in range(1, K):
        X[:, k] = rho * X[:, k - 1] + innov * e[:, k]
    return X


def generate_gusts(
    spec: WindSpec,
    *,
    rng: np.random.Generator,
    duration: float,
    z_max: float = 500.0,
    dz: float = 10.0,
    dt: float = 0.05,
    extent: float = 500.0,
    coherence_decay: float = 10.0,
    spectrum: str | Spectrum = "von_karman",
) -> GustRecords:
    """Generate seeded von Kármán gust records on height levels.

    Parameters
    ----------
    spec : WindSpec
        The wind, with ``turbulence_intensity`` > 0: mean speed U_ref at the reference
        (measurement) height h_ref, intensity σ_u/U there, power law (γ, h_g) and the
        σ_v/σ_u, σ_w/σ_u overrides.
    rng : numpy.random.Generator
        Source of the random phases.
    duration : float
        Time to cover without repetition [s], > 0.
    z_max : float
        Height of the top level [m] (rounded up to a multiple of ``dz``).
    dz : float
        Level spacing [m].
    dt : float
        Sample interval [s].
    extent : float
        Along-wind half-width of the queried region [m].
    coherence_decay : float
        Davenport decay constant C [-].
    spectrum : str or Spectrum
        ``"von_karman"`` (eq. 3.29).

    Returns
    -------
    GustRecords

    Raises
    ------
    WindParameterError
        ``spec`` is steady, or a synthesis setting is out of range.

    Notes
    -----
    Eqs. 3.27–3.29; method in the module docstring.
    """
    kind = spectrum_from_name(spectrum)
    if spec.steady:
        msg = "wind: gusts need turbulence_intensity > 0, got 0.0 (a steady wind)"
        raise WindParameterError(msg)
    U_ref, h_ref = spec.speed, spec.reference_height
    duration = _positive("duration", duration, "s")
    dz = _positive("dz", dz, "m")
    dt = _positive("dt", dt, "s")
    z_max = _positive("z_max", z_max, "m")
    if not (math.isfinite(extent) and extent >= 0.0):
        msg = f"wind: extent must be >= 0 m, got {extent}"
        raise WindParameterError(msg)
    if not (math.isfinite(coherence_decay) and coherence_decay >= 0.0):
        msg = f"wind: coherence_decay must be >= 0, got {coherence_decay}"
        raise WindParameterError(msg)
    dz = level_spacing(dz, h_ref)
    K = max(math.ceil(z_max / dz - 1e-9) + 1, 2)
    heights = np.arange(K) * dz
    U = np.asarray(spec.mean_speed(heights))
    U_floor = float(spec.mean_speed(H_MIN))
    adv = np.maximum(U, U_floor)  # level 0 (ground) has no gusts; keep 1/U finite
    sig = spec.sigmas(heights, U)
    sig[0] = 0.0
    L = np.column_stack(scale_lengths(heights, spec.boundary_layer_height))
    N = record_length(duration, extent, U_floor, dt)
    nbytes = 8 * 3 * K * N
    if nbytes > MAX_RECORD_BYTES:
        msg = (f"wind: gust records would take {nbytes / 1e9:.1f} GB (K={K} levels x N={N} "
               f"samples); shorten duration, raise dt or dz, or lower z_max")
        raise WindParameterError(msg)
    f = np.arange(1, N // 2) / (N * dt)  # j = 1..N/2-1: no DC, no Nyquist term
    X = _coherent_phasors(rng, K, f, dz, U_ref, coherence_decay)
    C = np.zeros((3, K, N // 2 + 1), dtype=complex)
    captured = np.zeros((K, 3))
    for c, comp in enumerate((Component.U, Component.V, Component.W)):
        for k in range(1, K):
            S = psd(f, float(sig[k, c]), float(L[k, c]), float(adv[k]), comp, kind)
            amp = np.sqrt(2.0 * S / (N * dt))
            C[c, k, 1:N // 2] = 0.5 * N * amp * X[c, k]
            captured[k, c] = float(np.sum(S)) / (N * dt)
    records = sfft.irfft(C, n=N, axis=-1)  # (3, K, N)
    records = np.ascontiguousarray(np.moveaxis(records, 0, -1))  # (K, N, 3)
    metadata: dict[str, object] = {
        "method": "spectral synthesis, random phases, Davenport vertical coherence (AR(1))",
        "spectrum": kind.value, "n_levels": K, "dz": dz, "dt": dt, "n_samples": N,
        "period_s": N * dt, "coherence_decay": float(coherence_decay),
        "extent": float(extent), "level_heights": heights.tolist(),
        "sigma_target": sig.tolist(), "scale_lengths": L.tolist(),
        "variance_captured": np.divide(captured, sig**2, out=np.ones_like(captured),
                                       where=sig > 0).tolist(),
    }
    boost = interpolation_boost(records)
    metadata["interpolation_boost_max"] = float(boost.max())
    return GustRecords(dz, dt, float(extent) / U_floor, heights, np.ascontiguousarray(adv),
                       boost, sig, L, records, metadata)
