"""Wind model of the LAR simulator (section 3.6): power-law mean profile (eq. 3.26),
ESDU intensities (3.27), scale lengths (3.28), von Kármán spectra (3.29), seeded frozen
turbulence and the fit of a measured wind record (section 4.2.2).

The scenario's wind is one frozen :class:`WindSpec` (SI, validated once);
:func:`build_wind_field` turns it into a :class:`WindField`.

Core library: no rclpy, imports only ``lar_msgs`` (its error root). The plant calls the compiled
:func:`lar_wind.kernel.sample_points` with :attr:`WindField.arrays`.

The compiled lookups (``sample_point``, ``sample_points``) are imported on first access
(PEP 562), so that ``import lar_wind`` — and the steady wind of
:meth:`WindField.mean_velocity` — does not load numba.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from lar_wind.arrays import WindArrays
from lar_wind.errors import UnknownSpectrumError, WindError, WindParameterError, WindRecordError
from lar_wind.field import WindField, build_wind_field
from lar_wind.fit import WindFit, WindRecord, fit_record, read_record
from lar_wind.profile import gradient_speed, mean_speed
from lar_wind.spec import WindSpec

if TYPE_CHECKING:
    from lar_wind.kernel import sample_point, sample_points

_LAZY = {"sample_point": "lar_wind.kernel", "sample_points": "lar_wind.kernel"}

__all__ = [
    "UnknownSpectrumError",
    "WindArrays",
    "WindError",
    "WindField",
    "WindFit",
    "WindParameterError",
    "WindRecord",
    "WindRecordError",
    "WindSpec",
    "build_wind_field",
    "fit_record",
    "gradient_speed",
    "mean_speed",
    "read_record",
    "sample_point",
    "sample_points",
]


def __getattr__(name: str) -> Any:
    """The names of :data:`_LAZY`, imported from their module on first access."""
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'lar_wind' has no attribute {name!r}")
