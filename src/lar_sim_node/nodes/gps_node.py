"""GPS node: 10 Hz fixes of the platform and aerostat antennas (RTKnav on PC #2).

Thin shell over :class:`~lar_sim_node.devices.gps.GpsEmulator`: it feeds the truth samples
of each of the plant's window batches (``/lar/truth/batch``) to the emulator in order and
publishes the released fixes, stamped with their measurement time. Driven by the truth
stream in both clock modes (the truth is the sky the receivers see), so lockstep and
in-process runs draw the same noise.
"""

from __future__ import annotations

from typing import Any

from lar_msgs import convert as cv
from lar_msgs import topics as tp
from lar_msgs.ros.node import LarNode, run_node
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.devices.gps import GpsEmulator
from lar_sim_node.seeds import rng_for
from lar_sim_node.sim.loop import loop_timing

__all__ = ["GpsNode", "main"]


class GpsNode(LarNode):
    """The GPS emulator process (parameters: scenario, overrides, seed, latency_s, sigma_m)."""

    def __init__(self) -> None:
        super().__init__("gps")
        p = self.declare_parameter
        sc = load_scenario(str(p("scenario", "symmetric").value),
                           [o for o in p("overrides", [""]).value if o])
        seed = int(p("seed", -1).value)
        seed = sc.simulation.seed if seed < 0 else seed
        sigma = float(p("sigma_m", -1.0).value)
        tm = loop_timing(sc)
        self.gps = GpsEmulator(rng_for(seed, "gps"),
                               sigma=sc.simulation.gps_sigma if sigma < 0 else sigma,
                               rate_hz=tm.control_rate_hz,
                               latency=float(p("latency_s", 0.0).value))
        self.period_ns = cv.time_to_ns(tm.truth_every * tm.dt)  # truth sample spacing
        self.pub(tp.GPS_PLATFORM)
        self.pub(tp.GPS_AEROSTAT)
        self.sub(tp.TRUTH_BATCH, self._on_truth)

    def _on_truth(self, msg: Any) -> None:
        stamps, platform, aerostat = cv.truth_batch_from_msg(msg, self.period_ns)
        for ns, p, a in zip(stamps, platform, aerostat, strict=True):
            for fix in self.gps.push(cv.ns_to_time(ns), p, a):
                self._pubs[tp.GPS_PLATFORM].publish(cv.point_to_msg(fix.t, fix.platform))
                self._pubs[tp.GPS_AEROSTAT].publish(cv.point_to_msg(fix.t, fix.aerostat))


def main(args: list[str] | None = None) -> int:
    """Console script ``lar-gps-node``."""
    return run_node(GpsNode, args)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
