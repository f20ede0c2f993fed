"""The plant's side of a graph run, without rclpy: windows, realtime rows, lateness, outputs.

The plant node (:mod:`lar_sim_node.nodes.plant_node`) receives drive batches and
publishes what :class:`PlantStepper` computes:

``lockstep``
    Window ``m`` (one control period, 100 plant steps) needs the 50 drive samples
    ``j = 50 m … 50 m + 49`` (sample 0 is the rest state, the winch's batch ``m`` starts
    at ``j = 50 m + 1``): an :class:`~lar_msgs.inbox.Inbox` tells when they are in;
    :meth:`PlantStepper.windows` then advances the plant exactly as
    :func:`lar_sim_node.sim.loop.run_in_process` does.
``realtime``
    :meth:`PlantStepper.realtime_rows` builds the rows of wall-paced windows from the
    newest samples received (extrapolated at their speed when late) and
    :class:`Lateness` measures each step's lateness (the wall time its output was ready
    minus its deadline ``t0_wall + t_{k+1}``).

    Drive-sample starvation: when the newest sample is more than the drives' watchdog
    time (``winch.watchdog_s``, 0.5 s) old — the drive node, the middleware or the door
    of this node held them back — the payout is no longer extrapolated at the sample's
    speed but follows :func:`~lar_sim_node.devices.winch.free_run`, what drives without
    new commands do (their watchdog ramps them to zero speed), so a stall of any length
    moves the payout by centimetres, not by the last speed times the stall. Each such
    spell is reported (:meth:`PlantStepper.take_events`: when it starts and when samples
    come again, with the payout step the plant then takes) and counted in
    :meth:`PlantStepper.timing` (``drive_sample_gaps``; ``drive_sample_age_max_s``: the
    oldest the newest sample got).
"""

from __future__ import annotations

import gc
import json
import math
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

from lar_msgs.inbox import Inbox
from lar_sim_node.devices.winch import drive_rows, free_run
from lar_sim_node.model.scenario import Scenario
from lar_sim_node.plant import Plant, PlantOutputs
from lar_sim_node.sim.chunks import StreamedHistory
from lar_sim_node.sim.loop import History, loop_timing
from lar_sim_node.sim.summary import Event, EventLevel

__all__ = ["Lateness", "PlantStepper"]


class Lateness:
    """Lateness of realtime plant steps [s], overall and since the last report.

    Memory stays bounded however long the run: the overall figures come from counts, the
    exact maximum and a histogram of the late steps (:data:`BINS_PER_DECADE` logarithmic
    bins from 0.1 µs to 100 s), so the 99th percentile is exact when it is 0 and
    otherwise the geometric centre of its bin (within 1.2 %), never above the maximum.
    """

    BINS_PER_DECADE = 100
    LO, DECADES = 1e-7, 9

    def __init__(self) -> None:
        self.n = self.n_late = 0
        self.max = 0.0
        self.hist = np.zeros(self.BINS_PER_DECADE * self.DECADES + 1, dtype=np.int64)
        self._window: list[np.ndarray] = []

    def add(self, finished: float, deadlines: np.ndarray) -> None:
        """Steps with these wall ``deadlines`` [s] were ready at wall time ``finished``."""
        late = np.maximum(0.0, finished - deadlines)
        self._window.append(late)
        pos = late[late > 0.0]
        self.n += late.size
        if pos.size:
            self.n_late += pos.size
            self.max = max(self.max, float(pos.max()))
            np.add.at(self.hist, self._bin(pos), 1)

    def _bin(self, x: np.ndarray) -> np.ndarray:
        b = np.floor(np.log10(np.maximum(x, self.LO) / self.LO) * self.BINS_PER_DECADE)
        return np.minimum(b.astype(np.int64), self.hist.size - 1)

    def _quantile(self, q: float) -> float:
        """The ``q`` quantile [s] of every step's lateness (zeros included)."""
        rank = q * (self.n - 1)
        zeros = self.n - self.n_late
        if rank < zeros:
            return 0.0
        i = int(np.searchsorted(np.cumsum(self.hist), rank - zeros, side="right"))
        centre = self.LO * 10.0 ** ((i + 0.5) / self.BINS_PER_DECADE)
        return min(centre, self.max)

    def report(self) -> tuple[float, float] | None:
        """``(fraction late, worst [s])`` since the last report, None if nothing was late."""
        lat = np.concatenate(self._window) if self._window else np.zeros(0)
        self._window = []
        if lat.size and lat.max() > 0.0:
            return float(np.mean(lat > 0.0)), float(lat.max())
        return None

    def stats(self) -> dict[str, float]:
        """``late_steps_fraction``, ``step_lateness_p99_ms`` (and ``_max_ms`` if measured)."""
        if not self.n:
            return {"late_steps_fraction": 0.0, "step_lateness_p99_ms": 0.0}
        return {"late_steps_fraction": self.n_late / self.n,
                "step_lateness_p99_ms": self._quantile(0.99) * 1e3,
                "step_lateness_max_ms": self.max * 1e3}


