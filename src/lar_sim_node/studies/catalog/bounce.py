"""Study ``bounce``: the vertical bounce mode (Table 5.4) and the Bode plot of Figure 5.1.

The complete model (aerostat BOB, leash and the three tethers: 186 states for 3 × 10
elements, ``lar linearize --full``) is linearised about its static equilibrium in a
steady wind (eq. 3.33) at the symmetric configuration (θ_ze = 0°, ``symmetric.yaml``).
One case per (wind speed, base radius R_B): the wind is swept over 0–7 m/s and R_B over
364 m (the 2005 winch circle) and 400 m (the design radius). Each case finds the
bounce mode — the oscillatory mode below 0.5 Hz whose platform motion is more than 80 %
vertical and has the largest platform amplitude — and reports its eigenvalue, damped
frequency, damping ratio, the platform/aerostat amplitude ratio z_p/z_A and the
eigenvector entries of Table 5.4 (unit-norm eigenvector, rotated so that z_p is real and
negative as printed in the thesis). The case at 5 m/s and R_B = 400 m, the wind of the
thesis' linearisations (section 3.8.1), also computes the frequency response winch 1 →
platform x, y, z of Figure 5.1, and a case with the leash at E = 5 GPa gives the
section 5.3 comparison.

Notes
-----
The aerostat's velocity entries of the eigenvector are its body-frame velocities (u, v,
w of eq. 3.9); at the trim of BOB (pitch of a few degrees) they are within a few percent
of the world-frame ẋ_A, ẏ_A, ż_A of Table 5.4.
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

SCENARIO = "symmetric"
RADII_M = (364.0, 400.0)
WINDS_FULL = tuple(0.5 * k for k in range(15))  # 0 … 7 m/s
WINDS_FAST = (0.0, 2.0, 5.0, 7.0)
BODE_F_HZ = (0.01, 3.0, 300)  # lowest, highest [Hz], points (log spaced)
_STATES = ("xdot", "x", "ydot", "y", "zdot", "z")


def _key(wind: float, radius: float, leash: str = "") -> str:
    return f"wind{wind:.1f}_rb{radius:.0f}{leash}"


def cases(seeds: int, fast: bool) -> list[Case]:
    """One case per (wind [m/s], R_B [m]); deterministic (``seeds`` is not used)."""
    u_ref = thesis_value("figure_3_8", "wind_speed").value
    winds = sorted(set(WINDS_FAST if fast else WINDS_FULL) | {u_ref})
    out = []
    for rb in RADII_M:
        for u in winds:
            ov = [f"wind.speed_mps={u}", f"geometry.base_radius_m={rb}"]
            if u == 0.0:
                ov.append("wind.turbulence_intensity=0.0")  # still air has no turbulence
            bode = u == u_ref and rb == RADII_M[-1]
            out.append(Case("bounce", _key(u, rb), SCENARIO, tuple(ov),
                            options=(("wind_mps", u), ("base_radius_m", rb), ("bode", bode))))
    e_soft = thesis_value("table_5_4", "leash_5GPa.youngs_modulus").value
    ov = (f"wind.speed_mps={u_ref}", f"geometry.base_radius_m={RADII_M[-1]}",
          f"leash.youngs_modulus_Pa={e_soft}")
    out.append(Case("bounce", _key(u_ref, RADII_M[-1], "_leash5GPa"), SCENARIO, ov,
                    options=(("wind_mps", u_ref), ("base_radius_m", RADII_M[-1]),
                             ("bode", False), ("leash_E_Pa", e_soft))))
    return out


def bounce_mode(lm: Any) -> dict[str, Any]:
    """The bounce mode of a complete linear model (186 states) as Table 5.4 lists it.

    Parameters
    ----------
    lm : LinearModel
        ``linearize(sc, full=True)``; the 12 aerostat states are the last ones.

    Returns
    -------
    dict
        ``eigenvalue`` [re, im] [1/s], ``freq_hz`` (damped, |Im λ|/2π), ``damping_ratio``
        (−Re λ/|λ|), ``zp_over_zA``, ``phase_zp_minus_zA_deg`` and ``eigenvector``
        ``{platform|aerostat: {state: [re, im]}}`` of the unit-norm eigenvector rotated so
        that z_p is real and negative (Table 5.4's convention).
    """
    from lar_sim_node.analysis.linearize import modes

    cand = [m for m in modes(lm, fmax=0.5) if m["platform_share_xyz"][2] > 0.8]  # type: ignore[index]
    if not cand:
        raise ValueError(f"{lm.scenario}: no mostly-vertical oscillatory mode below 0.5 Hz")
    b = max(cand, key=lambda m: m["platform_amplitude"])  # type: ignore[arg-type, return-value]
    ev, V = np.linalg.eig(lm.A)
    k = int(np.argmin(np.abs(ev - complex(*b["eigenvalue"]))))  # type: ignore[misc]
    v = V[:, k] / np.linalg.norm(V[:, k])
    rows = lm.platform_rows
    zp = v[rows[5]]
    v = v * (-abs(zp) / zp) if abs(zp) > 0 else v
    n_t = lm.n_states - 12  # body states last: (u, x, v, y, w, z, p, φ, q, θ, r, ψ)
    plat = {s: [float(v[rows[i]].real), float(v[rows[i]].imag)] for i, s in enumerate(_STATES)}
    aero = {s: [float(v[n_t + i].real), float(v[n_t + i].imag)] for i, s in enumerate(_STATES)}
    za = v[n_t + 5]
    return {"eigenvalue": [float(ev[k].real), float(abs(ev[k].imag))],
            "freq_hz": float(b["freq_hz"]), "damping_ratio": float(b["damping_ratio"]),
            "zp_over_zA": float(abs(v[rows[5]]) / max(abs(za), 1e-30)),
            "phase_zp_minus_zA_deg": float(np.degrees(np.angle(v[rows[5]] / za))),
            "eigenvector": {"platform": plat, "aerostat": aero}}


def frequency_response(lm: Any, winch: int, f_hz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """|y/u| [m/m] and phase [deg] of winch ``winch`` (0-based) → platform x, y, z.

    ``y(jω) = C (jωI − A)⁻¹ B_winch`` of the linear model (u: the bottom element's length
    change, eq. 3.25); the phase is unwrapped along frequency.
    """
    import scipy.linalg

    A, b, C = lm.A, lm.B[:, winch], lm.C
    eye = np.eye(A.shape[0])
    H = np.array([C @ scipy.linalg.solve(2j * np.pi * f * eye - A, b) for f in f_hz]).T
    return np.abs(H), np.degrees(np.unwrap(np.angle(H), axis=1))


def _peak(f: np.ndarray, mag: np.ndarray, lo: float, hi: float) -> float:
    band = (f >= lo) & (f <= hi)
    return float(f[band][np.argmax(mag[band])]) if band.any() else math.nan


def run_case(case: Case) -> dict[str, Any]:
    """Linearise the complete model of ``case`` and return its bounce mode (and Bode)."""
    from lar_sim_node.analysis.linearize import linearize
    from lar_sim_node.config.loader import load_scenario

    sc = load_scenario(case.scenario, list(case.overrides))
    lm = linearize(sc, full=True)
    out: dict[str, Any] = {"n_states": lm.n_states, "wind_mps": float(sc.wind.speed),
                           **bounce_mode(lm)}
    if case.option("bode"):
        lo, hi, n = BODE_F_HZ
        f = np.logspace(math.log10(lo), math.log10(hi), int(n))
        mag, ph = frequency_response(lm, 0, f)
        out["bode"] = {"f_hz": f.tolist(), "mag": mag.tolist(), "phase_deg": ph.tolist(),
                       "peak_low_z_hz": _peak(f, mag[2], 0.05, 0.5),
                       "peak_high_z_hz": _peak(f, mag[2], 1.0, hi),
                       "peak_high_z_db": float(20 * np.log10(mag[2][f >= 1.0].max()))}
    return out


# --------------------------------------------------------------------------------------
# aggregation
# --------------------------------------------------------------------------------------
def _tol_f() -> float:
    """The thesis' own model-vs-flight gap on this mode: Table 5.4 against Figure 5.1."""
    model = thesis_value("table_5_4", "frequency").value
    measured = thesis_value("figure_5_1", "vertical_bounce_peak_measured").value
    return abs(model / measured - 1.0)


TOL_ZETA = 0.3
"""ζ: no error in the thesis; ζ follows the aerodynamic damping (∝ U) and Table 5.4 does
not state its wind: ±30 % ≈ ±1.5 m/s about the 5 m/s of section 3.8.1."""
TOL_SHAPE = 0.2
"""Mode-shape entries: no error in the thesis; ±20 % keeps apart the two ratios section 5.3
calls different (0.76 and 0.49 for the stiff and the soft leash)."""


def _row(label: str, unit: str, ours: float, ref: float, tol: float, note: str,
         kind: RowKind = RowKind.THESIS_SIMULATION) -> Row:
    return Row(label, unit, ours, kind, relative_verdict(ours, ref, tol), reference=ref,
               note=note)


def _mode_rows(v: Mapping[str, Any], where: str) -> list[Row]:
    tf = _tol_f()
    nf = f"±{100 * tf:.1f} %: the thesis' model-vs-flight gap (Table 5.4 vs Figure 5.1)"
    nz = f"±{100 * TOL_ZETA:.0f} %: ζ ∝ U, Table 5.4's wind not stated (±1.5 m/s)"
    ns = f"±{100 * TOL_SHAPE:.0f} %: separates section 5.3's 0.76 and 0.49"
    ev = v["eigenvalue"]
    vec = v["eigenvector"]
    rows = [
        _row(f"f_d, {where}", "Hz", v["freq_hz"], thesis_value("table_5_4", "frequency").value,
             tf, nf),
        _row(f"ζ, {where}", "-", v["damping_ratio"],
             thesis_value("table_5_4", "damping_ratio").value, TOL_ZETA, nz),
        _row(f"Re λ, {where}", "1/s", ev[0], thesis_value("table_5_4", "eigenvalue.real").value,
             TOL_ZETA, nz),
        _row(f"Im λ, {where}", "rad/s", ev[1],
             thesis_value("table_5_4", "eigenvalue.imag").value, tf, nf),
        _row(f"z_p/z_A, {where}", "-", v["zp_over_zA"],
             thesis_value("table_5_4", "zp_over_zA").value, TOL_SHAPE, ns),
    ]
    for body, name in (("platform", "p"), ("aerostat", "A")):
        for s in ("x", "zdot", "z"):
            ours = float(np.hypot(*vec[body][s]))
            re = thesis_value("table_5_4", f"eigenvector.{body}.{s}.re").value
            im = thesis_value("table_5_4", f"eigenvector.{body}.{s}.im").value
            rows.append(_row(f"|{s}_{name}| (eigenvector), {where}", "-", ours,
                             float(np.hypot(re, im)), TOL_SHAPE, ns))
    rows.append(Row(f"phase z_p − z_A, {where}", "deg", v["phase_zp_minus_zA_deg"],
                    RowKind.THESIS_SIMULATION,
                    Verdict.REPRODUCED if abs(v["phase_zp_minus_zA_deg"]) < 30.0
                    else Verdict.DIFFERS,
                    note="thesis: 'essentially in phase'; REPRODUCED within ±30°"))
    return rows


def aggregate(results: Mapping[str, CaseResult], out_dir: Path) -> StudyReport:
    """Table 5.4 at 5 m/s for both radii, section 5.3's soft leash, Figure 5.1's peaks,
    the sweep against the observed band; figures of f and ζ vs wind and the Bode plot."""
    ok = {k: r for k, r in results.items() if r.ok}
    notes = [f"case {k} failed: {r.error}" for k, r in results.items() if not r.ok]
    u_ref = thesis_value("figure_3_8", "wind_speed").value
    tables = []
    t54 = []
    for rb in RADII_M:
        r = ok.get(_key(u_ref, rb))
        if r is not None:
            t54 += _mode_rows(r.values, f"{u_ref:g} m/s, R_B {rb:.0f} m")  # type: ignore[arg-type]
    tables.append(ReportTable("Table 5.4: vertical bounce mode (complete model, θ_ze = 0°)",
                              tuple(t54), "ours: symmetric.yaml, steady wind"))
    soft = ok.get(_key(u_ref, RADII_M[-1], "_leash5GPa"))
    if soft is not None:
        v = soft.values or {}
        tables.append(ReportTable("Section 5.3: leash E = 5 GPa", (
            _row("ζ, leash 5 GPa", "-", v["damping_ratio"],
                 thesis_value("table_5_4", "leash_5GPa.damping_ratio").value, TOL_ZETA,
                 f"±{100 * TOL_ZETA:.0f} % as for Table 5.4's ζ"),
            _row("z_p/z_A, leash 5 GPa", "-", v["zp_over_zA"],
                 thesis_value("table_5_4", "leash_5GPa.zp_over_zA").value, TOL_SHAPE,
                 f"±{100 * TOL_SHAPE:.0f} % as for Table 5.4's ratio"))))
    figures = [_sweep_figure(ok, out_dir)]
    bode = ok.get(_key(u_ref, RADII_M[-1]))
    if bode is not None and "bode" in (bode.values or {}):
        b = bode.values["bode"]  # type: ignore[index]
        f_low = thesis_value("figure_5_1", "vertical_bounce_peak_measured").value
        f_high = thesis_value("figure_5_1", "vertical_high_peak_model").value
        tables.append(ReportTable("Figure 5.1: peaks of the vertical Bode magnitude (winch 1)", (
            _row("vertical bounce peak", "Hz", b["peak_low_z_hz"], f_low, _tol_f(),
                 "measured open-loop peak; tolerance: the thesis' own model-vs-flight gap",
                 kind=RowKind.VALIDATION),
            _row("vertical high-frequency peak", "Hz", b["peak_high_z_hz"], f_high, 0.25,
                 f"the thesis' model peak, printed to one figure (±25 %); ours "
                 f"{b['peak_high_z_db']:.1f} dB (thesis: crosses 0 dB)"))))
        figures.append(_bode_figure(b, f_low, f_high, out_dir))
    band = []
    lo = thesis_value("table_5_4", "observed_band.low").value
    hi = thesis_value("table_5_4", "observed_band.high").value
    for k, r in sorted(ok.items()):
        if "leash" in k:
            continue
        v = r.values or {}
        band.append(Row(f"f_d, {k}", "Hz", v["freq_hz"], RowKind.VALIDATION,
                        relative_verdict(v["freq_hz"], 0.5 * (lo + hi), (hi - lo) / (hi + lo)),
                        reference=0.5 * (lo + hi),
                        note=f"within the {lo:g}–{hi:g} Hz band observed in flight (section "
                             f"5.3); ζ = {v['damping_ratio']:.3f}"))
    tables.append(ReportTable("Sweep: bounce frequency against the band seen in flight",
                              tuple(band)))
    ref = ok.get(_key(u_ref, RADII_M[-1]))
    head = ("no bounce case finished" if ref is None else
            f"bounce at {u_ref:g} m/s, R_B 400 m: f = {ref.values['freq_hz']:.3f} Hz, "  # type: ignore[index]
            f"ζ = {ref.values['damping_ratio']:.2f}, z_p/z_A = {ref.values['zp_over_zA']:.2f} "  # type: ignore[index]
            f"(thesis {thesis_value('table_5_4', 'frequency').value:g} Hz, "
            f"{thesis_value('table_5_4', 'damping_ratio').value:g}, "
            f"{thesis_value('table_5_4', 'zp_over_zA').value:g})")
    return StudyReport(tuple(tables), tuple(figures), head, tuple(notes))


def _sweep_figure(ok: Mapping[str, CaseResult], out_dir: Path) -> Path:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 6.0))
    ax_f, ax_z = fig.subplots(2, 1, sharex=True)
    for rb, mark in zip(RADII_M, ("o-", "s--"), strict=True):
        pts = sorted((r.values["wind_mps"], r.values["freq_hz"], r.values["damping_ratio"])  # type: ignore[index]
                     for k, r in ok.items() if k.endswith(f"_rb{rb:.0f}"))
        if pts:
            u, f, z = np.array(pts).T
            ax_f.plot(u, f, mark, label=f"ours, R_B = {rb:.0f} m")
            ax_z.plot(u, z, mark, label=f"ours, R_B = {rb:.0f} m")
    u_ref = thesis_value("figure_3_8", "wind_speed").value
    ax_f.plot([u_ref], [thesis_value("table_5_4", "frequency").value], "k*", ms=12,
              label="thesis, Table 5.4")
    ax_z.plot([u_ref], [thesis_value("table_5_4", "damping_ratio").value], "k*", ms=12,
              label="thesis, Table 5.4")
    ax_f.axhspan(thesis_value("table_5_4", "observed_band.low").value,
                 thesis_value("table_5_4", "observed_band.high").value, color="0.85",
                 label="observed in flight (section 5.3)")
    ax_f.set_ylabel("damped frequency f_d [Hz]")
    ax_z.set_ylabel("damping ratio ζ [-]")
    ax_z.set_xlabel("wind speed U [m/s]")
    for ax in (ax_f, ax_z):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Vertical bounce mode of the complete model vs wind (θ_ze = 0°)")
    fig.tight_layout()
    path = out_dir / "bounce_vs_wind.png"
    fig.savefig(path, dpi=110)
    return path


def _bode_figure(b: Mapping[str, Any], f_low: float, f_high: float, out_dir: Path) -> Path:
    from lar_sim_node.studies.figures import bode_figure

    fig = bode_figure(np.asarray(b["f_hz"]), np.asarray(b["mag"]), np.asarray(b["phase_deg"]),
                      "Figure 5.1: winch 1 → platform (complete model, 5 m/s, θ_ze = 0°)")
    for ax in fig.axes:
        for f0, txt in ((f_low, f"{f_low:g} Hz (flight)"), (f_high, f"{f_high:g} Hz (thesis)")):
            ax.axvline(f0, color="tab:red", ls=":", lw=1.0)
            if ax in fig.axes[:3]:
                ax.text(f0, 0.02, txt, rotation=90, fontsize=7, transform=ax.get_xaxis_transform())
    path = out_dir / "figure_5_1_bode.png"
    fig.savefig(path, dpi=110)
    return path


STUDY = Study(
    id="bounce",
    title="Vertical bounce mode over wind and base radius; Bode winch 1 → platform",
    reproduces=("Table 5.4", "Figure 5.1"),
    cases=cases,
    run_case=run_case,
    aggregate=aggregate,
    fast=True,
    default_seeds=1,
    tags=("linear", "modal"),
)
