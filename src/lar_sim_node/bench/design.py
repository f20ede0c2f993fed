"""``lar bench design``: cost of the chapter-6 design pipeline and of one LQG step.

Two figures for the reference system (``config/scenarios/chapter6_may27.yaml``, 3×10
tethers: 168 tether states, 177 with the winches, 181 with the shaping filter):

* ``linearize_s`` + ``design_ff_lqg_s`` = ``design_total_s`` — central-difference
  linearisation (eq. 3.33) and the FF+LQG design (ZOH, LQR, Kalman filter with the
  Table 6.3 shaping filter, Friedland gain) at 10 Hz; target < 30 s;
* ``lqg_step_us`` — median wall time of one :meth:`LqgController.update` with the
  designed gains (measurement update, feedback, limits, prediction) at 10 Hz; target
  < 1000 µs.

Timed once (no repetition of the design); the machine's load shows in the figures.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from lar_controller.bench import median_update_us
from lar_controller.interface import Measurement
from lar_controller.registry import make_controller
from lar_sim_node.analysis.linearize import linearize
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.config.search import shipped_config_dir
from lar_sim_node.design.gain_design import design_for_scenario
from lar_sim_node.sim.loop import controller_context

__all__ = ["REFERENCE", "run"]

REFERENCE = shipped_config_dir() / "scenarios" / "chapter6_may27.yaml"
"""The reference scenario of chapter 6."""


def _step_us(gains: object, scenario: object, repeats: int = 2000) -> float:
    ctx = controller_context(scenario)  # type: ignore[arg-type]
    c = make_controller("ff_lqg")
    c.configure(ctx, {"gains": gains})
    rng = np.random.default_rng(0)
    n = ctx.n_tethers
    r0 = np.asarray(ctx.setpoint, float)
    F0 = np.asarray(gains.leash_force, float)  # type: ignore[attr-defined]
    ms = [Measurement(t=0.1 * k, platform_position=r0 + 0.01 * rng.standard_normal(3),
                      aerostat_position=np.full(3, np.nan),
                      payout=0.01 * rng.standard_normal(n), payout_rate=np.zeros(n),
                      tether_tension=np.zeros(n), leash_tension=float(np.linalg.norm(F0)),
                      leash_force=F0 + 20.0 * rng.standard_normal(3))
          for k in range(repeats)]
    return median_update_us(c, ms)


def run(scenario: str | Path = REFERENCE) -> dict[str, object]:
    """Time linearize + FF+LQG design, and one 10 Hz FF+LQG update.

    Returns
    -------
    dict
        ``linearize_s``, ``design_ff_lqg_s``, ``design_total_s`` (target < 30 s),
        ``lqg_step_us`` (target < 1000 µs), the model sizes and the targets.
    """
    sc = load_scenario(scenario, ["controller.rate_hz=10"])
    t0 = time.perf_counter()
    lm = linearize(sc)
    t1 = time.perf_counter()
    gains, _ = design_for_scenario(sc, "ff_lqg", rate_hz=10.0, lm=lm)
    t2 = time.perf_counter()
    step = _step_us(gains, sc)
    return {"scenario": sc.name, "n_states": lm.n_states, "n_aug": gains.n_aug,
            "n_estimator": int(gains.Ad.shape[0]), "linearize_s": t1 - t0,
            "design_ff_lqg_s": t2 - t1, "design_total_s": t2 - t0,
            "design_target_s": 30.0, "lqg_step_us": step, "lqg_step_target_us": 1000.0,
            "design_ok": (t2 - t0) < 30.0, "lqg_step_ok": step < 1000.0}
