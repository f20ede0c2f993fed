"""Study ``linear-vs-nonlinear``: the linear model against the nonlinear plant (Figures 3.8,
6.6, 6.8).

Four comparisons, one case each; each overlays the platform's x, y, z deviation from
equilibrium of the linear model (:func:`lar_sim_node.analysis.linearize.linearize`,
eq. 3.33) and of the nonlinear plant (:class:`lar_sim_node.plant.Plant`, 1 ms steps):

* ``fig3_8_full`` — Figure 3.8: zero-input response of the **complete** model (186
  states) at the symmetric configuration in a steady 5 m/s wind, the platform displaced
  by 0.05 m in x, y and z (section 3.8.1); linear: ``x(t) = e^{At} x₀``;
* ``fig3_8_tether`` — the same on the **tether-only** model (168 states, the leash force
  held at its equilibrium value; eq. 6.1), which the thesis does not show;
* ``fig6_6`` — Figure 6.6: no control, tether-only, driven by the leash-force record of
  ``chapter6_may27.yaml`` (the SYNTHETIC Table 6.3 record: the May 27 record is not
  available); linear: :func:`~lar_sim_node.studies.chapter6.simulate_linear`, nonlinear:
  :func:`~lar_sim_node.sim.loop.run_in_process`;
* ``fig6_8`` — Figure 6.8: the same with one feedback gain in both loops. The thesis
  used a full-state LQR (Q = 10⁶ I, R = I); the nonlinear loop has no full state, so
  both loops run our 10 Hz LQG with the thesis' plant-only ``K`` (the same ``dlqr`` as
  that LQR; ``disturbance_feedback=False``), its Kalman filter designed for a 2 cm GPS
  noise, and noise-free measurements. It is the same controller in both loops, not the
  thesis' controller.

Rows: RMS(linear − nonlinear) / RMS(nonlinear) per axis (target 0), and
σ_linear/σ_nonlinear (target 1). Every row is *self-consistency* (docs/definitions.md: our
model against itself), with no reference and no Δ: the thesis prints no number for these
comparisons. For Figure 3.8 it states only that its own two models agree ("excellent
agreement", quoted in the row note) without a criterion; Figures 6.6 and 6.8 run here on
the synthetic Table 6.3 record, not the May 27 measurement. The verdict of a row says
whether our two models agree within the tolerance in its note (ours, guided by the thesis'
words); the study's verdict is SELF-CONSISTENT when all do.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from lar_sim_node.studies.base import (
    Case,
    CaseResult,
    ReportTable,
    Row,
    RowKind,
    Study,
    StudyReport,
    relative_verdict,
)
from lar_sim_node.studies.thesis import thesis_value

__all__ = ["STUDY", "aggregate", "cases", "run_case"]

SYMMETRIC = "symmetric"
CH6 = "chapter6_may27"
SAMPLE_S = 0.05
"""Comparison grid [s] (20 Hz: well above the 2 Hz tether mode)."""
KG_SIGMA_GPS_M = 0.02
"""σ_GPS assumed by the Kalman filter of ``fig6_8`` [m] (noise-free measurements)."""

TOLERANCES: dict[str, tuple[float, str]] = {
    "fig3_8_full": (0.10, "our linear vs our nonlinear model; section 3.8.1 says only 'The "
                          "results show excellent agreement between the zero-input response "
                          "of the nonlinear and linear models' (no criterion): 10 % is ours"),
    "fig3_8_tether": (0.10, "our linear vs our nonlinear model; not in the thesis; same 10 % "
                            "as Figure 3.8"),
    "fig6_6": (0.25, "our linear vs our nonlinear model on the synthetic Table 6.3 record; "
                     "the thesis: linear 'slightly' under (x, y) / over (z), 'not "
                     "significant' (no number): 25 % is ours"),
    "fig6_8": (0.25, "our linear vs our nonlinear model on the synthetic Table 6.3 record; "
                     "the thesis: 'consistent with the uncontrolled case' (no number): 25 % "
                     "is ours"),
}
"""Relative tolerance [-] of each case's rows and where it comes from (the row note)."""


