"""Study ``passive-statics``: the means of Tables 4.2, 4.4 and 4.7 from the static equilibrium.

Each case is the static equilibrium (section 3.7, :func:`~lar_sim_node.statics.
equilibrium.solve_static`, rigid-body aerostat trimmed at its own height) in a steady
wind:

* the four 2004 flights (``config/scenarios/flight_2004_*.yaml``, Tables 4.1/4.2) in
  their mean wind: aerostat position, leash angle γ (platform → leash top from the
  vertical, Figure 4.1), T_L (the force at the aerostat/leash load cell) and the top
  tensions of the tethers;
* the four conditions of Table 4.6 × the two aerostats of Table 4.5 (``sphere``,
  ``streamlined_light``) on the ``symmetric`` scenario with the 6-mm tethers (section
  4.3.3 quotes their ultimate load), winch 1 upwind ("the wind direction is along tether
  1", section 4.3.3) and U at the aerostat (the thesis does not say where; the height is
  iterated to the aerostat's).

Kinds: Table 4.2 and Table 4.4 'Exp.' are measured (*validation*); Table 4.4 'Sim.' and
Table 4.7 are the thesis' model (*thesis simulation*). A static mean is compared with a
dynamic simulation's or flight's mean: tolerances are said per table in the row notes.
"""

from __future__ import annotations

import math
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
    relative_verdict,
)
from lar_sim_node.studies.thesis import thesis_value

__all__ = ["STUDY", "aggregate", "cases", "run_case"]

ID = "passive-statics"
FLIGHTS = {"flight_1": "flight_2004_03_11", "flight_2": "flight_2004_03_23",
           "flight_3": "flight_2004_04_21", "flight_4": "flight_2004_06_15"}
AEROSTATS = {"sphere": "sphere", "streamlined": "streamlined_light"}
T47_CASES = ("case_1", "case_2", "case_3", "case_4")
DESIGN_SCENARIO = "symmetric"
DESIGN_OVERRIDES = ("tether=plasma_6mm", "geometry.first_winch_bearing_deg=0.0",
                    "wind.direction_deg=180.0", "wind.turbulence_intensity=0.0")


def cases(seeds: int, fast: bool) -> list[Case]:
    """4 flights + 4 Table 4.6 conditions × 2 aerostats, all deterministic."""
    out = [Case(ID, f"table_4_2/{f}", scenario=name, options=(("flight", f),))
           for f, name in FLIGHTS.items()]
    for c in T47_CASES:
        ze = thesis_value("table_4_6", f"{c}.zenith").value
        az = thesis_value("table_4_6", f"{c}.azimuth").value
        U = thesis_value("table_4_6", f"{c}.wind_speed").value
        for shape, part in AEROSTATS.items():
            ov = (f"aerostat={{name: {part}}}", *DESIGN_OVERRIDES, f"geometry.zenith_deg={ze}",
                  f"geometry.azimuth_deg={az}", f"wind.speed_mps={U}")
            out.append(Case(ID, f"table_4_7/{c}/{shape}", scenario=DESIGN_SCENARIO,
                            overrides=ov, options=(("case", c), ("aerostat", shape))))
    return out


def _static(sc: Any) -> dict[str, Any]:
    from lar_sim_node.plant import build_scenario_wind
    from lar_sim_node.statics.equilibrium import solve_static

    wind = build_scenario_wind(sc, duration=1.0, steady=True)
    st = solve_static(sc, wind=wind.mean_velocity)
    a = st.aerostat
    if a is None:
        raise ValueError(f"{sc.name}: no rigid-body aerostat in the static solution")
    d = a.attachment - st.platform_position
    cm = a.attachment + a.cm_offset
    return {"cm": cm.tolist(), "attachment": a.attachment.tolist(),
            "platform": st.platform_position.tolist(),
            "leash_angle_deg": math.degrees(math.atan2(math.hypot(d[0], d[1]), d[2])),
            "T_L": float(np.linalg.norm(a.force)),
            "T": st.tether_tension_top.tolist(), "max_residual_N": st.max_residual_N}


