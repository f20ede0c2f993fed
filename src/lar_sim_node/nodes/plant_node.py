"""Plant node: the rig's physics at 1 kHz; owns ``/clock``.

Thin shell over :class:`~lar_sim_node.sim.plant_stepper.PlantStepper`: consumes the
drive batches; publishes the truth (100 Hz), the load cells, the eq. 4.2 leash force and
the anemometer (control rate) and ``/clock``. ``clock`` = ``lockstep``: one control
period per drive batch (reproduces :func:`lar_sim_node.sim.loop.run_in_process`);
``realtime``: wall-paced windows of ``realtime_window_s`` (10 ms), lateness measured,
under ``SCHED_FIFO`` ``realtime_priority`` (default 20, 0 = off) on the last CPU when
permitted (:mod:`lar_sim_node.sim.realtime`); drive samples older than the watchdog
time are reported (``plant: drive samples``). The GPS gets each window's truth as one
batch; the per-sample truth, twist and wind topics go out while someone subscribes.
The histories go into ``run_dir`` in parts while it runs (``plant.parts/``,
:mod:`lar_sim_node.sim.chunks`); at the end the last part and ``plant_timing.json``, exit 0.
"""

from __future__ import annotations

import contextlib
import time
from typing import Any

from lar_msgs import convert as cv
from lar_msgs import topics as tp
from lar_msgs.inbox import ClockMode
from lar_msgs.ros.node import LarNode, run_node
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.nodes.plant_topics import publish_sensors, publish_truth
from lar_sim_node.plant import PlantOutputs
from lar_sim_node.sim.plant_stepper import PlantStepper
from lar_sim_node.sim.realtime import DEFAULT_PRIORITY, setup_realtime, wait_until

__all__ = ["PlantNode", "main"]


class PlantNode(LarNode):
    """The plant process (see module docstring for the parameters' meaning)."""
    def __init__(self) -> None:
        super().__init__("plant")
        p = self.declare_parameter
        self.sc = load_scenario(str(p("scenario", "symmetric").value),
                                [o for o in p("overrides", [""]).value if o])
        seed, duration = int(p("seed", -1).value), float(p("duration", 0.0).value)
        self.clock = self.declare_clock()
        self.run_dir = str(p("run_dir", "").value)
        self.window_s, self.rt_priority = (float(p("realtime_window_s", 0.01).value),
                                           int(p("realtime_priority", DEFAULT_PRIORITY).value))
        self.seed = self.sc.simulation.seed if seed < 0 else seed
        self.core = PlantStepper(self.sc, self.seed, duration if duration > 0 else None,
                                 self.run_dir or None)  # histories streamed into run_dir
        self.done = False
        for name in (tp.CLOCK, tp.TRUTH_BATCH, tp.TRUTH_PLATFORM, tp.TRUTH_AEROSTAT,
                     tp.TRUTH_PLATFORM_TWIST, tp.TRUTH_AEROSTAT_TWIST, tp.LOAD_CELLS,
                     tp.LEASH_FORCE, tp.WIND_PLATFORM):
            self.pub(name)
        self.door.expect.n_winches = self.sc.geometry.n_tethers  # drive batches: (k, n)
        self.sub(tp.WINCH_STATE, self._on_winch)
        self.get_logger().info(f"scenario {self.sc.name}, seed {self.seed}, {self.core.T} s, "
                               f"clock {self.clock.value}")

    def on_start(self) -> None:
        self.core.wall0 = time.perf_counter()
        self._pubs[tp.CLOCK].publish(cv.clock_to_msg(0.0))
        if self.clock is ClockMode.LOCKSTEP:
            self._advance()

    def _on_winch(self, msg: Any) -> None:
        b = cv.winch_state_from_msg(msg)
        self.core.drive_batch(b.t0, b.payout, b.payout_rate)
        if self.clock is ClockMode.LOCKSTEP and self.started:
            self._advance()

    def _advance(self) -> None:  # lockstep: every window whose drive samples are in
        for out in self.core.windows() if not self.done else ():  # /clock first: the
            # controller's reply to the window's outputs must follow it (its log time)
            self._pubs[tp.CLOCK].publish(cv.clock_to_msg(float(out.t[-1])))
            publish_truth(self._pubs, out, list(self.core.truth_rows(out)))
            publish_sensors(self._pubs, out, len(out.t) - 1)
            self._slack(out)
        if self.core.finished:
            self._finish()

    def spin(self, executor: Any) -> None:
        """Spin; in realtime mode run the wall-paced loop once started."""
        while not self.done:
            executor.spin_once(timeout_sec=0.05)
            if self.started and self.clock is ClockMode.REALTIME:
                rt = setup_realtime(self.rt_priority, cpu=-1)
                self.core.realtime_setup = rt.as_dict()
                (self.get_logger().warning if rt.notice else self.get_logger().info)(rt.line())
                self.core.run_realtime(self.window_s, lambda t: wait_until(
                    t, lambda s: executor.spin_once(timeout_sec=s)), self._publish_window,
                    lambda: self.done)
                self._finish()

    def _publish_window(self, out: PlantOutputs, k: int, n: int) -> None:
        """Realtime: the late-step report (once per sim second) and the window's rows."""
        if (k + n) % 1000 == 0 and (late := self.core.lateness.report()) is not None:
            self.diag(float(out.t[-1]), cv.DiagLevel.WARN, "late steps",
                      f"{100 * late[0]:.1f} % of the last second's steps late, worst "
                      f"{late[1] * 1e3:.2f} ms", (("fraction", f"{late[0]:.4f}"),))
        for e in self.core.take_events():  # drive-sample starvation (plant_stepper)
            self.diag(e.t, cv.DiagLevel(int(e.level)), e.name, e.message, e.values)
        marks = list(self.core.realtime_marks(k, n))
        publish_truth(self._pubs, out, [i for i, truth, _ in marks if truth])
        for i, truth, sensors in marks:
            if truth:
                self._pubs[tp.CLOCK].publish(cv.clock_to_msg(float(out.t[i])))
            if sensors:
                publish_sensors(self._pubs, out, i)
        self._slack(out)

    def _slack(self, out: PlantOutputs) -> None:
        if (slack := self.core.first_slack(out)) is not None:
            self.diag(slack[0], cv.DiagLevel.WARN, "slack", f"{slack[1]} slack tether "
                      "elements", (("t_s", f"{slack[0]:.3f}"),))

    def close(self) -> None:  # stopped before the end (SIGINT): keep what was simulated
        if not self.done and self.core.steps:
            self._finish()

    def _finish(self) -> None:
        if self.done:
            return
        wall = time.perf_counter() - self.core.wall0
        self.done = True
        if self.run_dir:
            self.core.save(self.run_dir, wall)
        # reliable topics: let every subscriber (the recorder) acknowledge the last
        # window before this process exits and its writers' histories are gone
        from rclpy.duration import Duration

        for pub in list(self.publishers):
            with contextlib.suppress(Exception):  # best effort on shutdown
                pub.wait_for_all_acked(Duration(seconds=2.0))
        self.get_logger().info(f"done at t = {self.core.plant.t:.3f} s")


def main(args: list[str] | None = None) -> int:
    """Console script ``lar-plant-node``."""
    return run_node(PlantNode, args)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
