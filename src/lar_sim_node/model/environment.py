"""The physical environment record: gravity and air density live here, not as literals."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Environment"]


@dataclass(frozen=True)
class Environment:
    """Constants of the atmosphere and gravity field.

    Attributes
    ----------
    g : float
        Gravitational acceleration [m/s²]. 9.81 reproduces Table 3.3 (net lift
        2178.2 N = 6442.6 N − 434.7 kg · g).
    rho_air : float
        Air density [kg/m³], taken uniform over the ~350 m column of the rig.
    """

    g: float = 9.81
    rho_air: float = 1.2