def run_case(case: Case) -> dict[str, Any]:
    """The static equilibrium of one case.

    Returns
    -------
    dict
        ``cm``, ``attachment``, ``platform`` [m] (world, X north, Y west, Z up),
        ``leash_angle_deg`` [deg], ``T_L`` [N] (force at the leash top), ``T`` [N] (top
        tension of each tether), ``max_residual_N`` [N]; Table 4.7 cases also
        ``U_height_m`` [m], the height where U applies (the aerostat's cm).
    """
    from lar_sim_node.config.loader import default_config_dir, load_scenario

    path = default_config_dir() / "scenarios" / f"{case.scenario}.yaml"
    if case.option("flight") is not None:
        return _static(load_scenario(path, case.overrides))
    sc = load_scenario(path, case.overrides)
    h = sc.geometry.platform_target()[2] + sc.leash_length  # first guess: leash vertical
    out: dict[str, Any] = {}
    for _ in range(3):  # U at the aerostat: fixed point on its height (converges in 2)
        sc = load_scenario(path, (*case.overrides, f"wind.reference_height_m={h:.3f}"))
        out = _static(sc)
        moved, h = abs(out["cm"][2] - h), out["cm"][2]
        if moved < 0.05:
            break
    out["U_height_m"] = h
    return out


# --- aggregation ---------------------------------------------------------------------------
def _thesis_miss(flight: str, key: str) -> float:
    """The thesis' own |Sim./Exp. − 1| of a Table 4.4 row (its model-vs-flight spread)."""
    e = thesis_value("table_4_4", f"{flight}.{key}.exp").value
    s = thesis_value("table_4_4", f"{flight}.{key}.sim").value
    return abs(s / e - 1.0)


def _turbulence_tol(flight: str) -> float:
    """(σ_U/U)² of the flight (Table 4.2): the bias of a mean drag-like force in turbulent
    wind against the force in the mean wind (∝ U², mean of (U + u)² = U²(1 + TI²))."""
    return thesis_value("table_4_2", f"{flight}.turbulence_intensity").value ** 2


def _table_4_2(res: Mapping[str, dict[str, Any]]) -> ReportTable:
    tol = _thesis_miss("flight_1", "T_L")
    rows = []
    for f in FLIGHTS:
        v = res.get(f"table_4_2/{f}")
        if v is None:
            continue
        for k, ours in (("T_L", v["T_L"]), *((f"T_{i + 1}", t) for i, t in enumerate(v["T"]))):
            ref = thesis_value("table_4_2", f"{f}.{k}")
            rows.append(Row(f"{f} {k}", ref.unit, float(ours), RowKind.VALIDATION,
                            relative_verdict(float(ours), ref.value, tol), reference=ref.value,
                            note=f"tolerance {100 * tol:.1f} %: the thesis' own worst mean-T_L "
                                 "miss (Table 4.4, flight 1)"))
    return ReportTable("Table 4.2: mean tensions of the 2004 flights (static, mean wind)",
                       tuple(rows), "ours: static equilibrium in the flight's mean wind; "
                       "the thesis: measured 15-min means")


def _table_4_4(res: Mapping[str, dict[str, Any]]) -> ReportTable:
    rows = []
    for f in ("flight_1", "flight_3"):
        v = res.get(f"table_4_2/{f}")
        if v is None:
            continue
        cm, at = np.asarray(v["cm"]), np.asarray(v["attachment"])
        span = float(np.linalg.norm(cm - at))
        quantities = (("x_a", cm[0]), ("y_a", cm[1]), ("z_a", cm[2]),
                      ("leash_angle", v["leash_angle_deg"]), ("T_L", v["T_L"]))
        for key, ours in quantities:
            for col, kind in (("exp", RowKind.VALIDATION), ("sim", RowKind.THESIS_SIMULATION)):
                ref = thesis_value("table_4_4", f"{f}.{key}.{col}")
                if key == "z_a":
                    tol = 0.5 * span / abs(ref.value)
                    why = (f"±{0.5 * span:.1f} m: half the cm–leash-top span (where the GPS "
                           "sits on the hull is not stated)")
                elif col == "exp":
                    tol = _thesis_miss(f, key)
                    why = f"the thesis' own miss on this row ({100 * tol:.1f} %)"
                else:
                    tol = _turbulence_tol(f)
                    why = (f"(σ_U/U)² = {100 * tol:.1f} %: mean in turbulence vs static in the "
                           "mean wind")
                rows.append(Row(f"{f} {key} vs {'measured' if col == 'exp' else 'thesis sim.'}",
                                ref.unit, float(ours), kind,
                                relative_verdict(float(ours), ref.value, tol),
                                reference=ref.value, note=f"tolerance {why}"))
    return ReportTable("Table 4.4: mean aerostat position, leash angle and T_L (flights 1, 3)",
                       tuple(rows), "ours: aerostat cm of the static equilibrium; γ from the "
                       "platform → leash-top chord (Figure 4.1)")