class PlantStepper:
    """The plant of a graph run and the drive samples it steps with.

    Parameters
    ----------
    scenario : Scenario
    seed : int  Run seed.
    duration : float | None  Simulated time [s] (default: the scenario's).
    run_dir : path, optional  Run folder: the rows are streamed into it in parts
        (:class:`~lar_sim_node.sim.chunks.StreamedHistory`); without one they stay in RAM.
    """

    def __init__(self, scenario: Scenario, seed: int, duration: float | None = None,
                 run_dir: str | Path | None = None) -> None:
        self.tm = loop_timing(scenario, duration)
        self.T = self.tm.n_periods / self.tm.control_rate_hz
        self.plant = Plant(scenario, seed=seed, duration=self.T)
        self.n = self.plant.n_tethers
        # a zero-step advance compiles (or loads) the kernel before the node reports ready,
        # so a cold numba cache does not count against rtf or realtime lateness
        self.plant.advance(np.zeros((0, self.n)), np.zeros((0, self.n)))
        self.h = 1.0 / scenario.winch.rate_hz
        tpp = self.tm.ticks_per_period
        self.inbox = Inbox(lambda m: {"drive": range(m * tpp, (m + 1) * tpp)})
        self.inbox.put("drive", 0, (np.zeros(self.n), np.zeros(self.n)))
        self.history = History() if not run_dir else StreamedHistory(run_dir)
        self.lateness = Lateness()
        self.wall0 = 0.0  # wall time of the start [s] (perf_counter)
        #: realtime: what was in effect (:meth:`lar_sim_node.sim.realtime.RealtimeSetup.as_dict`)
        self.realtime_setup: dict[str, object] | None = None
        self._slack_reported = False
        self.winch = scenario.winch
        self.gaps, self.age_max = 0, 0.0  # starvation spells; oldest newest sample [s]
        self._gap: tuple[int, float] | None = None  # (newest sample, longest age) in a spell
        self._prev: tuple[np.ndarray, np.ndarray] | None = None  # the last row (pay, rate)
        self._events: list[Event] = []

    # ------------------------------------------------------------ inputs
    def drive_batch(self, t0: float, payout: np.ndarray, payout_rate: np.ndarray) -> None:
        """File a drive batch whose first sample is at ``t0`` [s] (rows: samples)."""
        self.inbox.extend("drive", round(t0 / self.h), zip(payout, payout_rate, strict=True))

    @property
    def finished(self) -> bool:
        """True once every lockstep window of the run was stepped."""
        return self.inbox.window >= self.tm.n_periods

    @property
    def steps(self) -> int:
        """Plant steps recorded so far."""
        return self.history.rows

    # ------------------------------------------------------------ lockstep
    def windows(self) -> Iterator[PlantOutputs]:
        """Advance every window whose drive samples are in; yield each window's outputs."""
        while not self.finished and self.inbox.ready():
            samples = self.inbox.take()["drive"]
            u = np.array([s[0] for s in samples])
            ud = np.array([s[1] for s in samples])
            rows = drive_rows(u, ud, self.tm.steps_per_tick, self.tm.dt)
            out = self.plant.advance(*rows)
            self.history.plant(out, *rows)
            yield out

    def truth_rows(self, out: PlantOutputs) -> range:
        """Rows of a lockstep window published as truth (100 Hz)."""
        return range(self.tm.truth_every - 1, len(out.t), self.tm.truth_every)

    # ------------------------------------------------------------ realtime
    def realtime_rows(self, k0: int, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Payout [m] and rate [m/s] rows of steps ``k0 … k0 + n - 1`` from the newest
        drive sample at or before each step: extrapolated at its rate, for at most the
        watchdog time, then as drives without commands (module docstring)."""
        spt, dt = self.tm.steps_per_tick, self.tm.dt
        pay, rate = np.empty((n, self.n)), np.empty((n, self.n))
        box = self.inbox
        newest = box.newest("drive")
        assert newest is not None  # the rest sample 0 or a newer one is always kept
        for i in range(n):
            k = k0 + i
            j = min(k // spt, newest)
            while not box.has("drive", j):
                j = j - 1 if j > 0 else newest
            u, ud = box.get("drive", j)
            age = k * dt - j * self.h
            self.age_max = max(self.age_max, age)
            if age > self.winch.watchdog_s:
                self._starved(k, j, age)
                pay[i], rate[i] = free_run(u, ud, age, self.winch)
            else:
                pay[i], rate[i] = u + ud * age, ud
                if self._gap is not None:
                    self._fed(k, pay[i])
            self._prev = pay[i], rate[i]
        return pay, rate

    def _starved(self, k: int, j: int, age: float) -> None:
        """Step ``k`` has no drive sample newer than ``j``, ``age`` [s] old."""
        if self._gap is not None:
            self._gap = (self._gap[0], max(self._gap[1], age))
            return
        self._gap, self.gaps = (j, age), self.gaps + 1
        t, tj = k * self.tm.dt, j * self.h
        self._events.append(Event(
            t, EventLevel.WARN, "drive samples",
            f"no drive sample newer than t = {tj:.3f} s at t = {t:.3f} s (more than the "
            f"drives' {self.winch.watchdog_s:g} s watchdog): the payout follows drives "
            "without commands (ramped to zero speed) until samples come again",
            (("newest_sample_s", f"{tj:.3f}"), ("t_s", f"{t:.3f}"))))

    def _fed(self, k: int, pay: np.ndarray) -> None:
        """Samples came again at step ``k``: report the spell and the payout step."""
        assert self._gap is not None and self._prev is not None
        (j0, longest), self._gap = self._gap, None
        jump = float(np.max(np.abs(pay - (self._prev[0] + self._prev[1] * self.tm.dt))))
        t = k * self.tm.dt
        self._events.append(Event(
            t, EventLevel.WARN, "drive samples",
            f"drive samples again at t = {t:.3f} s after a gap (newest sample up to "
            f"{longest:.3f} s old); the payout stepped by up to {jump * 1e3:.1f} mm to the "
            "drives' own", (("gap_s", f"{longest:.3f}"), ("payout_step_m", f"{jump:.4f}"),
                            ("since_s", f"{j0 * self.h:.3f}"))))

    def take_events(self) -> list[Event]:
        """The drive-sample events since the last call (the node publishes them)."""
        out, self._events = self._events, []
        return out

    def realtime_advance(self, k0: int, n: int) -> tuple[PlantOutputs, np.ndarray, np.ndarray]:
        """Advance ``n`` steps from step ``k0`` on :meth:`realtime_rows`; drop old samples."""
        rows = self.realtime_rows(k0, n)
        out = self.plant.advance(*rows)
        self.history.plant(out, *rows)
        keep = (k0 + n) // self.tm.steps_per_tick - 2
        for j in self.inbox.keys("drive"):
            if j < keep and len(self.inbox) > 1:
                self.inbox.pop("drive", j)
        return out, *rows

    def run_realtime(self, window_s: float, wait_until: Callable[[float], None],
                     on_window: Callable[[PlantOutputs, int, int], None],
                     stop: Callable[[], bool]) -> None:
        """The wall-paced loop: windows of ``window_s`` [s], each started at its wall
        deadline (``wait_until(t_wall)`` spins until then), then ``on_window(out, k0, n)``.

        The garbage collector is frozen and disabled while it runs (young-generation
        collections only in the slack before a window), so a collection never makes a
        step late.
        """
        tm = self.tm
        W, N = max(1, round(window_s / tm.dt)), tm.n_periods * tm.steps_per_period
        streamed = self.history if isinstance(self.history, StreamedHistory) else None
        if streamed is not None:  # parts written after a window's outputs, in its slack
            streamed.deferred = True
        gc.collect()
        gc.freeze()  # the start-up objects are never collected again
        gc.disable()
        try:
            self.wall0 = wall0 = time.perf_counter()
            k = 0
            while k < N and not stop():
                sched = wall0 + k * tm.dt
                if sched - time.perf_counter() > 0.003:
                    gc.collect(0)
                wait_until(sched)
                n = min(W, N - k)
                out, *_ = self.realtime_advance(k, n)
                self.lateness.add(time.perf_counter(), wall0 + (k + 1 + np.arange(n)) * tm.dt)
                on_window(out, k, n)
                if streamed is not None:
                    streamed.flush_due()
                k += n
        finally:
            gc.enable()

    def realtime_marks(self, k0: int, n: int) -> Iterator[tuple[int, bool, bool]]:
        """``(row, truth?, sensors?)`` of the rows of steps ``k0 …`` that publish."""
        for i in range(n):
            k = k0 + i + 1  # steps completed at the end of row i
            truth, sensors = k % self.tm.truth_every == 0, k % self.tm.steps_per_period == 0
            if truth or sensors:
                yield i, truth, sensors

    # ------------------------------------------------------------ outputs
    def first_slack(self, out: PlantOutputs) -> tuple[float, int] | None:
        """``(t [s], slack elements)`` the first time a window has a slack tether."""
        if self._slack_reported or int(out.slack.max()) <= 0:
            return None
        self._slack_reported = True
        i = int(np.argmax(out.slack > 0))
        return float(out.t[i]), int(out.slack.max())

    def timing(self, wall: float) -> dict[str, object]:
        """Wall-clock figures of the run: rtf, wall and sim time, late steps, drive-sample
        starvation spells and the oldest a step's drive sample was (and, in realtime, the
        scheduling that was in effect under ``"realtime"``)."""
        sim = self.steps * self.tm.dt
        out: dict[str, object] = {"rtf": sim / wall if wall > 0 else math.inf,
                                  "wall_time_s": wall, "sim_time_s": sim,
                                  **self.lateness.stats(), "drive_sample_gaps": self.gaps,
                                  "drive_sample_age_max_s": self.age_max}
        if self.realtime_setup is not None:
            out["realtime"] = self.realtime_setup
        return out

    def save(self, run_dir: str | Path, wall: float) -> None:
        """Write the histories (the last part of a streamed history, else ``plant.npz``
        with ``lar_sim_version``) and ``plant_timing.json`` into ``run_dir``."""
        from lar_sim_node import version

        d = Path(run_dir)
        d.mkdir(parents=True, exist_ok=True)
        if isinstance(self.history, StreamedHistory):
            self.history.flush()
        else:
            np.savez(d / "plant.npz", **self.history.histories(),
                     lar_sim_version=np.array(version()))
        timing = {**self.timing(wall), "lar_sim_version": version()}
        (d / "plant_timing.json").write_text(json.dumps(timing, indent=1))
