"""Pure builders of the rig's 3D scene, frames and geodetic fix (no rclpy, no foxglove).

What a viewer (Foxglove's 3D and Map panels, later the bags' ``/tf`` and markers) needs
from the rig's positions, as plain records that any encoder can turn into messages:

* :func:`world_to_enu` / :func:`enu_to_geodetic` — ``lar_world`` (X north, Y west,
  Z up; :mod:`lar_msgs.topics`) to the local ENU ``map`` frame and to WGS84 latitude,
  longitude, height around the DRAO site;
* :func:`rig_transforms` — the frame tree ``map → lar_world → {lar_platform,
  lar_aerostat}`` as :class:`Transform` records (what ``/tf`` carries);
* :func:`rig_scene` — tethers, leash, winches, platform and aerostat as
  :class:`Polyline` and :class:`Body` records in ``lar_world``;
* :func:`tether_polylines` — the lumped-mass node positions of a plant state
  (section 3.7 discretisation) as one polyline per tether and one for the leash;
  :func:`chord_polylines` — straight winch→platform→aerostat chords, for a viewer that
  only sees the truth poses (the graph's bridge node).

Sizes of the drawn bodies are for display only; they are not model parameters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "AEROSTAT_BODY_FRAME",
    "DRAO_LATITUDE_DEG",
    "DRAO_LONGITUDE_DEG",
    "MAP_FRAME",
    "PLATFORM_FRAME",
    "WORLD_TO_MAP_ROTATION",
    "Body",
    "Polyline",
    "RigScene",
    "Transform",
    "chord_polylines",
    "enu_to_geodetic",
    "euler_to_quaternion",
    "rig_scene",
    "rig_transforms",
    "tether_polylines",
    "world_to_enu",
]

# The thesis names the site (DRAO, south of Penticton, B.C.; section 2.2) but gives no
# coordinates and the repository had none: these are the published coordinates of the
# Dominion Radio Astrophysical Observatory, taken as the origin of ``lar_world``.
DRAO_LATITUDE_DEG = 49.3208
DRAO_LONGITUDE_DEG = -119.6236

MAP_FRAME = "map"
WORLD_FRAME = "lar_world"  # same string as lar_msgs.topics.WORLD_FRAME
PLATFORM_FRAME = "lar_platform"
AEROSTAT_BODY_FRAME = "lar_aerostat"  # same string as lar_msgs.topics.AEROSTAT_FRAME

#: ``lar_world`` in ``map`` (ENU): a +90° turn about Z, quaternion (x, y, z, w).
#: It takes lar_world's X (north) to ENU (0, 1, 0) and its Y (west) to (−1, 0, 0).
WORLD_TO_MAP_ROTATION = (0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5))

_WGS84_A = 6378137.0  # semi-major axis [m]
_WGS84_E2 = 6.69437999014e-3  # first eccentricity squared [-]

RGBA = tuple[float, float, float, float]


@dataclass(frozen=True)
class Transform:
    """Pose of frame ``child`` in frame ``parent``: ``p_parent = R q p_child + translation``.

    translation : (3,) [m]; rotation : quaternion (x, y, z, w).
    """

    parent: str
    child: str
    translation: tuple[float, float, float]
    rotation: tuple[float, float, float, float]


@dataclass(frozen=True)
class Polyline:
    """A line strip through ``points`` (k, 3) [m] in the scene's frame."""

    id: str
    points: np.ndarray
    color: RGBA
    thickness: float


@dataclass(frozen=True)
class Body:
    """A solid: ``kind`` ``"cube"`` or ``"sphere"`` (ellipsoid), centred at ``position``
    [m], axes ``size`` [m] turned by ``rotation`` (x, y, z, w)."""

    id: str
    kind: str
    position: tuple[float, float, float]
    size: tuple[float, float, float]
    rotation: tuple[float, float, float, float]
    color: RGBA


@dataclass(frozen=True)
class RigScene:
    """Everything drawn, in ``frame_id``."""

    frame_id: str
    lines: tuple[Polyline, ...]
    bodies: tuple[Body, ...]