def _table_4_7(res: Mapping[str, dict[str, Any]]) -> ReportTable:
    from lar_sim_node.config.loader import default_config_dir, load_scenario

    ti = load_scenario(default_config_dir() / "scenarios" / f"{DESIGN_SCENARIO}.yaml"
                       ).wind.turbulence_intensity
    tol = ti**2
    rows = []
    for c in T47_CASES:
        for shape in AEROSTATS:
            v = res.get(f"table_4_7/{c}/{shape}")
            if v is None:
                continue
            for k, ours in (("T_L", v["T_L"]),
                            *((f"T_{i + 1}", t) for i, t in enumerate(v["T"]))):
                ref = thesis_value("table_4_7", f"{c}.{shape}.{k}")
                note = (f"tolerance (σ_U/U)² = {100 * tol:.1f} % (the thesis states no "
                        f"turbulence for these runs; {DESIGN_SCENARIO}.yaml's {ti:g})")
                if k != "T_L":
                    note += "; R_B and winch layout not stated: the scenario's"
                rows.append(Row(f"{c} {shape} {k}", ref.unit, float(ours),
                                RowKind.THESIS_SIMULATION,
                                relative_verdict(float(ours), ref.value, tol),
                                reference=ref.value, note=note))
    return ReportTable("Table 4.7: mean tensions, sphere and streamlined aerostat (static)",
                       tuple(rows), "Table 4.6 cases on the symmetric scenario, 6-mm tethers, "
                       "winch 1 upwind, U at the aerostat")


def aggregate(results: Mapping[str, CaseResult], out_dir: Path) -> StudyReport:
    """Tables 4.2, 4.4 (means) and 4.7 (mean tensions); failed cases are named in notes."""
    ok = {k: r.values for k, r in results.items() if r.ok and r.values is not None}
    notes = [f"FAILED case {k}: {r.error}" for k, r in results.items() if not r.ok]
    notes += [f"MISSING case {c.key}: not run" for c in cases(1, True) if c.key not in results]
    tables = (_table_4_2(ok), _table_4_4(ok), _table_4_7(ok))
    for c in T47_CASES:
        v = ok.get(f"table_4_7/{c}/sphere")
        if v is None or thesis_value("table_4_6", f"{c}.zenith").value == 0.0:
            continue
        ref = [thesis_value("table_4_7", f"{c}.sphere.T_{i + 1}").value for i in range(3)]
        ours_order = (np.argsort(v["T"])[::-1] + 1).tolist()
        ref_order = (np.argsort(ref)[::-1] + 1).tolist()
        if ours_order != ref_order:
            ze = thesis_value("table_4_6", f"{c}.zenith").value
            az = thesis_value("table_4_6", f"{c}.azimuth").value
            notes.append(f"{c} (ze {ze:g}°/az {az:g}°): our tethers by tension {ours_order}, "
                         f"the thesis' {ref_order}; its azimuth sign or winch numbering may "
                         "differ from ours (not fitted: the printed azimuth is used)")
    t42 = tables[0].rows
    reproduced = sum(r.verdict is Verdict.REPRODUCED for r in t42)
    headline = (f"Table 4.2 tensions: {reproduced}/{len(t42)} within the thesis' own "
                f"{100 * _thesis_miss('flight_1', 'T_L'):.1f} %; "
                + "; ".join(f"{r.label} {100 * (r.delta or 0):+.1f} %"
                            for r in tables[2].rows if r.label.endswith("T_L")
                            and r.label.startswith("case_1")))
    return StudyReport(tables, (), headline, tuple(notes))


STUDY = Study(id=ID, title="Passive statics: the means of Tables 4.2, 4.4 and 4.7",
              reproduces=("Table 4.2", "Table 4.4", "Table 4.6", "Table 4.7"), cases=cases,
              run_case=run_case, aggregate=aggregate, fast=True, default_seeds=1)
