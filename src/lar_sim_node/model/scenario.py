"""Typed, validated records of a scenario: what the YAML loader produces and the physics reads.

All values are SI (angles in radians) once loaded; YAML holds degrees only for the
human-entered angles (``*_deg`` keys) and :mod:`lar_sim_node.config.loader` converts them.
Records are frozen; build modified copies with :func:`dataclasses.replace`.

Sources: Table 2.2 (tether materials), section 5.3 (leash), section 3.4 (platform),
Table 3.3 (aerostat BOB), section 6.2.1 and 6.3.2 (winch), Tables 4.1/4.2 and 5.1–5.3
(flights). See ``config/README.md`` for every key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from lar_sim_node.model.environment import Environment
from lar_wind.spec import WindSpec

__all__ = [
    "AerostatModel",
    "AerostatParams",
    "Discretization",
    "Geometry",
    "LeashForceMode",
    "LeashForceSpec",
    "LineParams",
    "PlatformParams",
    "Scenario",
    "SimulationParams",
    "WinchParams",
]


@dataclass(frozen=True)
class LineParams:
    """A cable type: support tether (Plasma, Table 2.2) or the leash (section 2.4, 5.3).

    Attributes
    ----------
    name : str
        Part name, e.g. ``"plasma_5mm"``.
    diameter : float
        Outer diameter seen by the wind, d_t in eq. 3.1 [m].
    core_diameter : float
        Diameter of the strength member, d_c in eq. 3.3 [m].
    youngs_modulus : float
        E of the strength member [Pa] (38 GPa Plasma, 23.8 GPa Spectra leash core).
    linear_density : float
        Mass per unstretched length [kg/m] (eq. 3.3: ρ_t π d_c²/4 for a bare tether).
    drag_coefficient : float
        Normal drag coefficient C_d of eq. 3.1 [-].
    damping_bl : float
        Damping coefficient times length, b·l of eq. 3.4 [N·s] (20000, section 3.2.1).
    """

    name: str
    diameter: float
    core_diameter: float
    youngs_modulus: float
    linear_density: float
    drag_coefficient: float
    damping_bl: float

    @property
    def EA(self) -> float:
        """Axial stiffness E·A of the strength member [N] (eq. 3.6: k = EA/l_u)."""
        return self.youngs_modulus * math.pi * self.core_diameter**2 / 4.0


@dataclass(frozen=True)
class PlatformParams:
    """Instrument platform: point mass with sphere drag (section 3.4, eq. 3.22).

    Attributes
    ----------
    mass : float  Platform mass [kg] (17.9).
    diameter : float  Diameter of the equivalent sphere [m] (0.8).
    drag_coefficient : float  C_Dsph of eq. 3.22 [-].
    """

    mass: float
    diameter: float
    drag_coefficient: float

    @property
    def area(self) -> float:
        """Frontal area A_p of the sphere [m²]."""
        return math.pi * self.diameter**2 / 4.0


class AerostatModel(Enum):
    """Which aerostat model a scenario flies."""

    STREAMLINED = "streamlined"  # BOB, component breakdown (section 3.3)
    SPHERE = "sphere"  # drag-only sphere with vortex shedding (section 4.3.2)
    PRESCRIBED = "prescribed"  # no aerostat: a prescribed leash force (section 4.2.1 / 6.2)


@dataclass(frozen=True)
class AerostatParams:
    """Aerostat parameters (Table 3.3 for BOB; Table 4.5 for the comparison aerostats).

    Only the fields the current model needs are typed here; the full Table 3.3 set is
    kept verbatim in ``extra`` (SI units, keys as in ``config/aerostats.yaml``).

    Attributes
    ----------
    name : str  Part name, e.g. ``"bob"``.
    model : AerostatModel  Streamlined, sphere or prescribed.
    net_lift : float  Buoyancy minus weight [N] (Table 3.3: 2178.2; per flight, Table 4.1).
    total_mass : float  Structural + gas mass [kg] (Table 3.3: 434.7).
    drag_area : float  Zero-angle drag area used by the steady-leash-force estimate,
        (Cd_h)_0 S_h + 3 A_f C_D0 + μ_fh A_fh C_d [m²] (hull, fins, accessories).
    extra : dict  Every other aerostat key, SI.
    """

    name: str
    model: AerostatModel
    net_lift: float
    total_mass: float
    drag_area: float
    extra: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class WinchParams:
    """Winch drive model (eq. 6.3) and limits (section 6.3.2).

    Attributes
    ----------
    zeta : float  Damping ratio of the velocity loop [-] (0.44).
    omega_n : float  Natural frequency of the velocity loop [rad/s] (200).
    max_speed : float  Payout speed limit [m/s] (0.23).
    max_accel : float  Payout acceleration limit [m/s²] (5).
    rate_hz : float  Drive (PPC) update rate [Hz] (500).
    watchdog_s : float  Command timeout before ramping to zero speed [s] (0.5).
    """

    zeta: float = 0.44
    omega_n: float = 200.0
    max_speed: float = 0.23
    max_accel: float = 5.0
    rate_hz: float = 500.0
    watchdog_s: float = 0.5


@dataclass(frozen=True)
class Geometry:
    """Where the platform is held and where the winches stand (Figure 4.1).

    Angles are radians here (``*_deg`` in YAML). The inertial frame has its origin at the
    winch-circle centre, X north, Y west, Z up. Winch i (0-based) stands at bearing
    ``first_winch_bearing - i * 2π/n`` measured from +X toward +Y, on the circle of
    radius ``base_radius`` at height 0. The commanded platform position is
    ``focal_length * (sin ze cos az, sin ze sin az, cos ze)``.

    Attributes
    ----------
    n_tethers : int  Number of support tethers, 3–6 (section 5.4).
    base_radius : float  R_B [m].
    zenith : float  θ_ze [rad], 0–60°.
    azimuth : float  θ_az [rad].
    focal_length : float  R [m], distance from the origin to the platform.
    first_winch_bearing : float  Bearing of winch 1 [rad].
    """

    n_tethers: int
    base_radius: float
    zenith: float
    azimuth: float
    focal_length: float
    first_winch_bearing: float = 0.0

    def platform_target(self) -> np.ndarray:
        """Commanded platform position [m], shape (3,)."""
        ze, az, R = self.zenith, self.azimuth, self.focal_length
        return R * np.array([math.sin(ze) * math.cos(az), math.sin(ze) * math.sin(az),
                             math.cos(ze)])

    def winch_positions(self) -> np.ndarray:
        """Winch (tether anchor) positions [m], shape (n_tethers, 3), z = 0."""
        i = np.arange(self.n_tethers)
        bearing = self.first_winch_bearing - i * 2.0 * math.pi / self.n_tethers
        return np.column_stack([self.base_radius * np.cos(bearing),
                                self.base_radius * np.sin(bearing),
                                np.zeros(self.n_tethers)])


@dataclass(frozen=True)
class Discretization:
    """Lumped-mass discretization (section 3.7): elements per tether and in the leash."""

    tether_elements: int = 10
    leash_elements: int = 2


class LeashForceMode(Enum):
    """Where a prescribed leash force is applied (section 4.2.1 vs. section 6.2)."""

    TOP = "top"  # at the top leash node; the leash is modelled (Figure 4.4)
    PLATFORM = "platform"  # at the platform node; no leash (linear model, eq. 6.2)


@dataclass(frozen=True)
class LeashForceSpec:
    """A prescribed leash force w(t) replacing the aerostat.

    Attributes
    ----------
    mode : LeashForceMode  Top leash node or platform.
    steady : tuple[float, float, float] | None  Constant force [N] (world frame); None =
        derive from the aerostat's net lift and drag in the mean wind.
    series_file : str | None  CSV/NPZ time series of w(t) [N] (columns t, wx, wy, wz);
        path relative to the scenario file. Overrides ``steady`` after t = 0.
    """

    mode: LeashForceMode = LeashForceMode.TOP
    steady: tuple[float, float, float] | None = None
    series_file: str | None = None


@dataclass(frozen=True)
class SimulationParams:
    """Run settings.

    Attributes
    ----------
    duration : float  Simulated time [s].
    seed : int  Seed of every random generator in the run (wind, GPS noise).
    dt : float  Plant output step [s] (0.001 = 1 kHz); RK4 sub-steps inside it.
    gps_sigma : float  GPS noise standard deviation per axis [m] (0.005, section 6.3.5).
    payout_sigma : float  Payout measurement noise [m] (0.001, section 6.3.5).
    integrator : str  ``"rk4"`` (explicit RK4 sub-steps inside each ``dt``, the default
        and the graph's) or ``"ros2"`` (Rosenbrock-W macro steps of ``integrator_step``
        with 1 kHz rows interpolated, for batch work; docs/integrator.md).
    integrator_step : float  ROS2 macro step [s] (a whole number of ``dt`` dividing 10 ms).
    """

    duration: float = 60.0
    seed: int = 0
    dt: float = 0.001
    gps_sigma: float = 0.005
    payout_sigma: float = 0.001
    integrator: str = "rk4"
    integrator_step: float = 0.01


@dataclass(frozen=True)
class Scenario:
    """A complete, validated scenario: the parts, the geometry, the wind and the run."""

    name: str
    description: str
    environment: Environment
    tether: LineParams
    leash: LineParams
    leash_length: float  # unstretched leash length [m] (160, section 2.8.2)
    platform: PlatformParams
    aerostat: AerostatParams
    leash_force: LeashForceSpec
    winch: WinchParams
    geometry: Geometry
    discretization: Discretization
    wind: WindSpec  # lar_wind.spec: SI, validated on construction
    simulation: SimulationParams
    controller: dict[str, object] = field(default_factory=dict)  # name + gains, see lar_controller
    source_path: str | None = None  # file the scenario was loaded from
