"""Argument checks shared by the design modules (python-control ``mateqn._check_shape`` style).

Every design function converts its matrices at the door with ``np.array(x, ndmin=2,
dtype=float)`` through :func:`check_shape`, so a wrong shape, a NaN or an asymmetric
weight is a :class:`~lar_controller.errors.DesignError` naming the matrix and both
shapes, never a NumPy broadcasting error deep inside a Riccati solver.
"""

from __future__ import annotations

import numpy as np

from lar_controller.errors import DesignError

__all__ = ["check_rate", "check_shape"]


def check_shape(
    name: str,
    x: object,
    rows: int | None = None,
    cols: int | None = None,
    *,
    square: bool = False,
    symmetric: bool = False,
) -> np.ndarray:
    """Convert ``x`` to a finite 2-D float array and check its shape.

    Raises
    ------
    DesignError
        Naming the matrix, the expected and the actual shape.
    """
    try:
        M = np.array(x, ndmin=2, dtype=float)
    except (TypeError, ValueError) as exc:
        msg = f"{name} must be a numeric matrix ({exc})"
        raise DesignError(msg) from None
    if M.ndim != 2:
        msg = f"{name} must be 2-D, got shape {M.shape}"
        raise DesignError(msg)
    want = (rows if rows is not None else M.shape[0], cols if cols is not None else M.shape[1])
    if M.shape != want:
        msg = f"{name} must have shape {want}, got {M.shape}"
        raise DesignError(msg)
    if square and M.shape[0] != M.shape[1]:
        msg = f"{name} must be square, got shape {M.shape}"
        raise DesignError(msg)
    if not np.all(np.isfinite(M)):
        msg = f"{name} contains NaN or inf"
        raise DesignError(msg)
    if symmetric and not np.allclose(M, M.T, rtol=1e-10, atol=1e-12 * max(1.0, np.abs(M).max())):
        msg = f"{name} must be symmetric"
        raise DesignError(msg)
    return M


def check_rate(rate_hz: float) -> float:
    """Return ``rate_hz`` [Hz] as a float; raise :class:`DesignError` unless finite and > 0."""
    if not (isinstance(rate_hz, int | float) and np.isfinite(rate_hz) and rate_hz > 0.0):
        msg = f"rate_hz must be a finite number > 0 Hz, got {rate_hz!r}"
        raise DesignError(msg)
    return float(rate_hz)