def world_to_enu(p: np.ndarray) -> np.ndarray:
    """``lar_world`` (north, west, up) [m] → ENU (east, north, up) [m]; shape (..., 3)."""
    p = np.asarray(p, dtype=float)
    return np.stack([-p[..., 1], p[..., 0], p[..., 2]], axis=-1)


def enu_to_geodetic(enu: np.ndarray, lat0_deg: float = DRAO_LATITUDE_DEG,
                    lon0_deg: float = DRAO_LONGITUDE_DEG,
                    h0: float = 0.0) -> tuple[float, float, float]:
    """Local ENU offset [m] from the origin ``(lat0, lon0, h0)`` → (latitude [deg],
    longitude [deg], height [m]) on WGS84.

    Tangent-plane approximation with the ellipsoid's meridian radius
    M = a(1−e²)/(1−e² sin²φ)^{3/2} and prime-vertical radius N = a/(1−e² sin²φ)^{1/2}:
    over the rig's ≤ 1 km the error is below 1 mm in position.
    """
    e, n, u = (float(v) for v in np.asarray(enu, dtype=float))
    phi = math.radians(lat0_deg)
    s2 = 1.0 - _WGS84_E2 * math.sin(phi) ** 2
    M = _WGS84_A * (1.0 - _WGS84_E2) / s2 ** 1.5
    N = _WGS84_A / math.sqrt(s2)
    lat = lat0_deg + math.degrees(n / (M + h0))
    lon = lon0_deg + math.degrees(e / ((N + h0) * math.cos(phi)))
    return lat, lon, h0 + u


def euler_to_quaternion(euler: np.ndarray) -> tuple[float, float, float, float]:
    """Roll, pitch, yaw [rad] (z-y-x sequence, as :mod:`lar_msgs.convert`) → (x, y, z, w);
    NaN angles (no aerostat body) give the identity."""
    a = np.asarray(euler, dtype=float)
    if not np.all(np.isfinite(a)):
        return (0.0, 0.0, 0.0, 1.0)
    r, p, y = (0.5 * float(v) for v in a)
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                              math.cos(y), math.sin(y))
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def _xyz(p: np.ndarray) -> tuple[float, float, float]:
    a = np.asarray(p, dtype=float)
    return (float(a[0]), float(a[1]), float(a[2]))


def rig_transforms(platform: np.ndarray, aerostat: np.ndarray | None = None,
                   aerostat_euler: np.ndarray | None = None) -> tuple[Transform, ...]:
    """The frame tree: ``map → lar_world`` (fixed), ``lar_world → lar_platform`` (at the
    platform, unturned: a point mass, section 3.4) and, when the aerostat position is
    finite, ``lar_world → lar_aerostat`` (its centre and attitude, eqs. 3.8–3.21)."""
    out = [Transform(MAP_FRAME, WORLD_FRAME, (0.0, 0.0, 0.0), WORLD_TO_MAP_ROTATION),
           Transform(WORLD_FRAME, PLATFORM_FRAME, _xyz(platform), (0.0, 0.0, 0.0, 1.0))]
    if aerostat is not None and np.all(np.isfinite(aerostat)):
        q = euler_to_quaternion(np.full(3, np.nan) if aerostat_euler is None
                                else aerostat_euler)
        out.append(Transform(WORLD_FRAME, AEROSTAT_BODY_FRAME, _xyz(aerostat), q))
    return tuple(out)


TETHER_COLOR: RGBA = (0.95, 0.75, 0.1, 1.0)
LEASH_COLOR: RGBA = (0.3, 0.8, 1.0, 1.0)
WINCH_COLOR: RGBA = (0.5, 0.5, 0.55, 1.0)
PLATFORM_COLOR: RGBA = (0.9, 0.2, 0.2, 1.0)
AEROSTAT_COLOR: RGBA = (0.92, 0.92, 0.95, 0.8)


