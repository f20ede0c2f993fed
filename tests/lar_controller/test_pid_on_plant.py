"""The field PID against the simulator's nonlinear plant (calm scenario): sign and convergence.

Integration test through the fixed Plant API (perfect winches: the payout integrates the
command over each 1 ms step). A 0.3 m north / 0.2 m down set-point step must be reached.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from lar_controller.interface import Measurement
from lar_controller.registry import make_controller

pytestmark = pytest.mark.slow


def test_pid_reaches_setpoint_step_on_plant() -> None:
    from lar_sim_node.config.loader import load_scenario, resolve_scenario_path
    from lar_sim_node.plant import Plant
    from lar_sim_node.sim.loop import controller_context

    sc = load_scenario(resolve_scenario_path("calm"))
    plant = Plant(sc, seed=0, duration=50.0)
    out = plant.advance(np.zeros((1, plant.n_tethers)), np.zeros((1, plant.n_tethers)))
    r0 = out.platform_position[-1].copy()
    ctx = dataclasses.replace(controller_context(sc), setpoint=r0 + np.array([0.3, 0.0, -0.2]))
    c = make_controller("pid")
    c.configure(ctx, {})
    n = plant.n_tethers
    u, ud = np.zeros(n), np.zeros(n)

    def meas() -> Measurement:
        return Measurement(t=float(out.t[-1]), platform_position=out.platform_position[-1],
                           aerostat_position=out.aerostat_position[-1], payout=u.copy(),
                           payout_rate=ud.copy(), tether_tension=out.tether_tension_top[-1],
                           leash_tension=float(out.leash_tension[-1]),
                           leash_force=out.leash_force_platform[-1])

    c.activate(meas())
    t = np.arange(100)[:, None] * 1e-3
    errors = []
    for _ in range(450):  # 45 s at 10 Hz
        ud = c.update(meas(), 0.1)
        out = plant.advance(u + ud * t, np.repeat(ud[None, :], 100, axis=0))
        u = u + ud * 0.1
        errors.append(np.linalg.norm(out.platform_position[-1] - ctx.setpoint))
    assert errors[0] > 0.3
    assert errors[-1] < 0.005  # within 5 mm after 45 s
    assert max(errors[-50:]) < 0.01
