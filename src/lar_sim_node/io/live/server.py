"""The live view's Foxglove WebSocket server (foxglove-sdk), shared by ``lar simulate
--foxglove`` and the graph's bridge node.

Channels (one per topic; the client subscribes to what its panels show):

* every graph topic that is forwarded, encoding ``cdr`` with its ``ros2msg`` schema
  (:mod:`lar_sim_node.io.live.ros2msg`) — the bytes the ROS 2 nodes publish;
* ``/tf`` (``foxglove.FrameTransforms``): ``map → lar_world → lar_platform,
  lar_aerostat`` (:func:`lar_sim_node.io.scene.rig_transforms`);
* ``/lar/scene`` (``foxglove.SceneUpdate``): tethers, leash, winches, platform, aerostat;
* ``/lar/location/platform`` and ``/lar/location/aerostat`` (``foxglove.LocationFix``):
  WGS84 fixes around the DRAO site for the Map panel.

Log times are sim time [ns]; the server also broadcasts sim time (``Time`` capability),
so Foxglove's clock is the run's. The ``Parameters`` capability forwards get/set requests
to a :class:`ParameterTarget` (the in-process controller manager, or the controller
node's ROS parameters); names are ``/lar_controller.<name>`` as foxglove_bridge spells
a node's parameters.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from typing import Any, Protocol

import numpy as np
from foxglove.websocket import ServerListener

from lar_msgs import topics as tp
from lar_sim_node.io import scene as sc
from lar_sim_node.io.live.ros2msg import ros2msg_schema

__all__ = ["DEFAULT_HOST", "DEFAULT_PORT", "LIVE_TOPICS", "PARAM_PREFIX", "SCENE_TOPICS",
           "LiveServer", "ParameterTarget"]

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765
PARAM_PREFIX = "/lar_controller."
TF_TOPIC = "/tf"
SCENE_TOPIC = "/lar/scene"
LOCATION_PLATFORM = "/lar/location/platform"
LOCATION_AEROSTAT = "/lar/location/aerostat"
SCENE_TOPICS = (TF_TOPIC, SCENE_TOPIC, LOCATION_PLATFORM, LOCATION_AEROSTAT)

#: Graph topics the live view offers as channels. Not offered: the handshake, the
#: diagnostics, the graph's internal GPS transport ``/lar/truth/batch`` (the same samples
#: as the per-sample truth pose channels, which the graph's bridge rebuilds from it), the
#: single-instant ``/lar/winch/joint_states`` (the same samples as ``/lar/winch/state``)
#: and the truth twists (no layout panel uses them; in the graph they would cost the
#: bridge 200 DDS messages and the plant 200 publications per sim second: the batch
#: carries no velocities).
LIVE_TOPICS: dict[str, str] = {t.name: t.msg_type for t in tp.TOPICS
                               if t.name not in (tp.DIAGNOSTICS, tp.GRAPH_READY,
                                                 tp.GRAPH_START, tp.TRUTH_BATCH,
                                                 tp.JOINT_STATES, tp.TRUTH_PLATFORM_TWIST,
                                                 tp.TRUTH_AEROSTAT_TWIST)}

_log = logging.getLogger(__name__)


class ParameterTarget(Protocol):
    """Where the live view's parameter requests go (names without the prefix)."""

    def get(self, names: Sequence[str]) -> dict[str, object]:
        """Current values of ``names`` (all exposed parameters when empty)."""
        ...

    def set(self, values: Mapping[str, object]) -> dict[str, object]:
        """Apply ``values`` (all or none); return the values now in force. Raises a
        ``ValueError`` (or the target's error) naming a refused value."""
        ...


def _native(v: object) -> object:
    if isinstance(v, np.ndarray):
        return [float(x) for x in v.ravel()]
    if isinstance(v, (list, tuple)):
        return [float(x) if isinstance(x, (int, float)) and not isinstance(x, bool) else x
                for x in v]
    if isinstance(v, np.generic):
        return v.item()
    return v


class _Listener(ServerListener):
    """foxglove-sdk server listener: parameter requests → :class:`ParameterTarget`."""

    def __init__(self, target: ParameterTarget | None) -> None:
        self.target = target

    def _params(self, values: Mapping[str, object]) -> list[Any]:
        import foxglove

        return [foxglove.Parameter(PARAM_PREFIX + k, value=_native(v))  # type: ignore[arg-type]
                for k, v in values.items()]

    def on_get_parameters(self, client: Any, param_names: list[str],
                          request_id: str | None = None) -> list[Any]:
        if self.target is None:
            return []
        names = [n[len(PARAM_PREFIX):] for n in param_names if n.startswith(PARAM_PREFIX)]
        if param_names and not names:
            return []
        try:
            return self._params(self.target.get(names))
        except Exception as exc:  # a failed lookup must not kill the server thread
            _log.warning("live view: get parameters failed: %s", exc)
            return []

    def on_set_parameters(self, client: Any, parameters: list[Any],
                          request_id: str | None = None) -> list[Any]:
        if self.target is None:
            return []
        values = {p.name[len(PARAM_PREFIX):]: p.get_value() for p in parameters
                  if p.name.startswith(PARAM_PREFIX)}
        try:
            now = self.target.set(values)
        except Exception as exc:  # refused: report the values in force
            _log.warning("live view: set parameters refused: %s", exc)
            now = self.target.get(list(values))
        return self._params(now)


