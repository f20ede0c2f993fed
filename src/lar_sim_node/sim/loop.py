"""The in-process multi-rate loop: the same composition as the ROS 2 graph, in one process.

Rates and ordering (shared with ``lar run --clock lockstep``; the graph reproduces this
loop message for message):

* plant: 1 kHz (``scenario.simulation.dt``), advanced one control period (100 steps) at
  a time with :meth:`Plant.advance`;
* winch drives: 500 Hz (:class:`~lar_sim_node.devices.winch.WinchBank`). Drive sample ``j`` is
  held over the two plant steps that start inside its tick
  (:func:`~lar_sim_node.devices.winch.drive_rows`);
* GPS: 10 Hz fixes measured at ``t_m = m / 10`` s, released ``gps_latency`` later (the
  truth is sampled at 100 Hz, so the latency counts in 10 ms); the controller at ``t_m``
  uses the newest released fix, measured ``fix_lag`` earlier; ticks before the first fix
  command zero speed without running the controller;
* controller: 10 Hz at the same instants ``t_m`` (m ≥ 1), from the GPS fix, the encoder
  payout (drive sample at ``t_m`` plus encoder noise), the load cells and the eq. 4.2
  leash force at ``t_m``. Its command applies from the next drive tick, ``t_m + 2 ms``.
  Before the first tick (``t < 0.1`` s) the drives hold zero speed (the PX4-style
  freewheel: the plant runs before the controller's first reply).

Random streams (:mod:`lar_sim_node.seeds`): ``SeedSequence(seed).spawn(...)`` in the
fixed order wind, gps, payout, …; the plant draws the wind, the GPS emulator the
``gps`` stream (six normals per fix) and the encoder noise the ``payout`` stream
(n normals per control tick). The graph nodes use the same streams.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

import numpy as np

from lar_controller.interface import ControllerContext
from lar_controller.manager import ControllerManager, ControlLog
from lar_sim_node.devices.gps import GpsEmulator, GpsFix, fix_lag
from lar_sim_node.devices.sensors import sample_sensors
from lar_sim_node.devices.winch import WinchBank, drive_rows
from lar_sim_node.errors import LarConfigError
from lar_sim_node.model.scenario import Scenario
from lar_sim_node.seeds import rng_for
from lar_sim_node.sim.summary import Event, EventLevel

if TYPE_CHECKING:
    from lar_sim_node.plant import PlantOutputs

__all__ = ["History", "LoopObserver", "LoopTiming", "PeriodView", "RunResult",
           "controller_context",
           "controller_params", "loop_timing", "run_in_process"]

#: Controller keys of a scenario that are settings of the loop, not controller parameters.
LOOP_KEYS = ("name", "rate_hz")

#: Controller rows of a run's histories (the log's ``active_controller`` is the graph's).
CONTROL_KEYS = tuple(k for k in ControlLog.KEYS if k != "active_controller")


@dataclass(frozen=True)
class LoopTiming:
    """Integer step counts of the multi-rate loop.

    Attributes
    ----------
    dt : float  Plant step [s].
    steps_per_tick : int  Plant steps per drive tick (2).
    ticks_per_period : int  Drive ticks per control period (50).
    steps_per_period : int  Plant steps per control period (100).
    control_rate_hz : float  Controller and GPS rate [Hz] (10).
    n_periods : int  Control periods in the run.
    truth_every : int  Plant steps between truth samples (10 → 100 Hz).
    """

    dt: float
    steps_per_tick: int
    ticks_per_period: int
    steps_per_period: int
    control_rate_hz: float
    n_periods: int
    truth_every: int = 10


def _ratio(a: float, b: float, what: str) -> int:
    r = a / b
    k = round(r)
    if k < 1 or abs(r - k) > 1e-9 * max(1.0, r):
        raise LarConfigError(f"{what} must be an integer multiple, got {a!r}/{b!r} = {r!r}")
    return int(k)


def loop_timing(scenario: Scenario, duration: float | None = None) -> LoopTiming:
    """Step counts of the loop for ``scenario`` (checks the rates divide evenly)."""
    dt = scenario.simulation.dt
    rate = float(scenario.controller.get("rate_hz", 10.0))  # type: ignore[arg-type]
    spt = _ratio(1.0 / scenario.winch.rate_hz, dt, "drive period / plant step")
    tpp = _ratio(scenario.winch.rate_hz, rate, "drive rate / control rate")
    T = scenario.simulation.duration if duration is None else float(duration)
    if not (math.isfinite(T) and T > 0.0):
        raise LarConfigError(f"duration must be > 0 s, got {T!r}")
    n = max(1, round(T * rate))
    return LoopTiming(dt, spt, tpp, spt * tpp, rate, n, max(1, round(0.01 / dt)))


def controller_params(scenario: Scenario, name: str,
                      extra: Mapping[str, object] | None = None) -> dict[str, object]:
    """Parameters for controller ``name``: the scenario's (if it names the same
    controller) updated with ``extra``; loop settings (``rate_hz``) removed."""
    out: dict[str, object] = {}
    if scenario.controller.get("name", "none") == name and name != "none":
        out.update({k: v for k, v in scenario.controller.items() if k not in LOOP_KEYS})
    out.update(extra or {})
    return out


def controller_context(scenario: Scenario) -> ControllerContext:
    """The rig as the controller sees it (winches, set point r_d, rate, limits)."""
    rate = float(scenario.controller.get("rate_hz", 10.0))  # type: ignore[arg-type]
    return ControllerContext(
        winch_positions=scenario.geometry.winch_positions(),
        setpoint=scenario.geometry.platform_target(), rate_hz=rate,
        max_speed=scenario.winch.max_speed, max_accel=scenario.winch.max_accel)


@dataclass
class RunResult:
    """Everything a run produced.

    Attributes
    ----------
    scenario : Scenario
    controller : str  Controller name.
    seed : int
    duration : float  Simulated time [s].
    wall_time : float  Wall-clock time of the loop [s].
    histories : dict[str, numpy.ndarray]
        1 kHz plant rows (end of each step): ``t``, ``platform_position``,
        ``platform_velocity``, ``aerostat_position``, ``aerostat_velocity``,
        ``aerostat_euler``, ``tether_tension_top``, ``tether_tension_bottom``,
        ``leash_tension``, ``leash_force_platform``, ``wind_platform``, ``slack``; the
        applied drive rows ``payout``, ``payout_rate`` (at the start of each step);
        10 Hz controller rows ``control_t``, ``gps_platform``, ``gps_aerostat``,
        ``measured_payout``, ``commands``.
    events : list[Event]  Warnings (:class:`~lar_sim_node.sim.summary.Event`): slack
        tether, tripped watchdog, late steps (graph).
    timing : dict[str, float]  Timing keys (``rtf``; graph runs add
        ``late_steps_fraction``, ``step_lateness_p99_ms``).
    """

    scenario: Scenario
    controller: str
    seed: int
    duration: float
    wall_time: float
    histories: dict[str, np.ndarray]
    events: list[Event] = field(default_factory=list)
    timing: dict[str, float] = field(default_factory=dict)

    @property
    def rtf(self) -> float:
        """Real-time factor: simulated seconds per wall second."""
        return self.duration / self.wall_time if self.wall_time > 0 else math.inf

    def __getattr__(self, name: str) -> np.ndarray:
        h = self.__dict__.get("histories", {})
        if name in h:
            return h[name]
        raise AttributeError(name)

    def save_npz(self, path: str | Path) -> None:
        """Write the histories (and run metadata, ``lar_sim_version``) to a ``.npz`` file."""
        from lar_sim_node import version

        meta = {"meta_scenario": np.array(self.scenario.name), "meta_seed": np.array(self.seed),
                "meta_controller": np.array(self.controller),
                "meta_duration": np.array(self.duration),
                "lar_sim_version": np.array(version())}
        np.savez_compressed(path, **self.histories, **meta)


class LoopObserver(Protocol):
    """What the in-process loop shows an observer, in the order the graph's messages
    are sent (``lar simulate --record``: :class:`lar_sim_node.io.sim_bag.SimBagRecorder`).

    Per control period m: the controller's command at ``t_m`` (m ≥ 1), the drive batch,
    the plant window (truth rows at 100 Hz, the sensors at its last row), the GPS
    fixes it released, then the period's events.
    """

    def start(self) -> None:
        """Sim time 0, before the first period (the plant's first ``/clock``)."""

    def command(self, t: float, command: np.ndarray) -> None:
        """The controller's payout-rate command [m/s] of the tick at ``t`` [s]."""

    def drive_batch(self, t0: float, payout: np.ndarray, payout_rate: np.ndarray) -> None:
        """Drive samples (k, n) [m], [m/s] of one period, the first at ``t0`` [s]."""

    def window(self, out: PlantOutputs, truth_rows: range, sensor_row: int) -> None:
        """One plant window: its truth rows and the row the sensors sample."""

    def fix(self, fix: GpsFix) -> None:
        """A released GPS fix."""

    def event(self, event: Event) -> None:
        """A warning of the run (slack tether, tripped watchdog)."""
@dataclass(frozen=True)
class PeriodView:
    """What one control period of :func:`run_in_process` produced, for an observer (a
    live view); read only — an observer must not change what it is shown.

    Attributes
    ----------
    t0 : float  Start of the period [s] (the controller instant t_m).
    out : PlantOutputs  The period's 1 kHz plant rows.
    command : numpy.ndarray | None  Payout-velocity command of t_m [m/s] (None before
        the controller's first tick).
    drive_payout, drive_rate : numpy.ndarray, shape (ticks, n)  The drive samples applied
        from t0 (500 Hz), payout [m] and its rate [m/s].
    fixes : tuple[GpsFix, ...]  GPS fixes measured in the period.
    plant : Plant  The plant after the period (its state holds the node positions).
    manager : ControllerManager  The running controller's manager.
    """

    t0: float
    out: PlantOutputs
    command: np.ndarray | None
    drive_payout: np.ndarray
    drive_rate: np.ndarray
    fixes: tuple[GpsFix, ...]
    plant: object
    manager: ControllerManager


class History:
    """Collects the plant rows of a run (the controller rows are the manager's log)."""

    KEYS = ("t", "platform_position", "platform_velocity", "aerostat_position",
            "aerostat_velocity", "aerostat_euler", "tether_tension_top",
            "tether_tension_bottom", "leash_tension", "leash_force_platform",
            "wind_platform", "slack")

    def __init__(self) -> None:
        self.parts: dict[str, list[np.ndarray]] = {k: [] for k in self.KEYS}
        self.parts.update(payout=[], payout_rate=[])

    def plant(self, out: object, payout: np.ndarray, rate: np.ndarray) -> None:
        for k in self.KEYS:
            self.parts[k].append(np.asarray(getattr(out, k)))
        self.parts["payout"].append(payout)
        self.parts["payout_rate"].append(rate)

    @property
    def rows(self) -> int:
        """Rows recorded so far."""
        return sum(len(a) for a in self.parts["t"])

    def histories(self) -> dict[str, np.ndarray]:
        """The rows as arrays, one per key."""
        return {k: np.concatenate(v) for k, v in self.parts.items()}


def run_in_process(scenario: Scenario, *, duration: float | None = None,
                   seed: int | None = None, controller: str | None = None,
                   controller_params: Mapping[str, object] | None = None,
                   progress: Callable[[float, float], None] | None = None,
                   gps_latency: float = 0.0,
                   observer: LoopObserver | None = None,
                   on_period: Callable[[PeriodView], None] | None = None) -> RunResult:
    """Run the multi-rate loop of the rig in this process.

    Parameters
    ----------
    scenario : Scenario
    duration : float, optional  Simulated time [s] (default: the scenario's).
    seed : int, optional  Run seed (default: the scenario's).
    controller : str, optional  Controller name (default: the scenario's, else "none").
    controller_params : mapping, optional  Parameters overriding the scenario's.
    progress : callable, optional  Called as ``progress(t, duration)`` each period.
    gps_latency : float  GPS latency [s] (0).
    observer : LoopObserver, optional  Sees every message the graph would send (a bag
        writer); it does not change the run.
    on_period : callable, optional  Called as ``on_period(PeriodView)`` after each period
        (the live view, :mod:`lar_sim_node.io.live`); it only reads.

    Returns
    -------
    RunResult
    """
    from lar_sim_node.plant import Plant

    name = controller or str(scenario.controller.get("name", "none"))
    seed = scenario.simulation.seed if seed is None else int(seed)
    tm = loop_timing(scenario, duration)
    T = tm.n_periods / tm.control_rate_hz
    params = _params_for(scenario, name, controller_params)
    manager = ControllerManager(controller_context(scenario), name, lambda _c: params,
                                rng=rng_for(seed, "payout"),
                                payout_sigma=scenario.simulation.payout_sigma)
    plant = Plant(scenario, seed=seed, duration=T)
    n = plant.n_tethers
    bank = WinchBank(n, scenario.winch)
    gps = GpsEmulator(rng_for(seed, "gps"), sigma=scenario.simulation.gps_sigma,
                      rate_hz=tm.control_rate_hz, latency=gps_latency)
    rec = History()
    events: list[Event] = []
    lag = fix_lag(gps_latency, tm.control_rate_hz)
    fixes: dict[int, GpsFix] = {}
    u_last, ud_last = np.zeros(n), np.zeros(n)
    out: PlantOutputs | None = None
    wall0 = time.perf_counter()
    if observer is not None:
        observer.start()

    def tick(m: int) -> np.ndarray | None:
        """The command of the controller tick at t_m (None before the first)."""
        t_m = m / tm.control_rate_hz
        if m > 0 and out is not None and t_m - lag < 1.0 / tm.control_rate_hz - 1e-9:
            return np.zeros(n)  # no fix measured yet (GPS latency): hold the drives at rest
        if m > 0 and out is not None:
            s = sample_sensors(out, len(out.t) - 1)
            fix = fixes.pop(round((t_m - lag) * tm.control_rate_hz), None)
            fp = fix.platform if fix is not None else np.full(3, np.nan)
            fa = fix.aerostat if fix is not None else np.full(3, np.nan)
            return manager.tick(t_m, fp, fa, u_last, ud_last, s.tether_tension,
                                s.leash_tension, s.leash_force)
        return None

    for m in range(tm.n_periods):
        t_m = m / tm.control_rate_hz
        cmd = tick(m)
        if observer is not None and cmd is not None:
            observer.command(t_m, cmd)
        n_events = len(events)
        tripped_before = bank.tripped
        t_bank = bank.t
        u_new, ud_new = bank.step_many(bank.t, cmd, tm.ticks_per_period)
        if bank.tripped and not tripped_before:
            t_trip = bank.tripped_at if bank.tripped_at is not None else bank.t
            events.append(Event(float(t_trip), EventLevel.WARN, "winch: watchdog",
                                "no command for 0.5 s: ramping to zero speed"))
        samples_u = np.vstack([u_last[None, :], u_new[:-1]])
        samples_ud = np.vstack([ud_last[None, :], ud_new[:-1]])
        pay_rows, rate_rows = drive_rows(samples_u, samples_ud, tm.steps_per_tick, tm.dt)
        out = plant.advance(pay_rows, rate_rows)
        rec.plant(out, pay_rows, rate_rows)
        released = _feed_gps(gps, out, tm, fixes)
        if observer is not None:
            observer.drive_batch(t_bank + bank.period, u_new, ud_new)
            observer.window(out, range(tm.truth_every - 1, len(out.t), tm.truth_every),
                            len(out.t) - 1)
            for f in released:
                observer.fix(f)
        _slack_events(out, events)
        if observer is not None:
            for e in events[n_events:]:
                observer.event(e)
        if on_period is not None:
            on_period(PeriodView(t_m, out, cmd, samples_u, samples_ud, tuple(released),
                                 plant, manager))
        u_last, ud_last = u_new[-1].copy(), ud_new[-1].copy()
        if progress is not None:
            progress((m + 1) / tm.control_rate_hz, T)
    wall = time.perf_counter() - wall0
    hist = rec.histories() | manager.log.arrays(CONTROL_KEYS)
    if observer is not None:  # the graph's last messages: the tick at T and its batch,
        cmd = tick(tm.n_periods)  # for a period the plant never runs
        if cmd is not None:
            observer.command(tm.n_periods / tm.control_rate_hz, cmd)
        t_bank = bank.t
        u_new, ud_new = bank.step_many(bank.t, cmd, tm.ticks_per_period)
        observer.drive_batch(t_bank + bank.period, u_new, ud_new)
    res = RunResult(scenario, name, seed, T, wall, hist, events)
    res.timing["rtf"] = res.rtf
    return res


def _params_for(scenario: Scenario, name: str,
                extra: Mapping[str, object] | None) -> dict[str, object]:
    # gains of lqg / ff_lqg / ff_pid: a path, or designed and cached (gain_design)
    from lar_sim_node.design.gain_design import resolve_controller_params

    return resolve_controller_params(scenario, name, controller_params(scenario, name, extra))


def _feed_gps(gps: GpsEmulator, out: PlantOutputs, tm: LoopTiming,
              fixes: dict[int, GpsFix]) -> list[GpsFix]:
    """Feed the 100 Hz truth samples of a window to the GPS emulator (as the node does);
    the fixes it released."""
    t = out.t
    released = []
    for i in range(tm.truth_every - 1, len(t), tm.truth_every):
        for f in gps.push(float(t[i]), out.platform_position[i], out.aerostat_position[i]):
            fixes[round(f.t * tm.control_rate_hz)] = f
            released.append(f)
    return released


def _slack_events(out: PlantOutputs, events: list[Event]) -> None:
    slack = np.asarray(out.slack)
    if slack.size and slack.max() > 0:
        i = int(np.argmax(slack > 0))
        events.append(Event(float(out.t[i]), EventLevel.WARN, "plant: slack",
                            f"{int(slack.max())} slack elements"))
