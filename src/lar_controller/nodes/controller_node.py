"""Controller node: the role of LARCon on PC #2 — 10 Hz winch commands from measurements.

Thin shell over a :class:`~lar_controller.interface.Controller` from
:func:`~lar_controller.registry.make_controller` (``none``, ``pid``, …). The gains
(the controller's parameter schema, :mod:`lar_controller.params`) and the set point
(``setpoint`` = [x, y, z] m) are ROS 2 parameters, validated in the
``add_on_set_parameters_callback`` with the schema's own message as the ``reason`` and
applied from the next tick (the role of Visual Motion on PC #3).

``lockstep``
    Tick m (t_m = m / rate_hz, m ≥ 1) runs when every input stamped for it has arrived:
    both GPS fixes (stamp ``t_m - gps_lag_s``), the load cells and the leash force
    (stamp t_m) and the drive sample at t_m (``/lar/winch/state``). This reproduces
    :func:`lar_sim_node.loop.run_in_process`.
``realtime``
    A wall timer at ``rate_hz`` uses the newest value of each input.

Encoder noise (section 6.3.5): the measured payout is the drive sample plus
``payout_sigma_m`` · N(0, 1), drawn from ``SeedSequence(noise_seed,
spawn_key=(noise_stream,))`` — the launcher passes the run's ``payout`` stream.

Switching controllers at run time (in the spirit of ros2_control's switch_controller):
set the ``controller`` parameter — ``lar param set controller controller ff_pid``, i.e. a
call of the node's standard ``rcl_interfaces/srv/SetParameters`` service (for a
model-based controller, set ``gains`` to the path of its gain set first or in the same
call; ``controller.npz`` records the active controller at every tick). The name is
validated at once (an unknown name is refused with the list of known ones); the switch
happens at the next tick, bumplessly: the outgoing controller is deactivated and the
incoming one configured from its parameters and activated from the current measurement.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from rcl_interfaces.msg import SetParametersResult

from lar_controller.errors import ControllerConfigError
from lar_controller.interface import Controller, ControllerContext, Measurement
from lar_controller.params import validate_param
from lar_controller.registry import make_controller
from lar_msgs import convert as cv
from lar_msgs import topics as tp
from lar_msgs.ros.node import LarNode, run_node

__all__ = ["ControllerNode", "main"]

READ_ONLY = ("rate_hz", "drive_rate_hz", "winch_positions", "max_speed",
             "max_accel", "clock", "noise_seed", "noise_stream", "payout_sigma_m",
             "gps_lag_s", "run_dir")


class ControllerNode(LarNode):
    """The controller process."""

    def __init__(self) -> None:
        super().__init__("controller")
        p = self.declare_parameter
        self.name = str(p("controller", "none").value)
        self.rate = float(p("rate_hz", 10.0).value)
        self.drive_rate = float(p("drive_rate_hz", 500.0).value)
        W = np.asarray(p("winch_positions", [0.0] * 9).value, dtype=float).reshape(-1, 3)
        setpoint = np.asarray(p("setpoint", [0.0, 0.0, 175.0]).value, dtype=float)
        self.ctx = ControllerContext(W, setpoint, self.rate, float(p("max_speed", 0.23).value),
                                     float(p("max_accel", 5.0).value))
        self.mode = str(p("clock", "lockstep").value)
        self.sigma = float(p("payout_sigma_m", 0.0).value)
        ss = np.random.SeedSequence(int(p("noise_seed", 0).value),
                                    spawn_key=(int(p("noise_stream", 2).value),))
        self.rng = np.random.default_rng(ss)
        self.lag = float(p("gps_lag_s", 0.0).value)
        self.run_dir = str(p("run_dir", "").value)
        # the gain set (path of its .npz) of a model-based controller; settable with a switch
        p("gains", "")
        self.ctrl = self._make(self.name)
        self.n = self.ctx.n_tethers
        self.m = 1
        self.active = False
        self._switch: str | None = None
        self.fix_p: dict[int, np.ndarray] = {}
        self.fix_a: dict[int, np.ndarray] = {}
        self.cells: dict[int, tuple[np.ndarray, float]] = {}
        self.leash: dict[int, np.ndarray] = {}
        self.drive: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self.clock_t = 0.0
        self.rows: dict[str, list[Any]] = {k: [] for k in (
            "control_t", "gps_platform", "gps_aerostat", "measured_payout", "commands",
            "active_controller")}
        self.pub(tp.COMMANDS)
        self.sub(tp.GPS_PLATFORM, lambda m: self._store(self.fix_p, *cv.point_from_msg(m)))
        self.sub(tp.GPS_AEROSTAT, lambda m: self._store(self.fix_a, *cv.point_from_msg(m)))
        self.sub(tp.LOAD_CELLS, self._on_cells)
        self.sub(tp.LEASH_FORCE, lambda m: self._store(self.leash, *cv.vector3_from_msg(m)))
        self.sub(tp.WINCH_STATE, self._on_drive)
        self.sub(tp.CLOCK, self._on_clock)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        if self.mode == "realtime":
            self.create_timer(1.0 / self.rate, self._on_timer)

    # ------------------------------------------------------------ controller
    def _declare_schema(self, ctrl: Controller) -> dict[str, object]:
        params: dict[str, object] = {}
        for spec in getattr(ctrl, "schema", ()):
            name = spec.name
            if spec.type is object:  # the gain set arrives as the path of its .npz
                path = (self.get_parameter(name).value if self.has_parameter(name)
                        else self.declare_parameter(name, "").value)
                if path:
                    params[name] = str(path)
                continue
            value = (self.get_parameter(name).value if self.has_parameter(name)
                     else self.declare_parameter(name, spec.default).value)
            if value != spec.default:
                params[name] = value
        return params

    def _make(self, name: str) -> Controller:
        ctrl = make_controller(name)
        # declaring the incoming controller's parameters runs the set-parameters callback,
        # which must not check them against the outgoing controller's schema
        self._configuring = True
        try:
            ctrl.configure(self.ctx, self._declare_schema(ctrl))
        finally:
            self._configuring = False
        return ctrl

    def request_switch(self, name: str) -> None:
        """Switch to controller ``name`` at the next tick (raises on an unknown name)."""
        make_controller(name)  # fail now on an unknown name
        self._switch = name

    def _on_set_parameters(self, params: list[Any]) -> SetParametersResult:
        if getattr(self, "_configuring", False):
            return SetParametersResult(successful=True)  # validated by configure()
        checked: dict[str, object] = {}
        setpoint = None
        schema = getattr(self.ctrl, "schema", ())
        names = {s.name for s in schema}
        try:
            for prm in params:
                if prm.name in READ_ONLY or prm.name in ("graph_roles", "autostart"):
                    if self.started:
                        raise ControllerConfigError(f"{prm.name} is read-only while running")
                    continue
                if prm.name == "gains":  # read by the next controller configured
                    if not isinstance(prm.value, str):
                        raise ControllerConfigError("gains must be the path of a gain set "
                                                    f".npz, got {prm.value!r}")
                    continue
                if prm.name == "controller":
                    if str(prm.value) != self.name:
                        self.request_switch(str(prm.value))
                        self.get_logger().info(f"switching {self.name} -> {prm.value} at "
                                               "the next tick")
                    continue
                if prm.name == "setpoint":
                    sp = np.asarray(prm.value, dtype=float).reshape(-1)
                    if sp.shape != (3,) or not np.all(np.isfinite(sp)):
                        raise ControllerConfigError(
                            f"setpoint must be 3 finite numbers [m], got {list(prm.value)}")
                    setpoint = sp
                elif prm.name in names:
                    checked[prm.name] = validate_param(schema, prm.name, prm.value,
                                                       owner=self.ctrl.name)
                elif prm.name != "use_sim_time":
                    raise ControllerConfigError(f"{self.ctrl.name}: unknown parameter "
                                                f"{prm.name!r}")
            if checked and hasattr(self.ctrl, "set_params"):
                self.ctrl.set_params(checked)
        except (ControllerConfigError, ValueError, TypeError, KeyError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        if setpoint is not None and hasattr(self.ctrl, "set_setpoint"):
            self.ctrl.set_setpoint(setpoint)
        if checked or setpoint is not None:
            self.get_logger().info(f"parameters changed: {sorted(checked)}"
                                   f"{' setpoint' if setpoint is not None else ''}")
        return SetParametersResult(successful=True)

    # ------------------------------------------------------------ inputs
    def _store(self, store: dict[int, Any], t: float, value: Any) -> None:
        store[cv.time_to_ns(t)] = value
        self._try_tick()

    def _on_cells(self, msg: Any) -> None:
        t, T, TL = cv.load_cells_from_msg(msg)
        self.cells[cv.time_to_ns(t)] = (T, TL)
        self._try_tick()

    def _on_drive(self, msg: Any) -> None:
        b = cv.winch_state_from_msg(msg)
        j0 = round(b.t0 * self.drive_rate)
        for i in range(b.n_samples):
            self.drive[j0 + i] = (b.payout[i], b.payout_rate[i])
        self._try_tick()

    def _on_clock(self, msg: Any) -> None:
        self.clock_t = cv.clock_from_msg(msg)
        self._try_tick()

    # ------------------------------------------------------------ ticks
    def _try_tick(self) -> None:
        if self.mode != "lockstep" or not self.started:
            return
        while True:
            t_m = self.m / self.rate
            ns, ns_fix = cv.time_to_ns(t_m), cv.time_to_ns(t_m - self.lag)
            j = round(t_m * self.drive_rate)
            if t_m - self.lag < 1.0 / self.rate - 1e-9 and ns in self.cells:
                # no fix measured yet (GPS latency): hold the drives, as the in-process loop
                self._pubs[tp.COMMANDS].publish(cv.commands_to_msg(np.zeros(self.n)))
                self.cells.pop(ns)
                self.leash.pop(ns, None)
                self.m += 1
                continue
            if not (ns in self.cells and ns in self.leash and j in self.drive
                    and ns_fix in self.fix_p and ns_fix in self.fix_a):
                newer = [k for k in self.cells if k > ns]
                if newer:  # (re)started late: the plant ran on without us, join its tick
                    self.m = round(cv.ns_to_time(max(newer)) * self.rate)
                    continue
                return
            nan = np.full(3, np.nan)
            fp, fa = self.fix_p.pop(ns_fix, nan), self.fix_a.pop(ns_fix, nan)
            T, TL = self.cells.pop(ns)
            u, ud = self.drive[j]
            for old in [k for k in self.drive if k < j]:
                del self.drive[old]
            self._tick(t_m, fp, fa, u, ud, T, TL, self.leash.pop(ns))
            self.m += 1

    def _on_timer(self) -> None:
        if not self.started or not (self.cells and self.drive and self.fix_p):
            return
        latest = max(self.fix_p)
        fp = self.fix_p[latest]
        fa = self.fix_a.get(latest, np.full(3, np.nan))
        T, TL = self.cells[max(self.cells)]
        u, ud = self.drive[max(self.drive)]
        w = self.leash[max(self.leash)] if self.leash else np.full(3, np.nan)
        self._tick(self.clock_t, fp, fa, u, ud, T, TL, w)
        for store in (self.fix_p, self.fix_a, self.cells, self.leash, self.drive):
            for k in sorted(store)[:-1]:
                del store[k]

    def _tick(self, t: float, fp: np.ndarray, fa: np.ndarray, u: np.ndarray, ud: np.ndarray,
              T: np.ndarray, TL: float, w: np.ndarray) -> None:
        pay = u + self.rng.normal(0.0, 1.0, self.n) * self.sigma
        meas = Measurement(t=t, platform_position=fp, aerostat_position=fa, payout=pay,
                           payout_rate=ud.copy(), tether_tension=T, leash_tension=TL,
                           leash_force=w)
        if self._switch is not None:
            target, self._switch = self._switch, None
            try:
                incoming = self._make(target)
            except Exception as exc:  # any refusal keeps the running controller
                self.get_logger().error(f"switch to {target!r} refused, keeping "
                                        f"{self.name!r}: {exc}")
            else:
                self.ctrl.deactivate()
                self.name, self.ctrl = target, incoming
                self.active = False  # activated below from this tick's measurement
        if not self.active:
            self.ctrl.activate(meas)
            self.active = True
        cmd = np.asarray(self.ctrl.update(meas, 1.0 / self.rate), dtype=float)
        self._pubs[tp.COMMANDS].publish(cv.commands_to_msg(cmd))
        for k, v in (("control_t", t), ("gps_platform", fp), ("gps_aerostat", fa),
                     ("measured_payout", pay), ("commands", cmd),
                     ("active_controller", self.name)):
            self.rows[k].append(np.asarray(v))

    def close(self) -> None:
        """Write the controller rows (``controller.npz``) into ``run_dir``."""
        if not self.run_dir:
            return
        d = Path(self.run_dir)
        d.mkdir(parents=True, exist_ok=True)
        np.savez(d / "controller.npz", **{
            k: (np.array(v) if v else np.zeros((0,) if k in ("control_t", "active_controller")
                                               else (0, self.n)))
            for k, v in self.rows.items()})


def main(args: list[str] | None = None) -> int:
    """Console script ``lar-controller-node``."""
    return run_node(ControllerNode, args)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
