"""The wind field object the plant holds, and its builder from a wind specification.

:func:`build_wind_field` turns the scenario's :class:`~lar_wind.spec.WindSpec`
(``scenario.wind``) into a :class:`WindField`: the mean power-law
profile (eq. 3.26) with a direction and an optional slow trend (section 4.2.2, step 1),
plus, if ``turbulence_intensity > 0``, seeded frozen von Kármán turbulence on height
levels (eqs. 3.27–3.29, :mod:`lar_wind.turbulence`). The compiled lookup is
:mod:`lar_wind.kernel`; :meth:`WindField.sample` is its NumPy convenience wrapper.
:meth:`WindField.mean_velocity` is NumPy (:mod:`lar_wind.mean`): building a field and
reading its mean wind never import numba (``lar static`` does only that); the kernel
module is imported on the first :meth:`~WindField.sample` or :meth:`~WindField.series`.

Typical use inside the plant::

    field = build_wind_field(scenario.wind, duration=scenario.simulation.duration,
                             rng=np.random.default_rng(seed))
    W = field.arrays           # pass W to the njit step loop
    sample_points(W, t, pts, out)

(``lar_sim_node.plant.build_scenario_wind`` does this with the run's ``wind`` stream.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from lar_wind.arrays import MEAN_TABLE_SIZE, WindArrays
from lar_wind.errors import WindParameterError
from lar_wind.mean import mean_velocity
from lar_wind.spec import WindSpec
from lar_wind.spectra import Spectrum, spectrum_from_name

__all__ = ["WindArrays", "WindField", "build_wind_field"]


@dataclass(frozen=True, eq=False)
class WindField:
    """A built wind field: compiled-lookup arrays plus the metadata that made them.

    Attributes
    ----------
    arrays : WindArrays
        Arrays passed to :func:`lar_wind.kernel.sample_points` inside compiled code.
    metadata : dict
        Parameters and derived statistics (speeds, heights, σ per level, seed info),
        JSON-serialisable scalars and lists.
    """

    arrays: WindArrays
    metadata: dict[str, object] = field(default_factory=dict)

    @property
    def steady(self) -> bool:
        """True if the field has no turbulence (mean profile and trend only)."""
        return int(self.arrays.gusts.shape[0]) == 0

    @property
    def level_heights(self) -> np.ndarray:
        """Heights of the gust levels [m], shape (K,) (empty when steady)."""
        K = self.arrays.gusts.shape[0]
        return np.arange(K) * float(self.arrays.grid[0])

    @property
    def period(self) -> float:
        """Period of the gust records [s] (0 when steady)."""
        return float(self.arrays.gusts.shape[1] * self.arrays.grid[1]) if not self.steady else 0.0

    def sample(self, t: float, pts: ArrayLike) -> np.ndarray:
        """Wind velocity [m/s] at world points ``pts`` [m], shape (n, 3), time ``t`` [s]."""
        P = np.ascontiguousarray(np.atleast_2d(np.asarray(pts, dtype=np.float64)))
        if P.ndim != 2 or P.shape[1] != 3:
            msg = f"wind: points must have shape (n, 3), got {np.shape(pts)}"
            raise WindParameterError(msg)
        from lar_wind.kernel import sample_points  # numba: only when gusts are sampled

        out = np.empty_like(P)
        sample_points(self.arrays, float(t), P, out)
        return out

    def series(self, times: ArrayLike, pts: ArrayLike) -> np.ndarray:
        """Wind velocity [m/s] at fixed points ``pts`` [m] over ``times`` [s], shape (T, n, 3)."""
        P = np.ascontiguousarray(np.atleast_2d(np.asarray(pts, dtype=np.float64)))
        if P.ndim != 2 or P.shape[1] != 3:
            msg = f"wind: points must have shape (n, 3), got {np.shape(pts)}"
            raise WindParameterError(msg)
        T = np.ascontiguousarray(np.atleast_1d(np.asarray(times, dtype=np.float64)))
        from lar_wind.kernel import sample_series

        out = np.empty((T.shape[0], P.shape[0], 3))
        sample_series(self.arrays, T, P, out)
        return out

    def mean_velocity(self, pts: ArrayLike, t: float | None = None) -> np.ndarray:
        """Mean wind velocity [m/s] (no gusts) at ``pts`` [m], shape (n, 3).

        Parameters
        ----------
        pts : array_like, shape (n, 3) or (3,)
            World positions [m].
        t : float, optional
            Time [s] at which to evaluate the trend factor; None = no trend (factor 1),
            the steady wind the static solver uses.
        """
        P = np.atleast_2d(np.asarray(pts, dtype=np.float64))
        if P.ndim != 2 or P.shape[1] != 3:
            msg = f"wind: points must have shape (n, 3), got {np.shape(pts)}"
            raise WindParameterError(msg)
        A = self.arrays
        if t is None:  # no trend: factor 1
            A = A._replace(trend_t=np.zeros(0), trend_f=np.zeros(0))
        return mean_velocity(A, 0.0 if t is None else float(t), P)


def _mean_table(U_g: float, h_g: float, gamma: float) -> tuple[np.ndarray, float, float]:
    """Mean-speed table of eq. 3.26 over [0, h_g], its spacing and ``h_exact`` [m].

    Linear interpolation of h^γ has relative error ≤ γ(1−γ)/8 (dh/h)²; above
    ``h_exact = 160 dh`` (19.5 m for h_g = 500 m) that is < 1e-6, below it the kernel
    evaluates the power law exactly.
    """
    dh = h_g / MEAN_TABLE_SIZE
    h = np.arange(MEAN_TABLE_SIZE + 1) * dh
    return np.ascontiguousarray(U_g * (h / h_g) ** gamma), dh, 160.0 * dh


def _check_finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        msg = f"wind: {name} must be finite, got {value}"
        raise WindParameterError(msg)
    return value


def _trend_arrays(spec: WindSpec) -> tuple[np.ndarray, np.ndarray]:
    """Knot times [s] and factors [-] of the spec's (validated) trend, contiguous."""
    if not spec.trend:
        return np.zeros(0), np.zeros(0)
    knots = np.asarray(spec.trend, dtype=np.float64)
    return np.ascontiguousarray(knots[:, 0]), np.ascontiguousarray(knots[:, 1])


