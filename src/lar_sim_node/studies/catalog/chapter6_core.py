"""Study ``chapter6-core``: the linear closed-loop study of chapter 6 (Tables 6.1, 6.2, 6.4,
6.5) on our model, ours beside the thesis.

The setting of the thesis' Simulink runs (Figure 6.12): the tether-only linear model of
``chapter6_may27.yaml`` (168 states, eq. 6.1) with the eq. 6.3 winches, the controllers
of :mod:`lar_controller` at 10, 100 or 2000 Hz through a zero-order hold
(:func:`lar_sim_node.studies.chapter6.simulate_linear`), driven by a leash-force record,
statistics after the first 30 s. One case per (controller, rate, preset):

* ``v0`` — no measurement noise; LQG designs with R_k ≈ 10⁻¹⁰ I (eq. 6.13) and the
  thesis' plant-only ``K`` (``lqgreg``);
* ``plant`` — GPS 5 mm and payout 1 mm noise (section 6.3.5), plant-only ``K``: the
  thesis' structure, but our Kalman filter is detuned automatically (docs/chapter6.md);
* ``df`` — our default LQG: ``K`` also acts on the estimated disturbance states
  (disturbance feedback) and the Kalman filter is detuned. **Not the thesis'
  controller**: its rows are not a reproduction (kind self-consistency, no Δ; the
  thesis' number of its own, different LQG is named in the note);
* ``noisy`` — PID, FF+LQG and FF+PID with the measurement noise.

The record: seed 0 is the shipped ``data/chapter6_may27_synthetic.csv``; seed k > 0 a new
realisation of the same Table 6.3 Gauss–Markov processes, drawn from its own stream
(independent of the other seeds' and of the run's measurement noise). ``--seeds N``
(default 3, also with ``--fast``) gives an ensemble over disturbance realisations and each
σ row its 95 % interval. None is the May 27, 2005 measurement.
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
    Verdict,
    ensemble,
    relative_verdict,
)
from lar_sim_node.studies.thesis import thesis_value

__all__ = ["STUDY", "aggregate", "cases", "run_case"]

SCENARIO = "chapter6_may27"
SKIP_S = 30.0
TOL = 0.2
"""σ of one record: the 600-s σ of one realisation of the Table 6.3 processes scatters by
±10–20 % from one realisation to the next (the spread over seeds that motivated the
studies' seed ensembles), and the thesis' May 27 record is one realisation."""
RECORD_STREAM = 63
"""Second entropy word of a seed's leash-force record (``SeedSequence([seed, 63])``), so
that the record of seed k is independent of the measurement noise, which
:func:`~lar_sim_node.studies.chapter6.simulate_linear` draws from ``default_rng(k)``."""

# (controller, rate [Hz], preset) → the thesis rows it stands beside
CASES: dict[tuple[str, float, str], tuple[str, ...]] = {
    ("none", 10.0, "v0"): ("table_6_1:none",),
    ("lqg", 10.0, "v0"): ("table_6_1:lqg_10hz", "table_6_2:lqg_10hz",
                          "table_6_4:lqg_10hz.noise_free"),
    ("lqg", 100.0, "v0"): ("table_6_1:lqg_100hz",),
    ("lqg", 2000.0, "v0"): ("table_6_1:lqg_2000hz", "table_6_4:lqg_2000hz.noise_free"),
    ("pid", 10.0, "v0"): ("table_6_2:pid_10hz", "table_6_4:pid_10hz.noise_free"),
    ("pid", 10.0, "noisy"): ("table_6_4:pid_10hz.noisy", "table_6_5:pid"),
    ("lqg", 10.0, "plant"): ("table_6_4:lqg_10hz.noisy", "table_6_5:lqg"),
    ("lqg", 10.0, "df"): ("table_6_4:lqg_10hz.noisy", "table_6_5:lqg"),
    ("lqg", 2000.0, "df"): ("table_6_4:lqg_2000hz.noisy",),
    ("ff_lqr", 10.0, "v0"): ("table_6_5:ff_lqr",),
    ("ff_lqg", 10.0, "noisy"): ("table_6_5:ff_lqg",),
    ("ff_pid", 10.0, "noisy"): ("table_6_5:ff_pid",),
}
SLOW_RATE_HZ = 2000.0
"""2000 Hz runs: 20 Python controller steps per 10 ms; 150 s (full), left out of --fast."""

NOTES = {
    "v0": "no measurement noise, R_k ≈ 1e-10 I (eq. 6.13), plant-only K (the thesis' lqgreg)",
    "plant": "thesis structure (plant-only K); our Kalman filter detuned (not eq. 6.16's 5 mm)",
    "df": "NOT the thesis' controller (disturbance feedback, detuned Kalman): no reproduction",
    "noisy": "GPS 5 mm, payout 1 mm (section 6.3.5)",
}


def _key(controller: str, rate: float, preset: str, seed: int) -> str:
    return f"{controller}_{rate:g}hz_{preset}/seed{seed}"


def cases(seeds: int, fast: bool) -> list[Case]:
    """One case per (controller, rate, preset, seed); ``fast``: 120 s, no 2000 Hz."""
    out = []
    for (ctrl, rate, preset) in CASES:
        if fast and rate >= SLOW_RATE_HZ:
            continue
        T = 120.0 if fast else (150.0 if rate >= SLOW_RATE_HZ else 600.0)
        for seed in range(max(1, seeds)):
            out.append(Case("chapter6-core", _key(ctrl, rate, preset, seed), SCENARIO,
                            controller=ctrl, seed=seed, duration_s=T,
                            options=(("rate_hz", rate), ("preset", preset))))
    return out


def _design_options(ctrl: str, rate: float, preset: str) -> Any:
    from lar_sim_node.design.gain_design import DesignOptions

    if preset == "v0":
        return DesignOptions(sigma_gps=1e-5, sigma_u=1e-5, disturbance_feedback=False,
                             accel_weight=0.0 if rate <= 10.0 else 1e-2)
    if preset == "plant":
        return DesignOptions(disturbance_feedback=False)
    return None  # the defaults (df for lqg, detuned Kalman)


def _record(sc: Any, seed: int, duration: float) -> Any:
    from lar_controller.design.gauss_markov import TABLE_6_3
    from lar_sim_node.studies.chapter6 import gauss_markov_record, read_force_record

    if seed == 0:
        return read_force_record(str(sc.leash_force.series_file))
    rng = np.random.default_rng(np.random.SeedSequence([seed, RECORD_STREAM]))
    return gauss_markov_record(TABLE_6_3, duration=duration + 10.0, rate_hz=10.0,
                               mass=sc.platform.mass, mean_N=sc.leash_force.steady,
                               rng=rng, fade_in_s=20.0)


def run_case(case: Case) -> dict[str, Any]:
    """Design (if needed) and simulate one controller on the linear model; σ and maxima."""
    from lar_sim_node.analysis.linearize import linearize
    from lar_sim_node.config.loader import load_scenario
    from lar_sim_node.design.gain_design import design_for_scenario
    from lar_sim_node.studies.chapter6 import closed_loop_spectral_radius, simulate_linear

    sc = load_scenario(case.scenario, list(case.overrides))
    lm = linearize(sc)
    ctrl, rate, preset = case.controller or "none", float(case.option("rate_hz")), \
        str(case.option("preset"))
    pid = {k: float(sc.controller[k]) for k in ("kp", "ki", "kd")}  # type: ignore[arg-type]
    params = {**pid, "ff_mode": "payout"} if ctrl == "ff_pid" else pid if ctrl == "pid" else None
    gains = None
    if ctrl not in ("none", "pid"):
        kind = {"ff_lqr": "ff_lqg", "lqr": "lqg"}.get(ctrl, ctrl)
        gains, _ = design_for_scenario(sc, kind, rate_hz=rate, lm=lm,
                                       options=_design_options(ctrl, rate, preset))
    noise = preset != "v0"
    run = simulate_linear(lm, ctrl, _record(sc, case.seed, case.duration_s), rate_hz=rate,
                          duration=case.duration_s, gains=gains, params=params,
                          seed=case.seed, gps_sigma=sc.simulation.gps_sigma if noise else 0.0,
                          payout_sigma=sc.simulation.payout_sigma if noise else 0.0,
                          step_s=0.0005 if rate > 100 else None)
    st = run.stats(skip_s=SKIP_S)
    st["closed_loop_max_abs_eig"] = None if ctrl == "none" else closed_loop_spectral_radius(
        lm, ctrl, rate_hz=rate, gains=gains, params=params)
    return dict(st)


def _group(results: Mapping[str, CaseResult]) -> dict[tuple[str, float, str], list[CaseResult]]:
    out: dict[tuple[str, float, str], list[CaseResult]] = {}
    for r in results.values():
        c = r.case
        out.setdefault((c.controller or "none", float(c.option("rate_hz")),
                        str(c.option("preset"))), []).append(r)
    return out


def aggregate(results: Mapping[str, CaseResult], out_dir: Path) -> StudyReport:
    """One table per thesis table (σ x, y, z, ensemble over seeds); a bar chart of σ_z."""
    notes = [f"case {k} failed: {r.error}" for k, r in results.items() if not r.ok]
    rows: dict[str, list[Row]] = {t: [] for t in ("table_6_1", "table_6_2", "table_6_4",
                                                  "table_6_5")}
    bars: list[tuple[str, float, float]] = []
    for (ctrl, rate, preset), rs in _group(results).items():
        ok = [r.values for r in rs if r.ok]
        if not ok:
            continue
        sig = np.array([v["sigma_mm"] for v in ok])  # type: ignore[index]
        label = f"{ctrl} {rate:g} Hz ({preset})"
        bar_ref = float("nan")
        for ref in CASES.get((ctrl, rate, preset), ()):
            table, key = ref.split(":")
            bar_ref = thesis_value(table, f"{key}.sigma_z").value
            for k, ax in enumerate("xyz"):
                mean, ci = ensemble(sig[:, k].tolist())
                thesis = thesis_value(table, f"{key}.sigma_{ax}").value
                if preset == "df":
                    rows[table].append(Row(
                        f"σ_{ax}, {label}", "mm", mean, RowKind.SELF_CONSISTENCY,
                        Verdict.MISSING_INPUT, ci95=ci,
                        note=f"{NOTES[preset]}; the thesis' own LQG: {thesis:g} mm"))
                    continue
                rows[table].append(Row(
                    f"σ_{ax}, {label}", "mm", mean, RowKind.THESIS_SIMULATION,
                    relative_verdict(mean, thesis, TOL, ci95=ci), ci95=ci, reference=thesis,
                    note=f"{NOTES[preset]}; ±{100 * TOL:.0f} %: one record's σ scatters "
                         "±10–20 %; synthetic Table 6.3 record, not May 27"))
        if preset == "df":  # not the thesis' controller: no thesis bar beside it
            label, bar_ref = label + " *", float("nan")
        bars.append((label, float(sig[:, 2].mean()), bar_ref))
    captions = {"table_6_1": "Table 6.1: discrete LQG, no measurement noise",
                "table_6_2": "Table 6.2: 10 Hz LQG and PID, no measurement noise",
                "table_6_4": "Table 6.4: with measurement noise (and without)",
                "table_6_5": "Table 6.5: 10 Hz feedforward + feedback"}
    tables = tuple(ReportTable(captions[t], tuple(r), "linear study, tether-only model")
                   for t, r in rows.items() if r)
    fig = _bar_figure(bars, out_dir) if bars else None
    lqg = [r for r in rows["table_6_4"] if r.label.startswith("σ_z, lqg 10 Hz (plant)")]
    pid = [r for r in rows["table_6_4"] if r.label.startswith("σ_z, pid 10 Hz (noisy)")]
    head = ("σ_z at 10 Hz with noise: " + ", ".join(
        f"{r.label.split(', ')[1]} {r.ours:.1f} mm (thesis {r.reference:g})"
        for r in lqg + pid) if lqg or pid else "chapter-6 linear study")
    return StudyReport(tables, (fig,) if fig else (), head, tuple(notes))


def _bar_figure(bars: list[tuple[str, float, float]], out_dir: Path) -> Path:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9.0, 4.5))
    ax = fig.subplots()
    x = np.arange(len(bars))
    ax.bar(x - 0.2, [b[1] for b in bars], 0.4, label="ours (linear study)")
    ax.bar(x + 0.2, [b[2] for b in bars], 0.4, label="thesis (Tables 6.1–6.5)")
    ax.set_xticks(x, [b[0] for b in bars], rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("platform σ_z [mm]")
    ax.legend(fontsize=8)
    ax.grid(True, axis="y", alpha=0.3)
    if any(b[0].endswith(" *") for b in bars):
        fig.text(0.01, 0.01, "* not the thesis' controller (LQG with disturbance feedback): "
                 "no thesis bar", fontsize=7)
    fig.suptitle("Chapter 6 controllers on the linear tether-only model (σ_z)")
    fig.tight_layout()
    path = out_dir / "chapter6_sigma_z.png"
    fig.savefig(path, dpi=110)
    return path


STUDY = Study(
    id="chapter6-core",
    title="Chapter 6 linear study: LQG, PID, feedforward at 10/100/2000 Hz",
    reproduces=("Table 6.1", "Table 6.2", "Table 6.4", "Table 6.5"),
    cases=cases,
    run_case=run_case,
    aggregate=aggregate,
    fast=False,
    default_seeds=3,
    tags=("linear", "control"),
)
