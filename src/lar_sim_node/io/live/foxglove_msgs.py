"""The records of :mod:`lar_sim_node.io.scene` as foxglove-sdk messages (protobuf
schemas ``foxglove.FrameTransforms``, ``foxglove.SceneUpdate``, ``foxglove.LocationFix``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from lar_sim_node.io import scene as sc

__all__ = ["frame_transforms", "location_fix", "scene_update"]


def _stamp(t_ns: int) -> Any:
    from foxglove.messages import Timestamp

    return Timestamp(sec=t_ns // 1_000_000_000, nsec=t_ns % 1_000_000_000)


def _q(q: tuple[float, float, float, float]) -> Any:
    from foxglove.messages import Quaternion

    return Quaternion(x=q[0], y=q[1], z=q[2], w=q[3])


def _v(p: Any) -> Any:
    from foxglove.messages import Vector3

    return Vector3(x=float(p[0]), y=float(p[1]), z=float(p[2]))


def _color(c: tuple[float, float, float, float]) -> Any:
    from foxglove.messages import Color

    return Color(r=c[0], g=c[1], b=c[2], a=c[3])


def frame_transforms(transforms: tuple[sc.Transform, ...], t_ns: int) -> Any:
    """``foxglove.FrameTransforms`` of ``transforms`` stamped ``t_ns``."""
    from foxglove.messages import FrameTransform, FrameTransforms

    ts = _stamp(t_ns)
    return FrameTransforms(transforms=[
        FrameTransform(timestamp=ts, parent_frame_id=tr.parent, child_frame_id=tr.child,
                       translation=_v(tr.translation), rotation=_q(tr.rotation))
        for tr in transforms])


def scene_update(rig: sc.RigScene, t_ns: int) -> Any:
    """``foxglove.SceneUpdate``: one entity per line and body (ids stable, replaced)."""
    from foxglove.messages import (
        CubePrimitive,
        LinePrimitive,
        Point3,
        Pose,
        SceneEntity,
        SceneUpdate,
        SpherePrimitive,
    )

    ts = _stamp(t_ns)
    ents = []
    for ln in rig.lines:
        pts = [Point3(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in ln.points]
        ents.append(SceneEntity(timestamp=ts, frame_id=rig.frame_id, id=ln.id, lines=[
            LinePrimitive(thickness=ln.thickness, points=pts, color=_color(ln.color))]))
    for b in rig.bodies:
        pose = Pose(position=_v(b.position), orientation=_q(b.rotation))
        kw = {"pose": pose, "size": _v(b.size), "color": _color(b.color)}
        prim = {"cubes": [CubePrimitive(**kw)]} if b.kind == "cube" \
            else {"spheres": [SpherePrimitive(**kw)]}
        ents.append(SceneEntity(timestamp=ts, frame_id=rig.frame_id, id=b.id, **prim))
    return SceneUpdate(entities=ents)


def location_fix(p_world: np.ndarray, t_ns: int, frame_id: str) -> Any:
    """``foxglove.LocationFix`` of a ``lar_world`` position [m] (WGS84 around DRAO;
    altitude = height above the winch plane at the site origin)."""
    from foxglove.messages import LocationFix

    lat, lon, h = sc.enu_to_geodetic(sc.world_to_enu(np.asarray(p_world, dtype=float)))
    return LocationFix(timestamp=_stamp(t_ns), frame_id=frame_id, latitude=lat,
                       longitude=lon, altitude=h)
