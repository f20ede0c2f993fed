"""Study ``wind``: Figure 4.6 (gust PSDs at the platform) and Figure 3.7 (intensity profiles).

**Figure 4.6.** For flights 1 and 3 the scenario's wind is generated exactly as a run
builds it (:func:`lar_sim_node.plant.build_scenario_wind`, the run seed's ``wind``
stream) and sampled at the platform (the anemometer's height, Table 4.1); the Welch PSDs
of the along- and across-wind gusts are set beside the von Kármán target (eq. 3.29 with
eqs. 3.27–3.28 as the scenario sets them). The thesis' figure shows the *measured*
anemometer spectra, but prints no values and this project holds no anemometer record of
those flights, so only the figure's shape can be compared: the high-frequency slope that
the text gives for both measured and simulated spectra (−5/3, *validation*, shape only).
The generator against its own target is *self-consistency*.

**Figure 3.7.** σ_u/U, σ_v/U and σ_w/U against height: eq. 3.27 as printed (the
coefficients from ``config/thesis/values.yaml``) beside our implementation of it and
beside the shipped scenarios' ratios σ_v/σ_u = ``lateral_ratio``, σ_w/σ_u =
``vertical_ratio`` (1.0, 0.5). Those were chosen on flights 1 and 3 (docs/validation.md
§7), so they are in-sample for the flights they were chosen on; null restores eq. 3.27.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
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

ID = "wind"
FLIGHTS = {"flight_1": "flight_2004_03_11", "flight_3": "flight_2004_04_21"}
PROFILE_HEIGHTS = tuple(float(h) for h in range(10, 501, 10))  # [m]
SLOPE_TOL = 0.10
"""Relative tolerance on the −5/3 slope: over the ~1.5 decades of Figure 4.6's inertial
range a 10 % slope change moves the line's end by ~0.25 decade (×1.8), the least a
reader can tell on the printed log-log figure."""


def cases(seeds: int, fast: bool) -> list[Case]:
    """Per flight and seed one PSD case (600 s fast, 1800 s full); one profile case."""
    duration = 600.0 if fast else 1800.0
    out = [Case(ID, f"psd/{f}/seed{s}", scenario=name, seed=s, duration_s=duration,
                options=(("what", "psd"), ("flight", f)))
           for f, name in FLIGHTS.items() for s in range(max(seeds, 1))]
    out.append(Case(ID, "profile", options=(("what", "profile"),)))
    return out


def _load(name: str, overrides: Sequence[str] = ()) -> Any:
    from lar_sim_node.config.loader import default_config_dir, load_scenario

    return load_scenario(default_config_dir() / "scenarios" / f"{name}.yaml", overrides)


def _psd_case(case: Case) -> dict[str, Any]:
    """Welch PSD of the along/across gusts at the platform and their von Kármán targets."""
    from scipy import signal

    from lar_sim_node.plant import build_scenario_wind
    from lar_sim_node.studies.figures import inertial_slope
    from lar_wind.spectra import VON_KARMAN_A, psd
    from lar_wind.statistics import scale_lengths

    sc = _load(case.scenario, case.overrides)
    w = sc.wind
    field = build_scenario_wind(sc, duration=case.duration_s, seed=case.seed)
    p = sc.geometry.platform_target()
    pt = np.array([[p[0], p[1], w.reference_height]])
    dt = 0.1
    t = np.arange(0.0, case.duration_s, dt)
    v = field.series(t, pt)[:, 0, :]
    c, s = math.cos(w.direction), math.sin(w.direction)
    U = float(np.linalg.norm(field.mean_velocity(pt)[0]))
    X = np.column_stack([v[:, 0] * c + v[:, 1] * s - U, -v[:, 0] * s + v[:, 1] * c])
    f, S = signal.welch(X, fs=1.0 / dt, nperseg=2048, axis=0, detrend="linear")
    sig = w.sigmas(np.array([w.reference_height]), np.array([U]))[0]
    L = np.array(scale_lengths(np.array([w.reference_height]), w.boundary_layer_height))[:, 0]
    target = np.array([psd(f[1:], float(sig[k]), float(L[k]), U, "uv"[k]) for k in range(2)])
    dt_rec = float(field.metadata.get("dt", 0.05))  # type: ignore[arg-type]
    band = (f >= 10.0 * U / (2.0 * math.pi * VON_KARMAN_A * float(L[:2].min()))) & (
        f <= min(0.4 / dt, 0.1 / dt_rec))
    return {"U": U, "height_m": w.reference_height, "f": f[1:].tolist(),
            "S_u": S[1:, 0].tolist(), "S_v": S[1:, 1].tolist(),
            "target_u": target[0].tolist(), "target_v": target[1].tolist(),
            "sigma_u": float(X[:, 0].std()), "sigma_v": float(X[:, 1].std()),
            "sigma_u_target": float(sig[0]), "sigma_v_target": float(sig[1]),
            "L_u": float(L[0]), "L_v": float(L[1]),
            "slope_u": inertial_slope(f, S[:, 0], band),
            "slope_v": inertial_slope(f, S[:, 1], band),
            "band_hz": [float(f[band][0]), float(f[band][-1])] if band.any() else []}


def printed_eq_3_27(h: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """σ_u/U, σ_v/σ_u, σ_w/σ_u of eq. 3.27 from the transcribed coefficients [-].

    Parameters
    ----------
    h : numpy.ndarray  Heights [m], 10 m ≤ h (the ESDU fit's origin).
    """
    def tv(k: str) -> float:
        return thesis_value("figure_3_7", k).value

    u = tv("sigma_u_over_U.offset") - tv("sigma_u_over_U.coefficient") * (
        h - tv("sigma_u_over_U.height_origin")) ** tv("sigma_u_over_U.exponent")
    rv = tv("sigma_v_over_sigma_u.offset") + h / tv("sigma_v_over_sigma_u.height_scale")
    rw = tv("sigma_w_over_sigma_u.offset") + h / tv("sigma_w_over_sigma_u.height_scale")
    return u, rv, rw


def _profile_case() -> dict[str, Any]:
    """Intensity profiles of flights 1 and 3: eq. 3.27 via lar_wind, printed and shipped."""
    from lar_wind.statistics import intensity_esdu, intensity_ratios

    h = np.asarray(PROFILE_HEIGHTS)
    out: dict[str, Any] = {"h": h.tolist()}
    u_esdu = intensity_esdu(h)
    rv, rw = intensity_ratios(h)
    out["ours_eq_3_27"] = {"u": u_esdu.tolist(), "rv": rv.tolist(), "rw": rw.tolist()}
    for f, name in FLIGHTS.items():
        w = _load(name).wind
        U = np.asarray(w.mean_speed(h))
        shipped = w.sigmas(h, U) / U[:, None]
        printed = _load(name, ("wind.lateral_ratio=null", "wind.vertical_ratio=null")).wind
        as_printed = printed.sigmas(h, U) / U[:, None]
        z = np.array([w.reference_height, thesis_value("table_4_4", f"{f}.z_a.exp").value])
        Uz = np.asarray(w.mean_speed(z))
        out[f] = {"shipped": shipped.T.tolist(), "printed": as_printed.T.tolist(),
                  "lateral_ratio": w.lateral_ratio, "vertical_ratio": w.vertical_ratio,
                  "points_m": z.tolist(),
                  "points_shipped": (w.sigmas(z, Uz) / Uz[:, None]).tolist(),
                  "points_printed": (printed.sigmas(z, Uz) / Uz[:, None]).tolist()}
    return out


def run_case(case: Case) -> dict[str, Any]:
    """One PSD case (``what = psd``) or the profile case (``what = profile``)."""
    if case.option("what") == "psd":
        return _psd_case(case)
    return _profile_case()


# --- aggregation ---------------------------------------------------------------------------
def _psd_rows(ok: Mapping[str, dict[str, Any]]) -> list[Row]:
    slope = thesis_value("figure_4_6", "high_frequency_slope")
    rows: list[Row] = []
    for f in FLIGHTS:
        runs = [v for k, v in ok.items() if k.startswith(f"psd/{f}/")]
        if not runs:
            continue
        ti = thesis_value("table_4_2", f"{f}.turbulence_intensity")
        for comp, name in (("u", "along-wind"), ("v", "across-wind")):
            m, ci = ensemble([v[f"slope_{comp}"] for v in runs])
            rows.append(Row(f"{f} {name} PSD slope at the platform", "-", m, RowKind.VALIDATION,
                            relative_verdict(m, slope.value, SLOPE_TOL, ci95=ci), ci95=ci,
                            reference=slope.value,
                            note="shape only: Figure 4.6 prints no values; its text gives −5/3 "
                                 "for the measured spectra, eq. 3.29 has it by construction; "
                                 "tolerance 10 %: what the printed log-log figure resolves"))
            s, ci_s = ensemble([v[f"sigma_{comp}"] / v[f"sigma_{comp}_target"] for v in runs])
            T_int = runs[0][f"L_{comp}"] / runs[0]["U"]
            tol = math.sqrt(2.0 * T_int / float(runs[0]["duration_s"]))
            rows.append(Row(f"{f} σ_{comp} / target at the platform", "-", s,
                            RowKind.SELF_CONSISTENCY,
                            relative_verdict(s, 1.0, tol, ci95=ci_s), ci95=ci_s, reference=1.0,
                            note=f"generator vs its eq. 3.27 target; tolerance {100 * tol:.1f} "
                                 "%: one record's sampling error √(2 L/(U T))"))
        tol_u = math.sqrt(2.0 * runs[0]["L_u"] / runs[0]["U"] / float(runs[0]["duration_s"]))
        m_ti, ci_ti = ensemble([v["sigma_u"] / v["U"] for v in runs])
        rows.append(Row(f"{f} σ_u/U at the platform", "-", m_ti, RowKind.SELF_CONSISTENCY,
                        relative_verdict(m_ti, ti.value, tol_u, ci95=ci_ti), ci95=ci_ti,
                        reference=ti.value,
                        note="Table 4.2's intensity is the scenario's input: reproducing it is "
                             f"not evidence; tolerance {100 * tol_u:.1f} % as for σ_u"))
        rows.append(Row(f"{f} measured PSD level (Figure 4.6)", "m²/s²/Hz", math.nan,
                        RowKind.VALIDATION, Verdict.MISSING_INPUT,
                        note="the measured spectra are printed only as a figure; no anemometer "
                             "record of this flight in data/"))
    return rows


def _profile_rows(p: Mapping[str, Any]) -> list[Row]:
    h = np.asarray(p["h"])
    u, rv, rw = printed_eq_3_27(h)
    ours = p["ours_eq_3_27"]
    err = max(float(np.max(np.abs(np.asarray(ours[k]) / ref - 1.0)))
              for k, ref in (("u", u), ("rv", rv), ("rw", rw)))
    rows = [Row("eq. 3.27 in lar_wind vs as printed, 10–500 m (max rel. diff.)", "-", err,
                RowKind.THESIS_SIMULATION,
                Verdict.REPRODUCED if err < 1e-12 else Verdict.DIFFERS, reference=0.0,
                note="the formula itself (null ratios restore it); tolerance: round-off")]
    for f in FLIGHTS:
        d = p.get(f)
        if d is None:
            continue
        for k, label in enumerate(("platform", "aerostat (Table 4.4 z_a)")):
            z, sh, pr = d["points_m"][k], d["points_shipped"][k], d["points_printed"][k]
            for c, name in ((1, "σ_v/σ_u"), (2, "σ_w/σ_u")):
                shipped, printed = sh[c] / sh[0], pr[c] / pr[0]
                rows.append(Row(f"{f} {name} at the {label}, {z:g} m, shipped", "-",
                                shipped, RowKind.THESIS_SIMULATION,
                                relative_verdict(shipped, printed, 1e-9), reference=printed,
                                note="shipped lateral_ratio/vertical_ratio, chosen on flights "
                                     "1 and 3 (in-sample), not eq. 3.27; null restores it"))
    return rows


def _figures(ok: Mapping[str, dict[str, Any]], out_dir: Path) -> list[Path]:
    from matplotlib.figure import Figure

    paths: list[Path] = []
    runs = {f: [v for k, v in ok.items() if k.startswith(f"psd/{f}/")] for f in FLIGHTS}
    if any(runs.values()):
        fig = Figure(figsize=(9.0, 7.0))
        axes = fig.subplots(2, 2, sharex=True)
        for i, f in enumerate(FLIGHTS):
            for j, (comp, name) in enumerate((("u", "along wind"), ("v", "across wind"))):
                ax = axes[i, j]
                if not runs[f]:
                    ax.set_title(f"{f}: no result")
                    continue
                fr = np.asarray(runs[f][0]["f"])
                S = np.asarray([r[f"S_{comp}"] for r in runs[f]])
                ax.loglog(fr, S.mean(0), lw=0.8, label=f"simulated, mean of {len(S)} seeds")
                if len(S) > 1:
                    ax.fill_between(fr, S.min(0), S.max(0), alpha=0.25, lw=0)
                ax.loglog(fr, runs[f][0][f"target_{comp}"], "k--", lw=1.0,
                          label="von Kármán (eq. 3.29)")
                band = runs[f][0]["band_hz"]
                if band:
                    fb = np.geomspace(band[0], band[1], 10)
                    k0 = int(np.argmin(np.abs(fr - band[0])))
                    ax.loglog(fb, 3 * S.mean(0)[k0] * (fb / band[0]) ** (-5 / 3), ":",
                              color="tab:red", label="−5/3")
                ax.set_title(f"{f.replace('_', ' #')}, {name}, "
                             f"{runs[f][0]['height_m']:g} m", fontsize=9)
                ax.set_ylabel("PSD [(m/s)²/Hz]")
                ax.grid(True, which="both", alpha=0.3)
                ax.legend(fontsize=7, loc="lower left")
        for ax in axes[-1]:
            ax.set_xlabel("frequency [Hz]")
        fig.tight_layout()
        paths.append(out_dir / "figure_4_6_gust_psd.png")
        fig.savefig(paths[-1], dpi=110)
    prof = ok.get("profile")
    if prof is not None:
        fig = Figure(figsize=(9.0, 5.0))
        axes = fig.subplots(1, len(FLIGHTS), sharey=True)
        h = np.asarray(prof["h"])
        for ax, f in zip(np.atleast_1d(axes), FLIGHTS, strict=True):
            for c, (name, color) in enumerate((("u", "C0"), ("v", "C1"), ("w", "C2"))):
                ax.plot(prof[f]["printed"][c], h, color=color, label=f"σ_{name}/U eq. 3.27")
                ax.plot(prof[f]["shipped"][c], h, "--", color=color,
                        label=f"σ_{name}/U shipped")
            ax.set_xlabel("turbulence intensity σ_i/U [-]")
            ax.set_title(f"{f.replace('_', ' #')} (scaled to Table 4.2)", fontsize=9)
            ax.grid(True, alpha=0.3)
        np.atleast_1d(axes)[0].set_ylabel("height [m]")
        np.atleast_1d(axes)[0].legend(fontsize=7)
        fig.tight_layout()
        paths.append(out_dir / "figure_3_7_intensity_profiles.png")
        fig.savefig(paths[-1], dpi=110)
    return paths


def aggregate(results: Mapping[str, CaseResult], out_dir: Path) -> StudyReport:
    """Figure 4.6 rows and PNG, Figure 3.7 rows and PNG; failed cases named in notes."""
    ok: dict[str, dict[str, Any]] = {}
    for k, r in results.items():
        if r.ok and r.values is not None:
            ok[k] = {**r.values, "duration_s": r.case.duration_s}
    notes = [f"FAILED case {k}: {r.error}" for k, r in results.items() if not r.ok]
    out_dir.mkdir(parents=True, exist_ok=True)
    t46 = ReportTable("Figure 4.6: gust PSD at the platform, flights 1 and 3",
                      tuple(_psd_rows(ok)), "ours: the scenario's generated wind (shipped "
                      "ratios) sampled at the anemometer height; the thesis: measured spectra "
                      "(figure only)")
    t37 = ReportTable("Figure 3.7: turbulence intensity profiles (eq. 3.27)",
                      tuple(_profile_rows(ok["profile"])) if "profile" in ok else (),
                      "eq. 3.27 as printed beside the shipped lateral/vertical ratios")
    slopes = [r for r in t46.rows if "slope" in r.label]
    headline = ("PSD slopes " + ", ".join(f"{r.ours:.2f}" for r in slopes)
                + f" vs {thesis_value('figure_4_6', 'high_frequency_slope').printed}; "
                "measured spectra: figure only; shipped σ_v/σ_u, σ_w/σ_u are not eq. 3.27 "
                "(chosen on flights 1, 3)") if slopes else "no PSD case succeeded"
    return StudyReport((t46, t37), tuple(_figures(ok, out_dir)), headline, tuple(notes))


STUDY = Study(id=ID, title="Wind: gust PSDs (Figure 4.6) and intensity profiles (Figure 3.7)",
              reproduces=("Figure 4.6", "Figure 3.7"), cases=cases, run_case=run_case,
              aggregate=aggregate, fast=True, default_seeds=4)
