"""Chapter 6 reproduced as ratios (our synthetic disturbance differs from the May 27 record).

Linear study (section 6.2's setting: tether-only model, eq. 6.3 winches, ZOH at the
control rate, GPS 5 mm / payout 1 mm noise, the synthetic Table 6.3 record, zenith 0,
10 Hz): the orderings of Tables 6.1, 6.4, 6.5, stability from the eigenvalues of the
discrete closed loops (section 6.3.1), winch speeds within 0.23 m/s. Nonlinear: every
controller runs on the reference scenario in the multi-rate loop; on the complete model
the field PID with K_P = 0.3 1/s stays bounded while 0.75 1/s grows the vertical bounce
(Figure 5.4). The full tables are in docs/chapter6.md (scripts/chapter6_tables.py).
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from lar_controller.design.gauss_markov import TABLE_6_3
from lar_sim_node.analysis.linearize import linearize
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.config.search import shipped_config_dir, shipped_data_dir
from lar_sim_node.design.gain_design import DesignOptions, design_for_scenario
from lar_sim_node.errors import LarConfigError
from lar_sim_node.studies.chapter6 import (
    closed_loop_spectral_radius,
    gauss_markov_record,
    read_force_record,
    shaping_from_record,
    simulate_linear,
)

ROOT = Path(__file__).resolve().parents[3]
REF = shipped_config_dir() / "scenarios" / "chapter6_may27.yaml"
RECORD = shipped_data_dir() / "chapter6_may27_synthetic.csv"
T_S, SKIP_S = 120.0, 20.0
PID = {"kp": 0.4, "ki": 0.05, "kd": 0.05}  # section 6.3.4


@pytest.fixture(scope="module")
def study() -> dict[str, object]:
    sc = load_scenario(REF)
    lm = linearize(sc)
    gains = {kind: design_for_scenario(sc, kind, lm=lm)[0] for kind in ("lqg", "ff_pid")}
    shares: list[float] = []  # the progress of a design with its detuning search
    gains["ff_lqg"] = design_for_scenario(sc, "ff_lqg", lm=lm, progress=shares.append)[0]
    assert shares[0] == 0.4 and shares[-1] == 1.0 and len(shares) >= 3, shares
    assert all(b >= a for a, b in itertools.pairwise(shares)), shares
    gains["lqg100"] = design_for_scenario(sc, "lqg", rate_hz=100.0, lm=lm)[0]
    rec = read_force_record(RECORD)
    runs = {}
    for name, kind, params in (("none", "none", None), ("pid", "pid", PID),
                               ("lqg", "lqg", None), ("ff_lqg", "ff_lqg", None),
                               ("ff_pid", "ff_pid", PID)):
        runs[name] = simulate_linear(lm, kind, rec, duration=T_S, params=params,
                                     gains=gains.get(kind))
    runs["lqg100"] = simulate_linear(lm, "lqg", rec, rate_hz=100.0, duration=T_S,
                                     gains=gains["lqg100"])
    return {"sc": sc, "lm": lm, "gains": gains, "runs": runs,
            "stats": {k: r.stats(skip_s=SKIP_S) for k, r in runs.items()}}


def _sz(study: dict, name: str) -> float:
    return float(study["stats"][name]["sigma_mm"][2])  # type: ignore[index]


def test_record_is_the_generator_output() -> None:
    # the shipped data/ holds what scripts/make_chapter6_data.py writes with its seed (first 60 s)
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_chapter6_data",
                                                  ROOT / "scripts" / "make_chapter6_data.py")
    assert spec is not None and spec.loader is not None
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    rec = read_force_record(RECORD)
    sc = load_scenario(REF)
    again = gauss_markov_record(TABLE_6_3, duration=3600.0, rate_hz=10.0, mass=17.9,
                                mean_N=sc.leash_force.steady,
                                rng=np.random.default_rng(gen.MAY27_SEED), fade_in_s=20.0)
    np.testing.assert_allclose(rec.w[:600], again.w[:600], atol=1e-3)
    np.testing.assert_allclose(rec.w.mean(axis=0), sc.leash_force.steady, atol=1.0)


def test_shaping_fitted_to_the_record_recovers_table_6_3(tmp_path: Path) -> None:
    # the record was generated from Table 6.3 (3600 s): the fit of `lar design --shaping`
    # finds the same orders and variances within the sampling error of one hour
    fitted = shaping_from_record(RECORD, 17.9)
    assert [m.order for m in fitted] == [m.order for m in TABLE_6_3] == [1, 2, 1]
    for got, want in zip(fitted, TABLE_6_3, strict=True):
        assert got.sigma2 == pytest.approx(want.sigma2, rel=0.35)
    bad = tmp_path / "short.csv"
    bad.write_text("t_s,wx_N,wy_N,wz_N\n0.0,1,2,3\n")
    with pytest.raises(LarConfigError, match=r"short.csv: a record needs at least 2 samples"):
        shaping_from_record(bad, 17.9)


def test_ff_lqg_well_below_lqg_and_lqg_below_none(study: dict) -> None:
    # Table 6.5: 1.7 vs 19.9 mm. Our LQG already feeds its estimate of w forward
    # (disturbance feedback), so the measured w gains a factor of about 2, not 10
    assert _sz(study, "ff_lqg") < 0.6 * _sz(study, "lqg")
    assert _sz(study, "lqg") < 0.5 * _sz(study, "none")  # Table 6.1: 19.1 vs 66.1 mm


def test_ff_pid_well_below_pid(study: dict) -> None:
    assert _sz(study, "ff_pid") < 0.5 * _sz(study, "pid")  # Table 6.5: 6.8 vs 37.7 mm


def test_lqg_100hz_clearly_better_than_10hz(study: dict) -> None:
    # Table 6.1: 5.0 vs 19.1 mm (v = 0); Table 6.4, 2000 Hz with noise: 6.9 vs 19.9 mm
    assert _sz(study, "lqg100") < 0.7 * _sz(study, "lqg")


def test_lqg_below_pid_vertically(study: dict) -> None:
    # Table 6.2/6.4: the 10 Hz LQG at about half the PID's sigma_z (19.9 vs 37.7 mm).
    # This needs the LQR's disturbance feedback (K_s on the estimated shaping states):
    # the plant-only K is a proportional regulator against the quasi-static w_z and
    # does worse than the PID's integral action (docs/chapter6.md)
    assert _sz(study, "lqg") < 0.8 * _sz(study, "pid")


def test_plant_only_lqg_is_the_weaker_design(study: dict) -> None:
    sc, lm = study["sc"], study["lm"]
    plain = design_for_scenario(sc, "lqg", lm=lm,
                                options=DesignOptions(disturbance_feedback=False))[0]
    g = study["gains"]["lqg"]
    np.testing.assert_allclose(g.K[:, : g.n_aug], plain.K, rtol=1e-6, atol=1e-9)
    run = simulate_linear(lm, "lqg", read_force_record(RECORD), duration=T_S, gains=plain)
    assert run.stats(skip_s=SKIP_S)["sigma_mm"][2] > 1.5 * _sz(study, "lqg")


def test_every_closed_loop_stable_and_within_drive_limits(study: dict) -> None:
    lm, gains = study["lm"], study["gains"]
    for name, kind, rate, g in (("pid", "pid", 10.0, None), ("lqg", "lqg", 10.0, gains["lqg"]),
                                ("ff_lqg", "ff_lqg", 10.0, gains["ff_lqg"]),
                                ("ff_pid", "ff_pid", 10.0, None),
                                ("lqg100", "lqg", 100.0, gains["lqg100"])):
        rho = closed_loop_spectral_radius(lm, kind, rate_hz=rate, gains=g,  # type: ignore[arg-type]
                                          params=PID if "pid" in kind else None)
        assert rho < 1.0, (name, rho)
        st = study["stats"][name]
        assert st["max_speed_mps"] < 0.23, (name, st["max_speed_mps"])


def test_reference_scenario_runs_every_controller_in_the_loop(
        study: dict, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from lar_sim_node.design.gain_design import cache_path
    from lar_sim_node.sim.loop import run_in_process

    monkeypatch.setenv("LAR_GAINS_CACHE", str(tmp_path))
    sc = study["sc"]
    for kind in ("lqg", "ff_lqg", "ff_pid"):  # prefill the cache with the fixture's designs
        study["gains"][kind].save(cache_path(sc, kind))
    sig = {}
    for name in ("none", "pid", "lqg", "ff_lqg", "ff_pid"):
        r = run_in_process(sc, duration=30.0, controller=name)
        z = r.histories["platform_position"][:, 2]
        t = r.histories["t"]
        sig[name] = float(np.std(z[t >= 8.0]))
        if name != "none":
            assert np.abs(r.histories["commands"]).max() <= 0.23 + 1e-12
            assert np.abs(r.histories["payout_rate"]).max() <= 0.23 + 1e-9
    assert sig["ff_lqg"] < 0.5 * sig["lqg"] and sig["ff_pid"] < 0.6 * sig["pid"], sig
    assert max(sig.values()) < 0.2, sig


@pytest.fixture(scope="module")
def flight_0506() -> object:
    return load_scenario(shipped_config_dir() / "scenarios" / "flight_2005_05_06.yaml")


def test_full_model_pid_kp075_bounce_grows_kp03_bounded(flight_0506: object) -> None:
    # Figure 5.4: K_P = 0.75 1/s made the vertical bounce grow until it exceeded 1 m
    from lar_sim_node.sim.loop import run_in_process

    sig = {}
    for kp in (0.3, 0.75):
        r = run_in_process(flight_0506, duration=75.0, controller="pid",  # type: ignore[arg-type]
                           controller_params={"kp": kp})
        z, t = r.histories["platform_position"][:, 2], r.histories["t"]
        sig[kp] = [float(np.std(z[(t >= a) & (t < a + 25.0)])) for a in (0.0, 50.0)]
    early, late = sig[0.75]
    assert late > 2.5 * early and late > 2.5 * sig[0.3][1], sig  # growing
    assert sig[0.3][1] < 1.5 * sig[0.3][0] and sig[0.3][1] < 0.1, sig  # bounded


def test_full_model_closed_loop_bounce_mode_unstable_at_kp075(flight_0506: object) -> None:
    from lar_controller.design.closed_loop import discrete_modes, pid_closed_loop

    lm = linearize(flight_0506, full=True)  # type: ignore[arg-type]

    def bounce(kp: float) -> tuple[float, float]:
        M = pid_closed_loop(lm.A, lm.B, lm.G, lm.C, winch_positions=lm.winch_positions,
                            platform_position=lm.platform_position, rate_hz=10.0, kp=kp)
        z, f, zeta = discrete_modes(M, 10.0)
        band = (f > 0.1) & (f < 0.18) & (z.imag > 0)
        i = np.where(band)[0][np.argmin(zeta[band])]
        return float(f[i]), float(zeta[i])

    f03, z03 = bounce(0.3)
    f075, z075 = bounce(0.75)
    assert z03 > 0.0 > z075, (z03, z075)
    assert 0.1 < f03 < 0.18 and 0.1 < f075 < 0.18


def test_stats_with_a_skip_longer_than_the_run_is_a_named_error(study: dict) -> None:
    from lar_sim_node.errors import LarConfigError

    run = simulate_linear(study["lm"], "none", read_force_record(RECORD), duration=5.0)
    with pytest.raises(LarConfigError, match=r"skip_s = 30 s leaves no sample of the"):
        run.stats(skip_s=30.0)
