"""The controller manager: the one place a controller tick is written.

After ros2_control's controller manager (the scheduler is not the law): a control law
only computes ``update()``; the manager owns it and does the rest, for the in-process
loop (:func:`lar_sim_node.sim.loop.run_in_process`) and the controller node alike:

* **measurement assembly** — the tick's :class:`~lar_controller.interface.Measurement`
  from the GPS fixes, the drive sample plus encoder noise (section 6.3.5: ``payout_sigma``
  · N(0, 1), n normals per tick from the run's ``payout`` stream), the load cells and
  the eq. 4.2 leash force (:meth:`ControllerManager.measure`);
* **first-tick activation** — the controller is activated from the first measurement it
  sees, so it starts bumplessly from the rig's state;
* **bumpless switching** — :meth:`ControllerManager.request_switch` checks the name at
  once; at the next tick the incoming controller is configured (its parameters from the
  caller's ``params_for``), the outgoing one deactivated and the incoming one activated
  from that tick's measurement; a refused switch keeps the running controller;
* **run-time parameters** — :meth:`ControllerManager.apply_parameters` validates changes
  against the running controller's schema (the node's set-parameters callback);
* the **control log** of every tick (``controller.npz`` of a graph run).

:class:`TickInputs` is the lockstep inbox of the controller node: which stamped inputs
tick ``m`` needs, the GPS-latency hold and joining a plant that ran on without it.
No rclpy, no message packages.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Collection, Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lar_controller.errors import ControllerConfigError
from lar_controller.interface import Controller, ControllerContext, Measurement
from lar_controller.params import validate_param
from lar_controller.registry import controller_info, make_controller
from lar_msgs.inbox import Inbox, key_time, stamp_key

__all__ = ["ControlLog", "ControllerManager", "ParameterChange", "TickInputs",
           "params_from_ros", "ros_defaults"]

ParamsFor = Callable[[Controller], Mapping[str, object]]
"""``params_for(controller) -> params``: the parameters a fresh controller is configured with."""

@dataclass(frozen=True)
class ParameterChange:
    """What :meth:`ControllerManager.apply_parameters` accepted.

    Attributes
    ----------
    switch_to : str | None  Controller requested for the next tick (None: no switch).
    changed : tuple[str, ...]  Controller parameters changed, sorted.
    setpoint : numpy.ndarray | None  New set point ``r_d`` [m], shape (3,).
    """

    switch_to: str | None
    changed: tuple[str, ...]
    setpoint: np.ndarray | None


class ControlLog:
    """The rows of every controller tick: time, fixes, measured payout, commands, law.

    ``control_t`` [s], ``gps_platform`` and ``gps_aerostat`` (n, 3) [m],
    ``measured_payout`` (n, n_tethers) [m], ``commands`` (n, n_tethers) [m/s] and
    ``active_controller`` (names).

    Every :attr:`PACK` rows the small per-tick arrays are packed into one block per key
    (a tick then costs its ~100 bytes of data, not ~1 kB of small objects), so an hour at
    10 Hz stays a few MB.
    """

    KEYS = ("control_t", "gps_platform", "gps_aerostat", "measured_payout", "commands",
            "active_controller")
    PACK = 500

    def __init__(self, n_tethers: int) -> None:
        self.n = n_tethers
        self.rows: dict[str, list[np.ndarray]] = {k: [] for k in self.KEYS}
        self._blocks: dict[str, list[np.ndarray]] = {k: [] for k in self.KEYS}
        self._packed = 0

    def append(self, m: Measurement, command: np.ndarray, name: str) -> None:
        """Add the row of one tick."""
        for k, v in zip(self.KEYS, (m.t, m.platform_position, m.aerostat_position, m.payout,
                                    command, name), strict=True):
            self.rows[k].append(np.asarray(v))
        if len(self.rows["control_t"]) >= self.PACK:
            self._pack()

    def _pack(self) -> None:
        self._packed += len(self.rows["control_t"])
        for k in self.KEYS:
            self._blocks[k].append(np.array(self.rows[k]))
            self.rows[k] = []

    def __len__(self) -> int:
        return self._packed + len(self.rows["control_t"])

    def arrays(self, keys: Iterable[str] = KEYS) -> dict[str, np.ndarray]:
        """The rows as arrays (empty ones shaped ``(0,)`` or ``(0, n)``)."""
        out = {}
        for k in keys:
            parts = [*self._blocks[k], *([np.array(self.rows[k])] if self.rows[k] else [])]
            out[k] = (np.concatenate(parts) if len(parts) > 1 else parts[0]) if parts \
                else np.zeros((0,) if k in ("control_t", "active_controller") else (0, self.n))
        return out

    def save(self, path: str | Path) -> None:
        """Write the rows as ``.npz`` (``controller.npz`` of a graph run), with the
        ``lar_sim_version`` of the distribution (lar_controller may not import lar_sim_node,
        whose ``version()`` reads the same metadata)."""
        from importlib import metadata

        try:
            dist_version = metadata.version("lar-sim")
        except metadata.PackageNotFoundError:
            dist_version = "0.0.0+unknown"
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        np.savez(path, **self.arrays(), lar_sim_version=np.array(dist_version))


class ControllerManager:
    """Owns the running controller of a rig (see the module docstring).

    Parameters
    ----------
    context : ControllerContext
        The rig as the controllers see it.
    name : str
        Controller to start with (a registry name).
    params_for : callable
        ``params_for(controller)`` → its parameters; called for the first controller
        and for every switch target.
    rng : numpy.random.Generator, optional, keyword-only
        Encoder-noise stream; None: measured payout = drive sample.
    payout_sigma : float, keyword-only
        Encoder noise σ [m].
    log : callable, optional, keyword-only
        ``log(message)`` for a refused switch (default: this module's logger).

    Raises
    ------
    UnknownControllerError, ControllerConfigError
        Unknown ``name`` or parameters its ``configure`` refuses.
    """

    def __init__(self, context: ControllerContext, name: str, params_for: ParamsFor, *,
                 rng: np.random.Generator | None = None, payout_sigma: float = 0.0,
                 log: Callable[[str], None] | None = None) -> None:
        self.context = context
        self._params_for = params_for
        self.rng = rng
        self.payout_sigma = float(payout_sigma)
        self._log = log or logging.getLogger(__name__).error
        self.controller = self._configured(name)
        self.name = name
        self.active = False
        self.pending: str | None = None
        self.log = ControlLog(context.n_tethers)

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return 1.0 / self.context.rate_hz

    def _configured(self, name: str) -> Controller:
        ctrl = make_controller(name)
        ctrl.configure(self.context, self._params_for(ctrl))
        return ctrl

    # ------------------------------------------------------------ ticks
    def measure(self, t: float, platform_fix: np.ndarray, aerostat_fix: np.ndarray,
                payout: np.ndarray, payout_rate: np.ndarray, tether_tension: np.ndarray,
                leash_tension: float, leash_force: np.ndarray) -> Measurement:
        """Assemble the measurement of the tick at ``t`` [s] (draws the encoder noise).

        ``payout`` [m] is the drive sample at ``t``; the measured payout adds
        ``payout_sigma`` · N(0, 1) (n normals from ``rng``).
        """
        pay = np.asarray(payout, dtype=float)
        if self.rng is not None:
            pay = pay + self.rng.normal(0.0, 1.0, self.context.n_tethers) * self.payout_sigma
        return Measurement(t=t, platform_position=platform_fix, aerostat_position=aerostat_fix,
                           payout=pay, payout_rate=np.array(payout_rate, dtype=float),
                           tether_tension=tether_tension, leash_tension=leash_tension,
                           leash_force=leash_force)

    def update(self, m: Measurement) -> np.ndarray:
        """Run one tick on ``m``: pending switch, first activation, ``update``, log row.

        Returns
        -------
        numpy.ndarray, shape (n,)
            Payout-velocity commands [m/s] for the next period.
        """
        if self.pending is not None:
            self._switch(self.pending, m)
        if not self.active:
            self.controller.activate(m)
            self.active = True
        cmd = np.asarray(self.controller.update(m, self.dt), dtype=float)
        self.log.append(m, cmd, self.name)
        return cmd

    def tick(self, t: float, platform_fix: np.ndarray, aerostat_fix: np.ndarray,
             payout: np.ndarray, payout_rate: np.ndarray, tether_tension: np.ndarray,
             leash_tension: float, leash_force: np.ndarray) -> np.ndarray:
        """:meth:`measure` then :meth:`update`."""
        return self.update(self.measure(t, platform_fix, aerostat_fix, payout, payout_rate,
                                        tether_tension, leash_tension, leash_force))

    # ------------------------------------------------------------ switching
    def request_switch(self, name: str) -> None:
        """Switch to controller ``name`` at the next tick.

        Raises
        ------
        UnknownControllerError
            At once, if ``name`` is not registered (the running controller stays).
        """
        controller_info(name)
        self.pending = name

    def _switch(self, target: str, m: Measurement) -> None:
        self.pending = None
        try:
            incoming = self._configured(target)
        except Exception as exc:  # any refusal keeps the running controller
            self._log(f"switch to {target!r} refused, keeping {self.name!r}: {exc}")
            return
        self.controller.deactivate()
        self.name, self.controller = target, incoming
        self.active = False  # activated from this tick's measurement

    def deactivate(self) -> None:
        """Deactivate the running controller (the next tick activates it afresh)."""
        if self.active:
            self.controller.deactivate()
            self.active = False

    # ------------------------------------------------------------ parameters
    def apply_parameters(self, params: Iterable[tuple[str, object]], *,
                         fixed: Collection[str] = (), running: bool = False,
                         ignored: Collection[str] = ()) -> ParameterChange:
        """Validate and apply run-time parameter changes (all or nothing per call).

        ``controller`` requests a switch, ``setpoint`` sets ``r_d`` [m], ``gains`` (a gain
        set's path) is read by the next controller configured, names of the running
        controller's schema are validated by it; ``fixed`` names are read-only while
        ``running`` (accepted before), ``ignored`` names pass.

        Raises
        ------
        ControllerConfigError
            The first refused change, with the schema's message.
        """
        checked: dict[str, object] = {}
        setpoint: np.ndarray | None = None
        switch: str | None = None
        schema = getattr(self.controller, "schema", ())
        names = {s.name for s in schema}
        for name, value in params:
            if name in fixed:
                if running:
                    raise ControllerConfigError(f"{name} is read-only while running")
            elif name == "gains":
                if not isinstance(value, str):
                    raise ControllerConfigError("gains must be the path of a gain set "
                                                f".npz, got {value!r}")
            elif name == "controller":
                if str(value) != self.name:
                    self.request_switch(str(value))
                    switch = str(value)
            elif name == "setpoint":
                setpoint = _setpoint(value)
            elif name in names:
                checked[name] = validate_param(schema, name, value, owner=self.name)
            elif name not in ignored:
                raise ControllerConfigError(f"{self.name}: unknown parameter {name!r}")
        if checked and hasattr(self.controller, "set_params"):
            self.controller.set_params(checked)
        if setpoint is not None and hasattr(self.controller, "set_setpoint"):
            self.controller.set_setpoint(setpoint)
        return ParameterChange(switch, tuple(sorted(checked)), setpoint)


def ros_defaults(ctrl: Controller) -> list[tuple[str, object]]:
    """``(name, default)`` of each parameter of ``ctrl``'s schema as a ROS parameter (a
    gain set travels as the path of its ``.npz``: default ``""``)."""
    return [(s.name, "" if s.type is object else s.default) for s in getattr(ctrl, "schema", ())]


def params_from_ros(ctrl: Controller, values: Mapping[str, object]) -> dict[str, object]:
    """``ctrl``'s configure parameters from its ROS parameter ``values``: the ones that
    differ from the schema default, a gain set only when a path is given."""
    out: dict[str, object] = {}
    for s in getattr(ctrl, "schema", ()):
        v = values[s.name]
        if s.type is object:
            if v:
                out[s.name] = str(v)
        elif v != s.default:
            out[s.name] = v
    return out


def _setpoint(value: Any) -> np.ndarray:
    sp = np.asarray(value, dtype=float).reshape(-1)
    if sp.shape != (3,) or not np.all(np.isfinite(sp)):
        raise ControllerConfigError(f"setpoint must be 3 finite numbers [m], got {list(value)}")
    return sp


class TickInputs:
    """Lockstep inputs of the controller node, filed in an :class:`~lar_msgs.inbox.Inbox`.

    Tick ``m`` (``t_m = m / rate_hz``, m ≥ 1) needs both GPS fixes stamped
    ``t_m - fix_lag_s``, the load cells and the leash force stamped ``t_m`` and the drive
    sample at ``t_m``; while no fix can have been measured yet (``t_m - fix_lag_s`` before
    the first fix) it needs only the load cells and the drives hold (zero command, no
    controller tick), as the in-process loop does.

    Parameters
    ----------
    rate_hz : float  Control rate [Hz].
    drive_rate_hz : float  Drive sample rate [Hz].
    fix_lag_s : float  Age of the newest released fix at a tick [s].
    """

    def __init__(self, rate_hz: float, drive_rate_hz: float, fix_lag_s: float) -> None:
        self.rate, self.drive_rate, self.lag = float(rate_hz), float(drive_rate_hz), fix_lag_s
        self.inbox = Inbox(self._expect, first=1)

    def holding(self, m: int) -> bool:
        """True for a tick before the first fix (the drives hold)."""
        return m / self.rate - self.lag < 1.0 / self.rate - 1e-9

    def _expect(self, m: int) -> dict[str, int]:
        t_m = m / self.rate
        ns = stamp_key(t_m)
        if self.holding(m):
            return {"cells": ns}
        fix = stamp_key(t_m - self.lag)
        return {"cells": ns, "leash": ns, "drive": round(t_m * self.drive_rate),
                "fix_p": fix, "fix_a": fix}

    # ------------------------------------------------------------ filing
    def fix(self, which: str, t: float, position: np.ndarray) -> None:
        """File a fix of ``which`` (``"platform"`` or ``"aerostat"``) measured at ``t``."""
        self.inbox.put("fix_p" if which == "platform" else "fix_a", stamp_key(t), position)

    def cells(self, t: float, tether_tension: np.ndarray, leash_tension: float) -> None:
        """File the load cells at ``t`` [s] ([N])."""
        self.inbox.put("cells", stamp_key(t), (tether_tension, leash_tension))

    def leash(self, t: float, force: np.ndarray) -> None:
        """File the eq. 4.2 leash-force estimate at ``t`` [s] ([N])."""
        self.inbox.put("leash", stamp_key(t), force)

    def drive(self, t0: float, payout: np.ndarray, payout_rate: np.ndarray) -> None:
        """File a drive batch whose first sample is at ``t0`` [s] (rows: samples)."""
        self.inbox.extend("drive", round(t0 * self.drive_rate), zip(payout, payout_rate,
                                                                        strict=True))

    # ------------------------------------------------------------ ticks
    def due(self) -> Iterator[tuple[float, tuple[Any, ...] | None]]:
        """Ticks whose inputs are complete, in order: ``(t_m, args)``.

        ``args`` are the arguments of :meth:`ControllerManager.tick` after ``t``, or None
        for a holding tick. A plant that ran on without this node (restarted late, or
        stalled long enough for the drives to run on) is joined at its newest load-cell
        stamp: the plant publishes the load cells of ``t_{m+1}`` only after the drives
        sent period m, so once they are in, tick m can no longer be answered in time
        (and the ticks up to the newest are skipped even when their inputs are complete).
        """
        box = self.inbox
        while True:
            m = box.window
            newest = box.newest("cells")
            if newest is not None and newest > stamp_key(m / self.rate):
                box.skip_to(round(key_time(newest) * self.rate))  # tick m is past
                continue
            if box.ready():
                got = box.take()
                if self.holding(m):
                    yield m / self.rate, None
                    continue
                T, TL = got["cells"]
                u, ud = got["drive"]
                yield m / self.rate, (got["fix_p"], got["fix_a"], u, ud, T, TL, got["leash"])
                continue
            return

    def latest(self) -> tuple[Any, ...] | None:
        """Realtime: the newest value of each input (None until fixes, cells and drives
        have arrived); older values are dropped."""
        box = self.inbox
        k = box.newest("fix_p")
        if k is None or box.newest("cells") is None or box.newest("drive") is None:
            return None
        fp, fa = box.get("fix_p", k), box.get("fix_a", k, np.full(3, np.nan))
        T, TL = box.latest("cells")
        u, ud = box.latest("drive")
        w = box.latest("leash", np.full(3, np.nan))
        for ch in ("fix_p", "fix_a", "cells", "leash", "drive"):
            newest = box.newest(ch)
            if newest is not None:
                box.discard_before(ch, newest)
        return fp, fa, u, ud, T, TL, w