class LiveServer:
    """A Foxglove WebSocket server with the rig's channels.

    Parameters
    ----------
    topics : mapping  Topic → ``"pkg/msg/Type"`` of the graph topics forwarded as CDR.
    winches : (n, 3) [m]  Winch positions (drawn every scene update).
    target : ParameterTarget, optional  Parameter requests' destination.
    host, port : where to listen (127.0.0.1:8765; port 0 picks a free one).
    """

    def __init__(self, topics: Mapping[str, str], winches: np.ndarray, *,
                 target: ParameterTarget | None = None, host: str = DEFAULT_HOST,
                 port: int = DEFAULT_PORT, name: str = "lar") -> None:
        import foxglove
        from foxglove.channels import FrameTransformsChannel, LocationFixChannel, SceneUpdateChannel
        from foxglove.websocket import Capability

        self.ctx = foxglove.Context()
        self.winches = np.asarray(winches, dtype=float)
        self.channels = {
            t: foxglove.Channel(t, message_encoding="cdr", context=self.ctx,
                                schema=foxglove.Schema(name=m, encoding="ros2msg",
                                                       data=ros2msg_schema(m)))
            for t, m in topics.items()}
        self.tf = FrameTransformsChannel(TF_TOPIC, context=self.ctx)
        self.scene_channel = SceneUpdateChannel(SCENE_TOPIC, context=self.ctx)
        self.loc = {LOCATION_PLATFORM: LocationFixChannel(LOCATION_PLATFORM, context=self.ctx),
                    LOCATION_AEROSTAT: LocationFixChannel(LOCATION_AEROSTAT, context=self.ctx)}
        self.listener = _Listener(target)
        self.server = foxglove.start_server(
            name=name, host=host, port=port, context=self.ctx,
            capabilities=[Capability.Parameters, Capability.Time],
            server_listener=self.listener)  # type: ignore[arg-type]

    @property
    def port(self) -> int:
        """The port the server listens on."""
        return int(self.server.port)

    def log_cdr(self, topic: str, data: bytes, t_ns: int) -> None:
        """Forward one serialized message of a graph topic (log time ``t_ns`` sim ns)."""
        ch = self.channels.get(topic)
        if ch is not None:
            ch.log(data, log_time=t_ns)

    def broadcast_time(self, t_ns: int) -> None:
        """Tell the clients the sim time [ns]."""
        self.server.broadcast_time(t_ns)

    def publish_parameters(self, values: Mapping[str, object]) -> None:
        """Push parameter values to subscribed clients (e.g. after a change from ROS)."""
        self.server.publish_parameter_values(self.listener._params(values))

    def log_scene(self, t_ns: int, platform: np.ndarray, *, tethers: list[np.ndarray],
                  leash: np.ndarray | None, aerostat: np.ndarray | None,
                  aerostat_euler: np.ndarray | None) -> None:
        """Log ``/tf``, ``/lar/scene`` and the location fixes of one instant."""
        from lar_sim_node.io.live import foxglove_msgs as fm

        if self.tf.has_sinks():  # nothing is built for a channel nobody subscribes to
            self.tf.log(fm.frame_transforms(
                sc.rig_transforms(platform, aerostat, aerostat_euler), t_ns), log_time=t_ns)
        if self.scene_channel.has_sinks():
            rig = sc.rig_scene(self.winches, tethers, platform, leash=leash,
                               aerostat=aerostat, aerostat_euler=aerostat_euler)
            self.scene_channel.log(fm.scene_update(rig, t_ns), log_time=t_ns)
        for topic, p in ((LOCATION_PLATFORM, platform), (LOCATION_AEROSTAT, aerostat)):
            if p is not None and np.all(np.isfinite(p)) and self.loc[topic].has_sinks():
                self.loc[topic].log(fm.location_fix(p, t_ns, topic.rsplit("/", 1)[-1]),
                                    log_time=t_ns)

    def close(self) -> None:
        """Stop the server (clients are disconnected)."""
        self.server.stop()