def rig_scene(winches: np.ndarray, tethers: list[np.ndarray], platform: np.ndarray, *,
              leash: np.ndarray | None = None, aerostat: np.ndarray | None = None,
              aerostat_euler: np.ndarray | None = None,
              aerostat_size: tuple[float, float, float] = (10.0, 4.5, 4.5),
              winch_size: float = 3.0, platform_size: float = 2.0,
              line_thickness: float = 0.3) -> RigScene:
    """The rig as drawable records in ``lar_world``.

    Parameters
    ----------
    winches : (n, 3) [m]  Winch (anchor) positions.
    tethers : list of (k_i, 3) [m]  One polyline per tether, winch first.
    platform : (3,) [m]
    leash : (k, 3) [m], optional  Platform first; None or fewer than two finite points:
        not drawn.
    aerostat, aerostat_euler : (3,) [m], (3,) [rad], optional  Not drawn when not finite.
    aerostat_size : display length and diameters [m] of the envelope ellipsoid.
    """
    lines = [Polyline(f"tether_{i + 1}", np.asarray(pts, dtype=float), TETHER_COLOR,
                      line_thickness) for i, pts in enumerate(tethers)]
    if leash is not None:
        pts = np.asarray(leash, dtype=float)
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        if len(pts) >= 2:
            lines.append(Polyline("leash", pts, LEASH_COLOR, line_thickness))
    ident = (0.0, 0.0, 0.0, 1.0)
    bodies = [Body(f"winch_{i + 1}", "cube", _xyz(w), (winch_size,) * 3, ident, WINCH_COLOR)
              for i, w in enumerate(np.asarray(winches, dtype=float))]
    bodies.append(Body("platform", "sphere", _xyz(platform), (platform_size,) * 3, ident,
                       PLATFORM_COLOR))
    if aerostat is not None and np.all(np.isfinite(aerostat)):
        q = euler_to_quaternion(np.full(3, np.nan) if aerostat_euler is None
                                else aerostat_euler)
        bodies.append(Body("aerostat", "sphere", _xyz(aerostat), aerostat_size, q,
                           AEROSTAT_COLOR))
    return RigScene(WORLD_FRAME, tuple(lines), tuple(bodies))


def tether_polylines(system: object, x: np.ndarray,
                     aerostat: np.ndarray | None = None
                     ) -> tuple[list[np.ndarray], np.ndarray | None]:
    """Node positions of a plant state ``x`` as polylines (winch → platform per tether;
    platform → top of the leash, ending at ``aerostat`` when the top is the body).

    ``system`` is the plant's :class:`~lar_sim_node.model.assembly.TetherSystem`
    (numbering in its docstring); anchor nodes are its fixed winch positions.
    """
    pos, _vel, _body = system.unpack(x)  # type: ignore[attr-defined]
    n_free = int(system.n_free)  # type: ignore[attr-defined]
    anchors = np.asarray(system.anchors, dtype=float)  # type: ignore[attr-defined]

    def node(k: int) -> np.ndarray:
        if k < n_free:
            return pos[k]
        j = k - n_free
        if j < len(anchors):
            return anchors[j]
        return np.asarray(aerostat, dtype=float) if aerostat is not None \
            else np.full(3, np.nan)

    n_el, n_leash = int(system.n_el), int(system.n_leash_el)  # type: ignore[attr-defined]
    tethers = [np.array([node(system.tether_node(i, j))  # type: ignore[attr-defined]
                         for j in range(n_el + 1)])
               for i in range(int(system.n_tethers))]  # type: ignore[attr-defined]
    leash = None
    if n_leash > 0:
        leash = np.array([node(system.leash_node(k))  # type: ignore[attr-defined]
                          for k in range(n_leash + 1)])
    return tethers, leash


def chord_polylines(winches: np.ndarray, platform: np.ndarray,
                    aerostat: np.ndarray | None = None
                    ) -> tuple[list[np.ndarray], np.ndarray | None]:
    """Straight chords winch → platform and platform → aerostat (no sag): the scene a
    viewer can draw from the truth poses alone."""
    p = np.asarray(platform, dtype=float)
    tethers = [np.array([np.asarray(w, dtype=float), p]) for w in np.asarray(winches)]
    leash = None
    if aerostat is not None and np.all(np.isfinite(aerostat)):
        leash = np.array([p, np.asarray(aerostat, dtype=float)])
    return tethers, leash