def cases(seeds: int, fast: bool) -> list[Case]:
    """Four deterministic cases (``seeds`` unused); ``fast`` shortens the runs."""
    u = thesis_value("figure_3_8", "wind_speed").value
    wind = (f"wind.speed_mps={u}", "wind.turbulence_intensity=0.0")
    t_zero, t_forced = (10.0, 60.0) if fast else (30.0, 300.0)
    quiet = ("simulation.gps_sigma_m=0.0", "simulation.payout_sigma_m=0.0")
    return [
        Case("linear-vs-nonlinear", "fig3_8_full", SYMMETRIC, wind, duration_s=t_zero,
             options=(("kind", "zero_input"), ("full", True))),
        Case("linear-vs-nonlinear", "fig3_8_tether", SYMMETRIC, wind, duration_s=t_zero,
             options=(("kind", "zero_input"), ("full", False))),
        Case("linear-vs-nonlinear", "fig6_6", CH6, quiet, controller="none",
             duration_s=t_forced, options=(("kind", "forced"),)),
        Case("linear-vs-nonlinear", "fig6_8", CH6, quiet, controller="lqg",
             duration_s=t_forced, options=(("kind", "forced"),)),
    ]


def _zero_input(case: Case) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, linear, nonlinear) platform deviations [s, m] of the zero-input response."""
    import scipy.linalg

    from lar_sim_node.analysis.linearize import linearize, tether_only
    from lar_sim_node.config.loader import load_scenario
    from lar_sim_node.plant import Plant, build_scenario_wind

    sc = load_scenario(case.scenario, list(case.overrides))
    full = bool(case.option("full"))
    lm = linearize(sc, full=full)
    model_sc = sc if full else tether_only(sc)
    T = case.duration_s
    plant = Plant(model_sc, wind=build_scenario_wind(model_sc, duration=T, steady=True),
                  duration=T)
    rows = lm.platform_rows[[1, 3, 5]]
    dx = np.zeros(lm.n_states)
    dx[rows] = thesis_value("figure_3_8", "initial_offset").value
    plant.set_state(plant.state + dx, t=0.0)
    n = round(T / plant.dt)
    nt = plant.n_tethers
    out = plant.advance(np.zeros((n, nt)), np.zeros((n, nt)))
    t = np.arange(0.0, T + 1e-9, SAMPLE_S)
    nonlin = np.column_stack([np.interp(t, np.r_[0.0, out.t],
                                        np.r_[dx[rows[k]] + lm.x0[rows[k]],
                                              out.platform_position[:, k]]) - lm.x0[rows[k]]
                              for k in range(3)])
    step = scipy.linalg.expm(lm.A * SAMPLE_S)
    x = dx.copy()
    lin = np.empty((len(t), 3))
    for i in range(len(t)):
        lin[i] = x[rows]
        x = step @ x
    return t, lin, nonlin


def _forced(case: Case) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict[str, float]]:
    """(t, linear, nonlinear, extra) platform deviations [s, m] under the leash record."""
    import dataclasses

    from lar_sim_node.analysis.linearize import linearize
    from lar_sim_node.config.loader import load_scenario
    from lar_sim_node.design.gain_design import DesignOptions, design_for_scenario
    from lar_sim_node.sim.loop import run_in_process
    from lar_sim_node.studies.chapter6 import read_force_record, simulate_linear

    sc = load_scenario(case.scenario, list(case.overrides))
    lm = linearize(sc)
    name = case.controller or "none"
    gains = None
    params: dict[str, object] = {}
    if name == "lqg":
        q = thesis_value("figure_6_8", "q_output_weight").value
        gains, _ = design_for_scenario(sc, "lqg", rate_hz=10.0, lm=lm, options=DesignOptions(
            q=q, sigma_gps=KG_SIGMA_GPS_M, disturbance_feedback=False))
        params = {"gains": gains}
    rec = read_force_record(str(sc.leash_force.series_file))
    T = case.duration_s
    lin = simulate_linear(lm, name, rec, rate_hz=10.0, duration=T, gains=gains,
                          gps_sigma=0.0, payout_sigma=0.0)
    nl = run_in_process(dataclasses.replace(sc), duration=T, controller=name,
                        controller_params=params)
    h = nl.histories
    t = np.arange(0.0, T - 1.0 + 1e-9, SAMPLE_S)
    y_lin = np.column_stack([np.interp(t, lin.t, lin.y[:, k]) for k in range(3)])
    y_nl = np.column_stack([np.interp(t, h["t"], h["platform_position"][:, k])
                            - lm.platform_position[k] for k in range(3)])
    extra = {"max_payout_rate_linear_mps": float(np.abs(lin.payout_rate).max()),
             "max_payout_rate_nonlinear_mps": float(np.abs(h["payout_rate"]).max())}
    return t, y_lin, y_nl, extra


def run_case(case: Case) -> dict[str, Any]:
    """Run both models of ``case``; return the comparison and the sampled histories."""
    extra: dict[str, float] = {}
    if case.option("kind") == "zero_input":
        t, lin, nl = _zero_input(case)
    else:
        t, lin, nl, extra = _forced(case)
    skip = t >= (0.0 if case.option("kind") == "zero_input" else 30.0 if t[-1] > 120 else 10.0)
    d = lin[skip] - nl[skip]
    nl_c = nl[skip] - (nl[skip].mean(axis=0) if case.option("kind") != "zero_input" else 0.0)
    rms_nl = np.sqrt(np.mean(nl_c ** 2, axis=0))
    return {"t": t.tolist(), "linear_m": lin.tolist(), "nonlinear_m": nl.tolist(),
            "rel_rms_diff": (np.sqrt(np.mean(d ** 2, axis=0)) / rms_nl).tolist(),
            "sigma_ratio": (lin[skip].std(axis=0) / nl[skip].std(axis=0)).tolist(),
            "sigma_nonlinear_mm": (1e3 * nl[skip].std(axis=0)).tolist(), **extra}


def aggregate(results: Mapping[str, CaseResult], out_dir: Path) -> StudyReport:
    """One table per comparison; overlay figures of x, y, z."""
    notes = [f"case {k} failed: {r.error}" for k, r in results.items() if not r.ok]
    tables, figures = [], []
    titles = {"fig3_8_full": "Figure 3.8: zero-input response, complete model",
              "fig3_8_tether": "Zero-input response, tether-only model (not in the thesis)",
              "fig6_6": "Figure 6.6: no control, tether-only, leash-force record",
              "fig6_8": "Figure 6.8: one feedback gain in both loops (our plant-only LQG)"}
    for key, title in titles.items():
        r = results.get(key)
        if r is None or not r.ok:
            continue
        v = r.values or {}
        tol, why = TOLERANCES[key]
        rows = []
        for k, ax in enumerate("xyz"):
            rows.append(Row(f"RMS(lin − nonlin)/RMS(nonlin), {ax} (target 0)", "-",
                            v["rel_rms_diff"][k], RowKind.SELF_CONSISTENCY,
                            relative_verdict(v["rel_rms_diff"][k], 0.0, tol), note=why))
        for k, ax in enumerate("xyz"):
            rows.append(Row(f"σ_linear/σ_nonlinear, {ax} (target 1)", "-", v["sigma_ratio"][k],
                            RowKind.SELF_CONSISTENCY,
                            relative_verdict(v["sigma_ratio"][k], 1.0, tol),
                            note=f"{why}; σ_nonlinear = {v['sigma_nonlinear_mm'][k]:.1f} mm"))
        cap = ("synthetic Table 6.3 record, not the May 27 measurement" if "6_" in key else
               "steady 5 m/s wind, platform displaced 0.05 m in x, y, z")
        if key == "fig6_8":
            cap += (f"; largest payout rate linear {v['max_payout_rate_linear_mps']:.3f}, "
                    f"nonlinear {v['max_payout_rate_nonlinear_mps']:.3f} m/s (thesis LQR: "
                    f"below {thesis_value('figure_6_8', 'max_winch_speed').value:g})")
        tables.append(ReportTable(title, tuple(rows), cap))
        figures.append(_overlay(key, title, v, out_dir))
    worst = max((max(r.values["rel_rms_diff"]) for r in results.values() if r.ok),  # type: ignore[index]
                default=float("nan"))
    head = f"largest RMS(linear − nonlinear)/RMS over all cases and axes: {worst:.2f}"
    return StudyReport(tuple(tables), tuple(figures), head, tuple(notes))


def _overlay(key: str, title: str, v: Mapping[str, Any], out_dir: Path) -> Path:
    from matplotlib.figure import Figure

    t = np.asarray(v["t"])
    lin, nl = 1e3 * np.asarray(v["linear_m"]), 1e3 * np.asarray(v["nonlinear_m"])
    fig = Figure(figsize=(8.0, 7.0))
    axes = fig.subplots(3, 1, sharex=True)
    for k, ax in enumerate(axes):
        ax.plot(t, nl[:, k], lw=1.0, label="nonlinear")
        ax.plot(t, lin[:, k], "--", lw=1.0, label="linear")
        ax.set_ylabel(f"platform {'xyz'[k]} [mm]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path = out_dir / f"{key}.png"
    fig.savefig(path, dpi=110)
    return path


STUDY = Study(
    id="linear-vs-nonlinear",
    title="Linear model against the nonlinear plant: zero input, no control, one gain",
    reproduces=("Figure 3.8", "Figure 6.6", "Figure 6.8"),
    cases=cases,
    run_case=run_case,
    aggregate=aggregate,
    fast=True,
    default_seeds=1,
    tags=("linear",),
)
