"""Controller node: the role of LARCon on PC #2 — 10 Hz winch commands from measurements.

Thin shell over :class:`~lar_controller.manager.ControllerManager` (activation, bumpless
switching, measurement assembly, control log) and its lockstep inbox
:class:`~lar_controller.manager.TickInputs`. ``clock`` = ``lockstep``: tick m runs when
every input stamped for it has arrived (reproduces
:func:`lar_sim_node.sim.loop.run_in_process`), its command is stamped with m;
``realtime``: a wall timer at ``rate_hz``
uses the newest inputs. Encoder noise: ``payout_sigma_m`` · N(0, 1) from
``SeedSequence(noise_seed, spawn_key=(noise_stream,))`` (the run's ``payout`` stream).

The gains (the controller's schema, :mod:`lar_controller.params`), the set point
(``setpoint`` [m]) and the controller itself (``lar param set controller controller
ff_pid``; a model-based one needs ``gains``, its gain set's path, first or in the same
call) are ROS 2 parameters, validated in the set-parameters callback (the schema's
message is the ``reason``) and applied from the next tick; ``controller.npz`` records
the active controller at every tick.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from rcl_interfaces.msg import SetParametersResult

from lar_controller.errors import ControllerConfigError
from lar_controller.interface import Controller, ControllerContext
from lar_controller.manager import ControllerManager, TickInputs, params_from_ros, ros_defaults
from lar_controller.nodes.descriptors import READ_ONLY, node_descriptor, schema_descriptor
from lar_msgs import convert as cv
from lar_msgs import topics as tp
from lar_msgs.inbox import ClockMode
from lar_msgs.ros.node import LarNode, run_node

__all__ = ["ControllerNode", "main"]


class ControllerNode(LarNode):
    """The controller process."""

    def __init__(self) -> None:
        super().__init__("controller", describe=node_descriptor)
        p = self.declare_parameter
        name = str(p("controller", "none").value)
        rate = float(p("rate_hz", 10.0).value)
        W = np.asarray(p("winch_positions", [0.0] * 9).value, dtype=float).reshape(-1, 3)
        ctx = ControllerContext(W, np.asarray(p("setpoint", [0.0, 0.0, 175.0]).value, float),
                                rate, float(p("max_speed", 0.23).value),
                                float(p("max_accel", 5.0).value))
        self.clock = self.declare_clock()
        ss = np.random.SeedSequence(int(p("noise_seed", 0).value),
                                    spawn_key=(int(p("noise_stream", 2).value),))
        self.inputs = TickInputs(rate, float(p("drive_rate_hz", 500.0).value),
                                 float(p("gps_lag_s", 0.0).value))
        self.run_dir = str(p("run_dir", "").value)
        p("gains", "")  # a model-based controller's gain set (.npz path); settable with a switch
        self._configuring = False
        self.manager = ControllerManager(ctx, name, self._declare_schema,
                                         rng=np.random.default_rng(ss),
                                         payout_sigma=float(p("payout_sigma_m", 0.0).value),
                                         log=self.get_logger().error)
        self.clock_t = 0.0
        self.pub(tp.COMMANDS)
        self.door.expect.n_winches = len(W)  # load cells and drive batches: n tethers
        for topic, which in ((tp.GPS_PLATFORM, "platform"), (tp.GPS_AEROSTAT, "aerostat")):
            self.sub(topic, lambda m, w=which: self._put(self.inputs.fix, w, *cv.point_from_msg(m)))
        self.sub(tp.LOAD_CELLS, lambda m: self._put(self.inputs.cells,
                                                    *cv.load_cells_from_msg(m)))
        self.sub(tp.LEASH_FORCE, lambda m: self._put(self.inputs.leash,
                                                     *cv.vector3_from_msg(m)))
        self.sub(tp.WINCH_STATE, self._on_drive)
        self.sub(tp.CLOCK, self._on_clock)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        if self.clock is ClockMode.REALTIME:
            self.wall_timer(1.0 / rate, self._on_timer)

    # ------------------------------------------------------------ parameters
    def _declare_schema(self, ctrl: Controller) -> dict[str, object]:
        """Declare ``ctrl``'s schema as ROS parameters (once); its configure parameters."""
        self._configuring = True  # declaring runs the set-parameters callback
        specs = {s.name: s for s in getattr(ctrl, "schema", ())}
        try:
            values = {name: (self.get_parameter(name).value if self.has_parameter(name)
                             else self.declare_parameter(name, default,
                                                         schema_descriptor(specs[name])).value)
                      for name, default in ros_defaults(ctrl)}
        finally:
            self._configuring = False
        return params_from_ros(ctrl, values)

    def _on_set_parameters(self, params: list[Any]) -> SetParametersResult:
        if self._configuring:
            return SetParametersResult(successful=True)  # validated by configure()
        old = self.manager.name
        try:
            change = self.manager.apply_parameters(
                [(prm.name, prm.value) for prm in params], fixed=READ_ONLY,
                running=self.started, ignored=("use_sim_time",))
        except (ControllerConfigError, ValueError, TypeError, KeyError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        log = self.get_logger().info
        if change.switch_to is not None:
            log(f"switching {old} -> {change.switch_to} at the next tick")
        if change.changed or change.setpoint is not None:
            log(f"parameters changed: {list(change.changed)}"
                f"{' setpoint' if change.setpoint is not None else ''}")
        return SetParametersResult(successful=True)

    # ------------------------------------------------------------ inputs
    def _put(self, file: Any, *values: Any) -> None:
        file(*values)
        self._try_tick()

    def _on_drive(self, msg: Any) -> None:
        b = cv.winch_state_from_msg(msg)
        self._put(self.inputs.drive, b.t0, b.payout, b.payout_rate)

    def _on_clock(self, msg: Any) -> None:
        self.clock_t = cv.clock_from_msg(msg)
        self._try_tick()

    # ------------------------------------------------------------ ticks
    def _try_tick(self) -> None:
        if self.clock is not ClockMode.LOCKSTEP or not self.started:
            return
        for t_m, args in self.inputs.due():
            cmd = np.zeros(self.manager.context.n_tethers) if args is None \
                else self.manager.tick(t_m, *args)  # None: no fix yet, the drives hold
            self._pubs[tp.COMMANDS].publish(cv.commands_to_msg(cmd, round(t_m * self.inputs.rate)))

    def _on_timer(self) -> None:
        if (args := self.inputs.latest() if self.started else None) is not None:
            cmd = self.manager.tick(self.clock_t, *args)
            self._pubs[tp.COMMANDS].publish(cv.commands_to_msg(cmd))

    def close(self) -> None:
        """Write the control log (``controller.npz``) into ``run_dir``."""
        if self.run_dir:
            self.manager.log.save(Path(self.run_dir) / "controller.npz")


def main(args: list[str] | None = None) -> int:
    """Console script ``lar-controller-node``."""
    return run_node(ControllerNode, args)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
