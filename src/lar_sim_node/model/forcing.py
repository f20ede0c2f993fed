"""Prescribed leash-force series w(t) (section 4.2.1, Figure 6.5): loading and checks.

A series file holds columns ``t_s, wx_N, wy_N, wz_N`` (CSV with that header, or an
``.npz`` with arrays ``t`` (n,) and ``w`` (n, 3)); the path is relative to the scenario
file. Times must increase strictly; values must be finite.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lar_sim_node.errors import LarConfigError
from lar_sim_node.model.scenario import Scenario

__all__ = ["load_force_series", "resolve_series_path"]


def resolve_series_path(sc: Scenario) -> Path:
    """Absolute path of the scenario's leash-force series file."""
    name = sc.leash_force.series_file
    if not name:
        raise LarConfigError("leash_force.series_file: no series file in this scenario")
    p = Path(name)
    if not p.is_absolute() and sc.source_path:
        p = Path(sc.source_path).resolve().parent / p
    return p


def load_force_series(sc: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """(t [s] (n,), w [N] (n, 3)) of the scenario's series file."""
    p = resolve_series_path(sc)
    if not p.exists():
        raise LarConfigError(f"leash_force.series_file: {p} does not exist")
    try:
        if p.suffix == ".npz":
            with np.load(p) as z:
                t, w = np.asarray(z["t"], float), np.asarray(z["w"], float)
        else:
            data = np.loadtxt(p, delimiter=",", skiprows=1, ndmin=2)
            t, w = data[:, 0], data[:, 1:4]
    except (OSError, ValueError, KeyError, IndexError) as exc:
        raise LarConfigError(f"leash_force.series_file: cannot read {p}: {exc}") from exc
    if w.ndim != 2 or w.shape[1] != 3 or len(t) != len(w) or len(t) < 1:
        raise LarConfigError(f"{p}: expected columns t_s, wx_N, wy_N, wz_N")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(w))):
        raise LarConfigError(f"{p}: non-finite values in the force series")
    if len(t) > 1 and np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0)) + 1
        raise LarConfigError(f"{p}: time must increase strictly (row {k + 1}: "
                             f"t = {t[k]} after {t[k - 1]})")
    return np.ascontiguousarray(t), np.ascontiguousarray(w)
