"""Plant node: the rig's physics at 1 kHz; owns ``/clock``.

Publishes the truth (100 Hz), the load cells, the eq. 4.2 leash force and the anemometer
(at the control rate) and ``/clock``; consumes the winch drive batches. Thin shell over
:class:`~lar_sim_node.plant.Plant`, :mod:`~lar_sim_node.devices.sensors` and
:func:`~lar_sim_node.winch.drive_rows`.

Time modes (parameter ``clock``):

``lockstep``
    Advances one control period (100 steps) each time the drive batch for that period
    arrives (a stamped message, not a sim-time timer), then publishes the window's
    truth, the sensors at its end and ``/clock``. Reproduces
    :func:`lar_sim_node.loop.run_in_process` exactly.
``realtime``
    Wall-clock paced windows of ``realtime_window_s`` (10 ms, the truth period) using
    the newest drive samples received (extrapolated at their speed when late); measures
    each step's lateness: the wall time its output was ready minus its deadline
    ``t0_wall + t_{k+1}``. Optional ``realtime_priority`` (SCHED_FIFO); the garbage
    collector runs only in the slack between windows.

At the end it writes ``plant.npz`` (histories) and ``plant_timing.json`` into
``run_dir`` and exits with status 0.
"""

from __future__ import annotations

import contextlib
import gc
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from lar_msgs import convert as cv
from lar_msgs import topics as tp
from lar_msgs.ros.node import apply_realtime_priority
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.devices.sensors import sample_sensors
from lar_sim_node.devices.winch import drive_rows
from lar_sim_node.plant import Plant, PlantOutputs
from lar_sim_node.ros.node import LarNode
from lar_sim_node.ros.run import run_node
from lar_sim_node.sim.loop import History, loop_timing

__all__ = ["PlantNode", "main"]


