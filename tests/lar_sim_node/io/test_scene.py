"""The pure scene builders: frames, geodetic fix, polylines of a real plant state."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lar_sim_node.io import scene as sc


def _rotate(q: tuple[float, float, float, float], v: np.ndarray) -> np.ndarray:
    x, y, z, w = q
    u = np.array([x, y, z])
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def test_world_to_enu_and_the_map_transform_agree() -> None:
    # lar_world: X north, Y west, Z up → ENU (east, north, up)
    p = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    assert np.allclose(sc.world_to_enu(p), [[0, 1, 0], [-1, 0, 0], [0, 0, 1]])
    tf = sc.rig_transforms(np.array([1.0, 2.0, 3.0]))
    assert (tf[0].parent, tf[0].child) == ("map", "lar_world")
    for v in p:  # the /tf rotation maps like world_to_enu
        assert np.allclose(_rotate(tf[0].rotation, v), sc.world_to_enu(v))
    assert (tf[1].child, tf[1].translation) == ("lar_platform", (1.0, 2.0, 3.0))
    assert len(tf) == 2  # no aerostat given: no aerostat frame


def test_aerostat_frame_carries_its_attitude() -> None:
    tf = sc.rig_transforms(np.zeros(3), np.array([0.0, 0.0, 160.0]),
                           np.array([0.0, 0.0, math.pi / 2]))
    a = tf[2]
    assert (a.parent, a.child, a.translation) == ("lar_world", "lar_aerostat", (0, 0, 160))
    assert np.allclose(_rotate(a.rotation, np.array([1.0, 0, 0])), [0, 1, 0])  # yaw 90°
    nan = sc.rig_transforms(np.zeros(3), np.full(3, np.nan))
    assert len(nan) == 2  # no aerostat (PLATFORM mode): no frame


def test_geodetic_offsets_match_great_circle_distances() -> None:
    lat0, lon0 = sc.DRAO_LATITUDE_DEG, sc.DRAO_LONGITUDE_DEG
    lat, lon, h = sc.enu_to_geodetic(np.zeros(3))
    assert (lat, lon, h) == (lat0, lon0, 0.0)
    R = 6371008.8  # mean Earth radius [m]: WGS84 radii differ from it by < 0.4 %
    for enu in ([400.0, 0.0, 5.0], [0.0, 400.0, 0.0], [-300.0, 250.0, 175.0]):
        lat, lon, h = sc.enu_to_geodetic(np.array(enu))
        p1, p2 = math.radians(lat0), math.radians(lat)
        dl = math.radians(lon - lon0)
        d = 2 * R * math.asin(math.sqrt(math.sin((p2 - p1) / 2) ** 2
                                        + math.cos(p1) * math.cos(p2) * math.sin(dl / 2) ** 2))
        assert d == pytest.approx(math.hypot(enu[0], enu[1]), rel=5e-3)
        assert h == enu[2]
        assert (lon > lon0) == (enu[0] > 0) and (lat > lat0) == (enu[1] > 0)


def test_polylines_of_a_static_state_join_winches_platform_and_aerostat(scenario) -> None:
    from lar_sim_node.plant import Plant

    sc_ = scenario("calm")
    plant = Plant(sc_, duration=1.0)
    x = plant.state
    pos, _v, _b = plant.system.unpack(x)
    platform = pos[plant.system.platform_node]
    tethers, leash = sc.tether_polylines(plant.system, x)
    W = sc_.geometry.winch_positions()
    assert len(tethers) == len(W)
    for i, line in enumerate(tethers):
        assert line.shape == (plant.system.n_el + 1, 3)
        assert np.allclose(line[0], W[i]) and np.allclose(line[-1], platform)
        seg = np.linalg.norm(np.diff(line, axis=0), axis=1)
        assert np.all(seg > 0)  # distinct nodes, winch to platform
    assert leash is not None and np.allclose(leash[0], platform)
    assert leash[-1, 2] > platform[2]  # the leash goes up to its top node
    rig = sc.rig_scene(W, tethers, platform, leash=leash, aerostat=leash[-1])
    ids = {ln.id for ln in rig.lines} | {b.id for b in rig.bodies}
    assert ids == {"tether_1", "tether_2", "tether_3", "leash", "winch_1", "winch_2",
                   "winch_3", "platform", "aerostat"}


def test_chords_are_straight_lines() -> None:
    W = np.array([[400.0, 0, 0], [-200, 346, 0], [-200, -346, 0]])
    t, leash = sc.chord_polylines(W, np.array([0, 0, 175.0]), np.array([0, 0, 335.0]))
    assert [ln.shape for ln in t] == [(2, 3)] * 3 and np.allclose(t[1][0], W[1])
    assert leash is not None and np.allclose(leash, [[0, 0, 175], [0, 0, 335]])
    assert sc.chord_polylines(W, np.zeros(3), np.full(3, np.nan))[1] is None
