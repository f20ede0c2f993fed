"""The leash force on the platform (section 4.2.1): eq. 4.2 and the prescribed variants.

Three ways the aerostat's pull reaches the tethered structure without the rigid-body
aerostat (:class:`lar_sim_node.model.assembly.Mode`):

* **measured** — the load cell's tension ``T_L`` along the platform → aerostat GPS chord,
  eq. 4.2 (:func:`leash_force`): what the field system and our sensor emulation report;
* **prescribed series** — ``w(t)`` interpolated linearly in a ``(t, w)`` table and held
  outside it (:func:`force_at`; the table comes from :mod:`lar_sim_node.model.forcing`),
  applied at the top leash node (TOP mode, Fig. 4.4) or at the platform (PLATFORM mode,
  eq. 6.2's ``w``);
* **steady estimate** — the aerostat's net lift plus its zero-angle drag in the mean
  wind (:func:`steady_leash_force`), when a scenario gives neither.

The compiled twin of :func:`force_at` is ``lar_sim_node.kernels.tethers._force_at``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from lar_sim_node.model.scenario import Scenario

__all__ = ["force_at", "leash_force", "steady_leash_force"]


def leash_force(T_L: np.ndarray | float, r_a: np.ndarray, r_p: np.ndarray) -> np.ndarray:
    r"""Leash force on the platform from the tension and the two end positions.

    .. math:: \mathbf w = T_L \frac{\mathbf r_a - \mathbf r_p}{\|\mathbf r_a - \mathbf r_p\|}

    Parameters
    ----------
    T_L : float or array_like, shape (n,)
        Leash tension [N] (load cell at the aerostat).
    r_a, r_p : array_like, shape (3,) or (n, 3)
        Aerostat (attachment) and platform positions [m], world frame.

    Returns
    -------
    w : ndarray, shape (3,) or (n, 3)
        Force [N] pointing from the platform toward the aerostat; NaN where the two
        positions coincide or are not finite (callers decide whether that is an error).

    Notes
    -----
    Eq. 4.2 (section 4.2.1): the load cell gives only ``|w|``; its direction is taken
    along the chord, neglecting the leash's sag.
    """
    d = np.asarray(r_a, dtype=float) - np.asarray(r_p, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        if d.ndim == 1:
            return float(T_L) * d / np.linalg.norm(d)  # type: ignore[no-any-return]
        T = np.asarray(T_L, dtype=float).reshape(-1)
        return T[:, None] * d / np.linalg.norm(d, axis=1)[:, None]  # type: ignore[no-any-return]


def force_at(t: np.ndarray | float, wt: np.ndarray, wv: np.ndarray) -> np.ndarray:
    """Prescribed force ``w(t)`` [N] of a ``(t, w)`` series, linear between its samples
    and held constant outside them.

    Parameters
    ----------
    t : float or array_like, shape (n,)
        Times [s].
    wt : array_like, shape (k,)
        Sample times [s], strictly increasing (one sample = a constant force).
    wv : array_like, shape (k, 3)
        Forces [N].

    Returns
    -------
    w : ndarray, shape (n, 3)
        Force at each time [N].

    Notes
    -----
    Section 4.2.1 (Fig. 4.4) and eq. 6.2's disturbance ``w``.
    """
    tt = np.atleast_1d(np.asarray(t, dtype=float))
    wv = np.asarray(wv, dtype=float)
    if len(wt) > 1:
        return np.column_stack([np.interp(tt, wt, wv[:, k]) for k in range(3)])
    return np.repeat(wv, len(tt), axis=0)


def steady_leash_force(sc: Scenario, wind_at_top: np.ndarray) -> np.ndarray:
    r"""Steady leash force [N] of an aerostat from its net lift (upward) and its
    zero-angle drag in the mean wind ``U`` [m/s] at the top of the leash.

    .. math:: \mathbf w = (0, 0, L_{net}) + \tfrac12 \rho\, (C_D A)\, |\mathbf U| \mathbf U

    Notes
    -----
    A stand-in for the trim of section 3.7 when the aerostat is not modelled
    (``aerostat.net_lift`` [N], ``aerostat.drag_area`` [m²], ``environment.rho_air``).
    """
    rho = sc.environment.rho_air
    U = np.asarray(wind_at_top, dtype=float)
    return np.array([0.0, 0.0, sc.aerostat.net_lift]) + 0.5 * rho * sc.aerostat.drag_area \
        * np.linalg.norm(U) * U  # type: ignore[no-any-return]