class PlantNode(LarNode):
    """The plant process (see module docstring for the parameters' meaning)."""

    def __init__(self) -> None:
        super().__init__("plant")
        p = self.declare_parameter
        path = str(p("scenario", "symmetric").value)
        overrides = list(p("overrides", [""]).value)
        seed = int(p("seed", -1).value)
        duration = float(p("duration", 0.0).value)
        self.mode = str(p("clock", "lockstep").value)
        self.run_dir = str(p("run_dir", "").value)
        self.window_s = float(p("realtime_window_s", 0.01).value)
        self.rt_priority = int(p("realtime_priority", 0).value)
        self.sc = load_scenario(path, [o for o in overrides if o])
        self.seed = self.sc.simulation.seed if seed < 0 else seed
        self.tm = loop_timing(self.sc, duration if duration > 0 else None)
        self.T = self.tm.n_periods / self.tm.control_rate_hz
        self.plant = Plant(self.sc, seed=self.seed, duration=self.T)
        self.n = self.plant.n_tethers
        # a zero-step advance compiles (or loads) the kernel before the node reports ready,
        # so a cold numba cache does not count against rtf or realtime lateness
        self.plant.advance(np.zeros((0, self.n)), np.zeros((0, self.n)))
        self.h = 1.0 / self.sc.winch.rate_hz
        self.samples: dict[int, tuple[np.ndarray, np.ndarray]] = {0: (np.zeros(self.n),
                                                                      np.zeros(self.n))}
        self.m = 0
        self.history = History()
        self.lateness: list[np.ndarray] = []
        self._late_window: list[np.ndarray] = []
        self.done = False
        self.exit_code = 0
        self._wall0 = 0.0
        self._wall_end = 0.0
        self._slack_reported = False
        for name in (tp.CLOCK, tp.TRUTH_PLATFORM, tp.TRUTH_AEROSTAT, tp.TRUTH_PLATFORM_TWIST,
                     tp.TRUTH_AEROSTAT_TWIST, tp.LOAD_CELLS, tp.LEASH_FORCE, tp.WIND_PLATFORM):
            self.pub(name)
        self.sub(tp.WINCH_STATE, self._on_winch)
        self.get_logger().info(f"scenario {self.sc.name}, seed {self.seed}, {self.T} s, "
                               f"clock {self.mode}")

    # ------------------------------------------------------------ callbacks
    def on_start(self) -> None:
        self._wall0 = time.perf_counter()
        self._pubs[tp.CLOCK].publish(cv.clock_to_msg(0.0))
        if self.mode == "lockstep":
            self._try_advance()

    def _on_winch(self, msg: Any) -> None:
        b = cv.winch_state_from_msg(msg)
        j0 = round(b.t0 / self.h)
        for i in range(b.n_samples):
            self.samples[j0 + i] = (b.payout[i], b.payout_rate[i])
        if self.mode == "lockstep" and self.started:
            self._try_advance()

    # ------------------------------------------------------------ lockstep
    def _try_advance(self) -> None:
        tpp = self.tm.ticks_per_period
        while not self.done and (self.m + 1) * tpp - 1 in self.samples:
            j0 = self.m * tpp
            u = np.array([self.samples[j][0] for j in range(j0, j0 + tpp)])
            ud = np.array([self.samples[j][1] for j in range(j0, j0 + tpp)])
            rows = drive_rows(u, ud, self.tm.steps_per_tick, self.tm.dt)
            out = self.plant.advance(*rows)
            self._publish(out, *rows)
            for j in range(j0, j0 + tpp):
                self.samples.pop(j, None)
            self.m += 1
            if self.m >= self.tm.n_periods:
                self._finish()

    # ------------------------------------------------------------ realtime
    def spin(self, executor: Any) -> None:
        """Spin; in realtime mode run the wall-paced loop once started."""
        while not self.done:
            executor.spin_once(timeout_sec=0.05)
            if self.started and self.mode == "realtime":
                self._realtime(executor)

    def _rows_realtime(self, k0: int, n: int) -> tuple[np.ndarray, np.ndarray]:
        spt, dt = self.tm.steps_per_tick, self.tm.dt
        pay, rate = np.empty((n, self.n)), np.empty((n, self.n))
        newest = max(self.samples)
        for i in range(n):
            k = k0 + i
            j = min(k // spt, newest)
            while j not in self.samples:
                j = j - 1 if j > 0 else newest  # newest is always kept
            u, ud = self.samples[j]
            pay[i] = u + ud * (k * dt - j * self.h)
            rate[i] = ud
        return pay, rate

    def _realtime(self, executor: Any) -> None:
        apply_realtime_priority(self, self.rt_priority)
        gc.collect()
        gc.freeze()  # the start-up objects are never collected again
        gc.disable()  # collections run in the slack between windows instead
        try:
            self._realtime_loop(executor)
        finally:
            gc.enable()

    def _realtime_loop(self, executor: Any) -> None:
        dt = self.tm.dt
        W = max(1, round(self.window_s / dt))
        N = self.tm.n_periods * self.tm.steps_per_period
        self._wall0 = wall0 = time.perf_counter()
        k = 0
        while k < N and not self.done:
            sched = wall0 + k * dt
            if sched - time.perf_counter() > 0.003:
                gc.collect(0)
            while (now := time.perf_counter()) < sched:
                executor.spin_once(timeout_sec=sched - now)
            n = min(W, N - k)
            rows = self._rows_realtime(k, n)
            out = self.plant.advance(*rows)
            finished = time.perf_counter()
            deadlines = wall0 + (k + 1 + np.arange(n)) * dt
            late = np.maximum(0.0, finished - deadlines)
            self.lateness.append(late)
            self._late_window.append(late)
            if (k + n) % 1000 == 0:  # once per simulated second
                self._report_late(float(out.t[-1]))
            self._publish_rt(out, *rows, k)
            keep = (k + n) // self.tm.steps_per_tick - 2
            for j in [j for j in self.samples if j < keep]:
                if len(self.samples) > 1:
                    del self.samples[j]
            k += n
        self._finish()

    def _report_late(self, t: float) -> None:
        lat = np.concatenate(self._late_window) if self._late_window else np.zeros(0)
        self._late_window = []
        if lat.size and lat.max() > 0.0:
            frac = float(np.mean(lat > 0.0))
            self.diag(t, cv.DiagLevel.WARN, "late steps",
                      f"{100 * frac:.1f} % of the last second's steps late, worst "
                      f"{lat.max() * 1e3:.2f} ms", (("fraction", f"{frac:.4f}"),))

    # ------------------------------------------------------------ output
    def _publish(self, out: PlantOutputs, pay: np.ndarray, rate: np.ndarray) -> None:
        """Record and publish a lockstep window (truth at 100 Hz, sensors at its end)."""
        self.history.plant(out, pay, rate)
        for i in range(self.tm.truth_every - 1, len(out.t), self.tm.truth_every):
            self._truth(out, i)
        self._sensors(out, len(out.t) - 1)
        self._pubs[tp.CLOCK].publish(cv.clock_to_msg(float(out.t[-1])))
        self._slack(out)

    def _publish_rt(self, out: PlantOutputs, pay: np.ndarray, rate: np.ndarray,
                    k0: int) -> None:
        self.history.plant(out, pay, rate)
        spp = self.tm.steps_per_period
        for i in range(len(out.t)):
            k = k0 + i + 1  # steps completed at the end of row i
            if k % self.tm.truth_every == 0:
                self._truth(out, i)
                self._pubs[tp.CLOCK].publish(cv.clock_to_msg(float(out.t[i])))
            if k % spp == 0:
                self._sensors(out, i)
        self._slack(out)

    def _truth(self, out: PlantOutputs, i: int) -> None:
        t = float(out.t[i])
        P = self._pubs
        P[tp.TRUTH_PLATFORM].publish(cv.pose_to_msg(t, out.platform_position[i]))
        P[tp.TRUTH_AEROSTAT].publish(cv.pose_to_msg(t, out.aerostat_position[i],
                                                    out.aerostat_euler[i]))
        if P[tp.TRUTH_PLATFORM_TWIST].get_subscription_count():  # the recorder's only
            P[tp.TRUTH_PLATFORM_TWIST].publish(cv.twist_to_msg(t, out.platform_velocity[i]))
            P[tp.TRUTH_AEROSTAT_TWIST].publish(cv.twist_to_msg(t, out.aerostat_velocity[i]))

    def _sensors(self, out: PlantOutputs, i: int) -> None:
        s = sample_sensors(out, i)
        P = self._pubs
        P[tp.LOAD_CELLS].publish(cv.load_cells_to_msg(s.t, s.tether_tension, s.leash_tension))
        P[tp.LEASH_FORCE].publish(cv.vector3_to_msg(s.t, s.leash_force))
        P[tp.WIND_PLATFORM].publish(cv.vector3_to_msg(s.t, s.wind))

    def _slack(self, out: PlantOutputs) -> None:
        if int(out.slack.max()) > 0 and not self._slack_reported:
            i = int(np.argmax(out.slack > 0))
            self._slack_reported = True
            self.diag(float(out.t[i]), cv.DiagLevel.WARN, "slack",
                      f"{int(out.slack.max())} slack tether elements",
                      (("t_s", f"{float(out.t[i]):.3f}"),))

    def timing(self) -> dict[str, float]:
        """Wall-clock figures of the run: rtf, late steps, lateness p99."""
        wall = (self._wall_end or time.perf_counter()) - self._wall0
        steps = sum(len(o) for o in self.history.parts["t"])
        sim = steps * self.tm.dt
        out = {"rtf": sim / wall if wall > 0 else float("inf"), "wall_time_s": wall,
               "sim_time_s": sim}
        if self.lateness:
            lat = np.concatenate(self.lateness)
            out["late_steps_fraction"] = float(np.mean(lat > 0.0))
            out["step_lateness_p99_ms"] = float(np.percentile(lat, 99) * 1e3)
            out["step_lateness_max_ms"] = float(lat.max() * 1e3)
        else:
            out["late_steps_fraction"] = 0.0
            out["step_lateness_p99_ms"] = 0.0
        return out

    def close(self) -> None:
        """Stopped before the end (SIGINT): keep what was simulated."""
        if not self.done and self.history.parts["t"]:
            self._finish()

    def _finish(self) -> None:
        if self.done:
            return
        self._wall_end = time.perf_counter()
        self.done = True
        if self.run_dir:
            d = Path(self.run_dir)
            d.mkdir(parents=True, exist_ok=True)
            np.savez(d / "plant.npz", **self.history.histories(self.n))
            timing = self.timing()
            (d / "plant_timing.json").write_text(json.dumps(timing, indent=1))
        # reliable topics: let every subscriber (the recorder) acknowledge the last
        # window before this process exits and its writers' histories are gone
        from rclpy.duration import Duration

        for pub in list(self.publishers):
            with contextlib.suppress(Exception):  # best effort on shutdown
                pub.wait_for_all_acked(Duration(seconds=2.0))
        self.get_logger().info(f"done at t = {self.plant.t:.3f} s")


def main(args: list[str] | None = None) -> int:
    """Console script ``lar-plant-node``."""
    return run_node(PlantNode, args)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
