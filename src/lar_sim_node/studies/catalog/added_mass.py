"""Study ``added-mass``: Table 3.2, BOB's added mass and added inertia (eqs. 3.20–3.21).

The thesis computes Table 3.2 from an air ellipsoid with BOB's dimensions and the Table
3.3 coefficients k1, k3; it gives neither the air density nor the rotational coefficient
k_I. The study evaluates :func:`lar_sim_node.model.aerostat.added_mass` on four cases:

* density: the one the table implies (ρ* = m_ax / (k1 m*/ρ), from the m_ax entry) and the
  model's (``config/environment.yaml``);
* k_I: as derived (Lamb's k′ of the prolate spheroid with BOB's fineness, the model's
  default) and as the table implies (I_ayy / I* at ρ*).

Every row is *thesis simulation*: Table 3.2 is the thesis' own computation. A row whose
reference also defined the case's ρ* or k_I is reproduced by construction; its note says
so. Tolerance: the table's printed precision (half a unit of the last digit, plus that of
the entry that fixed ρ* where it enters), since the inputs are the same.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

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

ID = "added-mass"
T = "table_3_2"
DENSITIES = ("table", "model")
KI = ("derived", "table")
ROWS = ("m_ax", "m_ay", "m_az", "I_axx", "I_ayy", "I_azz")


def _bob() -> dict[str, float]:
    """BOB's hull and added-mass coefficients and the model density (config parts)."""
    from lar_sim_node.config.loader import default_config_dir, load_parts

    parts = load_parts(default_config_dir())
    bob = parts.aerostats["bob"]
    out = {k: float(bob[k]) for k in ("length_m", "diameter_m", "k1", "k3")}  # type: ignore[arg-type]
    out["rho_model"] = float(parts.environment["rho_air_kg_m3"])  # type: ignore[arg-type]
    return out


def _implied() -> tuple[float, float]:
    """(ρ*, k_I*) that Table 3.2 implies with BOB's ellipsoid [kg/m³, -]."""
    from lar_sim_node.model.aerostat import added_mass

    b = _bob()
    unit = added_mass(b["length_m"], b["diameter_m"], 1.0, b["k1"], b["k3"])  # per ρ = 1
    rho = thesis_value(T, "m_ax").value / unit.m_ax
    k_I = thesis_value(T, "I_ayy").value / (rho * unit.I_air)
    return rho, k_I


def cases(seeds: int, fast: bool) -> list[Case]:
    """Four deterministic cases: density × k_I (seeds and ``fast`` do not matter)."""
    return [Case(ID, f"rho_{d}/kI_{k}", options=(("density", d), ("k_I", k)))
            for d in DENSITIES for k in KI]


def run_case(case: Case) -> dict[str, Any]:
    """Added mass and inertia of BOB for one (density, k_I) choice.

    Returns
    -------
    dict
        ``rho`` [kg/m³], ``k_I`` [-], ``m_air`` [kg], ``I_air`` [kg m²] and the six
        entries of Table 3.2 (``m_ax`` … [kg], ``I_axx`` … [kg m²]).
    """
    from lar_sim_node.model.aerostat import added_mass

    b = _bob()
    rho_t, k_I_t = _implied()
    rho = rho_t if case.option("density") == "table" else b["rho_model"]
    k_I = k_I_t if case.option("k_I") == "table" else None
    am = added_mass(b["length_m"], b["diameter_m"], rho, b["k1"], b["k3"], k_I=k_I)
    return {"rho": rho, "k_I": am.k_I, "m_air": am.m_air, "I_air": am.I_air,
            **{r: float(getattr(am, r)) for r in ROWS}}


def _precision(key: str) -> float:
    """Half a unit of the last printed digit of a Table 3.2 entry, relative [-]."""
    tv = thesis_value(T, key)
    printed = tv.printed or repr(tv.value)
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return 0.5 * 10.0 ** (-decimals) / abs(tv.value) if tv.value else 0.5


def _row(key: str, v: dict[str, Any], case: Case) -> Row:
    ref = thesis_value(T, key)
    d, k = case.option("density"), case.option("k_I")
    mass = key.startswith("m_")
    tol = _precision(key) + (_precision("m_ax") if d == "table" else 0.0)
    if not mass and d == "table" and k == "table":
        tol += _precision("I_ayy")
    by_constr = (d == "table" and key == "m_ax") or (
        d == "table" and k == "table" and key in ("I_ayy", "I_azz"))
    note = (f"tolerance: Table 3.2's printed precision ({100 * tol:.3f} %)"
            + ("; reproduced by construction (this entry fixed ρ* or k_I*)" if by_constr else ""))
    if d == "model":
        note += f"; ρ = {v['rho']:.4g} kg/m³ is not the table's ρ* (the thesis states none)"
    if not mass and k == "derived":
        note += f"; k_I = Lamb's k′ = {v['k_I']:.4f} for L/D of BOB (the thesis gives none)"
    label = f"{key}, ρ {d} ({v['rho']:.4f} kg/m³)" + ("" if mass else f", k_I {k} ({v['k_I']:.4f})")
    if key == "I_axx":
        verdict = Verdict.REPRODUCED if v[key] == ref.value else Verdict.DIFFERS
        note = "body of revolution: no roll added inertia (exact)"
    else:
        verdict = relative_verdict(float(v[key]), ref.value, tol)
    return Row(label, ref.unit, float(v[key]), RowKind.THESIS_SIMULATION, verdict,
               reference=ref.value, note=note)


def aggregate(results: Mapping[str, CaseResult], out_dir: Path) -> StudyReport:
    """Table 3.2 rows: masses once per density, inertias per (density, k_I)."""
    rows: list[Row] = []
    notes: list[str] = []
    notes += [f"FAILED case {k}: {r.error}" for k, r in results.items() if not r.ok]
    for c in cases(1, True):
        got = results.get(c.key)
        if got is None or not got.ok or got.values is None:
            if got is None:
                notes.append(f"MISSING case {c.key}: not run")
            continue
        vals = got.values
        # the masses do not depend on k_I: once per density
        keys = ROWS if c.option("k_I") == "derived" else ROWS[3:]
        rows += [_row(k, vals, c) for k in keys]
    headline = ""
    ok = {k: r.values for k, r in results.items() if r.ok and r.values is not None}
    if ok:
        rho_t, k_I_t = _implied()
        m = next(iter(ok.values()))
        lamb = [v["k_I"] for k, v in ok.items() if k.endswith("kI_derived")]
        headline = (f"Table 3.2 implies ρ* = {rho_t:.4f} kg/m³ and k_I* = {k_I_t:.3f}"
                    + (f" (Lamb's k′ = {lamb[0]:.3f})" if lamb else "")
                    + f"; m* = {m['m_air'] / m['rho']:.1f} m³ × ρ")
    table = ReportTable("Table 3.2: added mass and added moment of inertia of BOB", tuple(rows),
                        "eqs. 3.20–3.21 with BOB's 18 m × 7.7 m air ellipsoid, k1, k3 of "
                        "Table 3.3; the thesis states neither ρ nor k_I")
    return StudyReport((table,), (), headline, tuple(notes))


STUDY = Study(id=ID, title="Added mass and inertia of BOB (Table 3.2)",
              reproduces=("Table 3.2",), cases=cases, run_case=run_case,
              aggregate=aggregate, fast=True, default_seeds=1)