def _metadata(spec: WindSpec, trend_t: np.ndarray, trend_f: np.ndarray) -> dict[str, object]:
    return {
        "speed": spec.speed, "reference_height": spec.reference_height,
        "direction": spec.direction, "gamma": spec.gamma,
        "boundary_layer_height": spec.boundary_layer_height,
        "gradient_speed": spec.gradient_speed,
        "turbulence_intensity": spec.turbulence_intensity,
        "vertical_ratio": spec.vertical_ratio, "lateral_ratio": spec.lateral_ratio,
        "trend": [[float(a), float(b)] for a, b in zip(trend_t, trend_f, strict=True)],
    }


def build_wind_field(
    spec: WindSpec,
    *,
    duration: float = 600.0,
    rng: np.random.Generator | None = None,
    z_max: float | None = None,
    dz: float = 10.0,
    dt: float = 0.05,
    extent: float = 500.0,
    coherence_decay: float = 10.0,
    spectrum: str | Spectrum = "von_karman",
) -> WindField:
    """Build the wind field of a wind specification.

    Parameters
    ----------
    spec : WindSpec
        The wind (mean profile, direction, intensity, trend), validated; a spec with
        ``turbulence_intensity == 0`` gives a steady field (mean profile and trend).
    duration : float
        Simulated time the turbulence must cover without repeating [s].
    rng : numpy.random.Generator or None
        Source of the random phases; None = ``default_rng(0)``.
    z_max : float or None
        Height of the top gust level [m] (default ``spec.boundary_layer_height``);
        above it the top record is used.
    dz : float
        Spacing of the gust levels [m] (10).
    dt : float
        Sample interval of the gust records [s] (0.05: content up to 10 Hz).
    extent : float
        Half-width of the region the wind is queried in, along the wind [m] (500);
        the records are lengthened so that advection over it does not repeat.
    coherence_decay : float
        Decay constant C of the vertical coherence exp(−C f Δz / U_ref) [-] (10).
    spectrum : str or Spectrum
        Gust spectrum, ``"von_karman"`` (eq. 3.29).

    Returns
    -------
    WindField

    Raises
    ------
    WindParameterError
        A synthesis setting (``dz``, ``dt``, ``duration``, ...) is out of range.
    UnknownSpectrumError
        ``spectrum`` is not known.

    Notes
    -----
    Eq. 3.26 (mean profile) and, if turbulent, eqs. 3.27–3.29 (:mod:`lar_wind.turbulence`).
    """
    kind = spectrum_from_name(spectrum)
    U_g, h_g, gamma = spec.gradient_speed, spec.boundary_layer_height, spec.gamma
    theta = spec.direction
    trend_t, trend_f = _trend_arrays(spec)
    profile = np.array([U_g, h_g, gamma, math.cos(theta), math.sin(theta)])
    metadata = _metadata(spec, trend_t, trend_f)
    table, dh, h_exact = _mean_table(U_g, h_g, gamma)
    if spec.steady:
        grid = np.array([_check_finite("dz", dz), _check_finite("dt", dt), dh, h_exact, 0.0])
        arrays = WindArrays(profile, grid, table, np.zeros(0), np.zeros((0, 1, 3)),
                            np.zeros((0, 3)), trend_t, trend_f)
        return WindField(arrays, metadata)
    from lar_wind.turbulence import generate_gusts  # only when turbulent

    gusts = generate_gusts(
        spec, duration=float(duration), rng=rng if rng is not None else np.random.default_rng(0),
        z_max=float(h_g if z_max is None else z_max), dz=float(dz), dt=float(dt),
        extent=float(extent), coherence_decay=float(coherence_decay), spectrum=kind,
    )
    arrays = WindArrays(profile, np.array([gusts.dz, gusts.dt, dh, h_exact, gusts.t_offset]),
                        table,
                        np.ascontiguousarray(1.0 / gusts.advection), gusts.records,
                        np.ascontiguousarray(gusts.boost), trend_t, trend_f)
    metadata.update(gusts.metadata)
    return WindField(arrays, metadata)
