"""``lar simulate --foxglove``: the in-process loop's periods as the graph's messages.

:class:`SimFeed` is the ``on_period`` callback of :func:`lar_sim_node.sim.loop.run_in_process`.
Per control period (0.1 s of sim time) it logs what the graph's nodes would publish, at
their rates and with their stamps (:mod:`lar_msgs.topics`): truth poses at 100 Hz (no
twists, as the graph's bridge); ``/clock`` at the window ends (as the lockstep plant);
load cells, leash force, wind, the command and the 50-sample winch batch at 10 Hz; the
GPS fixes as measured; then ``/tf``, the 3D scene (node positions of the lumped-mass
state) and the location fixes at 10 Hz. Nothing is serialized for a channel no client
subscribes to. ``pace`` > 0 holds the loop to that many sim seconds per wall second
(1 = real time), so that the view is live rather than a replay.
"""

from __future__ import annotations

import time

import numpy as np

from lar_msgs import topics as tp
from lar_sim_node.devices.sensors import sample_sensors
from lar_sim_node.io import scene as sc
from lar_sim_node.io.live import ros2msg as rm
from lar_sim_node.io.live.params import ManagerParameters
from lar_sim_node.io.live.server import LIVE_TOPICS, LiveServer
from lar_sim_node.sim.loop import PeriodView

__all__ = ["LIVE_TOPICS", "SimFeed"]


class SimFeed:
    """Observer of the in-process loop that streams it to a :class:`LiveServer`."""

    def __init__(self, server: LiveServer, *, pace: float = 0.0, truth_every: int = 10
                 ) -> None:
        self.server = server
        self.pace = float(pace)
        self.truth_every = int(truth_every)
        self.params: ManagerParameters | None = None
        self._wall0: float | None = None

    def _log(self, topic: str, t: float, make: object, *args: object, **kw: object) -> None:
        ch = self.server.channels.get(topic)
        if ch is not None and ch.has_sinks():
            ch.log(make(*args, **kw), log_time=rm.time_ns(t))  # type: ignore[operator]

    def __call__(self, v: PeriodView) -> None:
        if self.params is None:
            self.params = ManagerParameters(v.manager)
            self.params.pumping = True
            self.server.listener.target = self.params
            self.server.publish_parameters(self.params.get([]))  # panels opened before
        out, L = v.out, self._log
        for i in range(self.truth_every - 1, len(out.t), self.truth_every):
            t = float(out.t[i])
            L(tp.TRUTH_PLATFORM, t, rm.pose_cdr, t, out.platform_position[i])
            L(tp.TRUTH_AEROSTAT, t, rm.pose_cdr, t, out.aerostat_position[i],
              out.aerostat_euler[i])
        s = sample_sensors(out, len(out.t) - 1)
        n = s.tether_tension.size
        L(tp.LOAD_CELLS, s.t, rm.joint_state_cdr, s.t,
          [f"tether_{i + 1}" for i in range(n)] + ["leash"],
          effort=np.append(s.tether_tension, s.leash_tension))
        L(tp.LEASH_FORCE, s.t, rm.vector3_cdr, s.t, s.leash_force)
        L(tp.WIND_PLATFORM, s.t, rm.vector3_cdr, s.t, s.wind)
        if v.command is not None:
            L(tp.COMMANDS, v.t0, rm.commands_cdr, v.command)
        k = v.drive_payout.shape[0]
        L(tp.WINCH_STATE, v.t0, rm.joint_state_cdr, v.t0,
          [f"winch_{i + 1}" for i in range(n)] * k, position=v.drive_payout,
          velocity=v.drive_rate)
        for f in v.fixes:
            L(tp.GPS_PLATFORM, f.t, rm.point_cdr, f.t, f.platform)
            L(tp.GPS_AEROSTAT, f.t, rm.point_cdr, f.t, f.aerostat)
        t_end = float(out.t[-1])
        L(tp.CLOCK, t_end, rm.clock_cdr, t_end)  # as the lockstep plant: window boundaries
        a, eul = out.aerostat_position[-1], out.aerostat_euler[-1]
        plant = v.plant
        tethers, leash = sc.tether_polylines(plant.system, plant.state,  # type: ignore[attr-defined]
                                             a)
        ns = rm.time_ns(t_end)
        self.server.log_scene(ns, out.platform_position[-1], tethers=tethers, leash=leash,
                              aerostat=a, aerostat_euler=eul)
        self.server.broadcast_time(ns)
        self.params.pump()
        self._hold(t_end)

    def _hold(self, t: float) -> None:
        if self.pace <= 0.0:
            return
        now = time.perf_counter()
        if self._wall0 is None:
            self._wall0 = now - t / self.pace
        delay = self._wall0 + t / self.pace - now
        if delay > 0:
            time.sleep(delay)

    def finish(self) -> None:
        """The loop ended: parameter requests are applied directly from now on."""
        if self.params is not None:
            self.params.pumping = False
            self.params.pump()
