"""Generated turbulence: statistics by height (3.27), spectra (3.29), structure, seeds."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numba import njit
from scipy import signal

from lar_wind import (
    UnknownSpectrumError,
    WindParameterError,
    WindSpec,
    build_wind_field,
    gradient_speed,
    mean_speed,
    sample_point,
    sample_points,
)
from lar_wind.spectra import psd
from lar_wind.turbulence import GustRecords, generate_gusts, level_spacing

U_REF, H_REF, TI = 8.0, 175.0, 0.12
SEEDS = (11, 12, 13, 14)
# Statistics tolerance: each record is 3000 s ≈ 120 integral time scales of u at 175 m;
# one realisation's σ_u scatters by ~5 % (std over 8 seeds, 300 m: 6.7 %), the mean of
# four by ~3 %; 10 % is about 3 standard deviations of that mean.
TOL = 0.10


def _gusts(seed: int, **kw: float) -> GustRecords:
    args: dict[str, float] = {"duration": 3000.0, "z_max": 350.0, "dz": 25.0, "dt": 0.1,
                              "extent": 0.0}
    args.update(kw)
    spec = WindSpec(speed=U_REF, reference_height=H_REF, turbulence_intensity=TI)
    return generate_gusts(spec, rng=np.random.default_rng(seed), **args)


@pytest.fixture(scope="module")
def ensemble() -> list[GustRecords]:
    return [_gusts(s) for s in SEEDS]


@pytest.mark.parametrize("h", [50.0, 175.0, 300.0])
def test_sigma_ratios_by_height(ensemble: list[GustRecords], h: float) -> None:
    k = round(h / ensemble[0].dz)
    assert ensemble[0].heights[k] == pytest.approx(h)
    got = np.mean([g.records[k].std(axis=0) for g in ensemble], axis=0)  # σ_u, σ_v, σ_w
    target = ensemble[0].sigmas[k]
    U_k = mean_speed(h, gradient_speed(U_REF, H_REF))
    # σ_u/U = TI · ESDU(h) / ESDU(h_ref) (eq. 3.27 scaled to the measured intensity)
    esdu = 0.35 - 0.0635 * (h - 10.0) ** 0.25
    assert target[0] / U_k == pytest.approx(TI * esdu / 0.1224144, rel=1e-6)
    # the targets themselves follow eq. 3.27 scaled to TI at the reference height
    assert target[1] / target[0] == pytest.approx(0.8 + h / 100.0, rel=1e-12)
    assert target[2] / target[0] == pytest.approx(0.5 + h / 250.0, rel=1e-12)
    assert got[0] / U_k == pytest.approx(target[0] / U_k, rel=TOL)
    assert got[1] / got[0] == pytest.approx(0.8 + h / 100.0, rel=TOL)
    assert got[2] / got[0] == pytest.approx(0.5 + h / 250.0, rel=TOL)


def test_reference_height_is_a_level_and_kernel_keeps_variance_between_levels() -> None:
    assert level_spacing(10.0, 175.4) == pytest.approx(175.4 / 18)
    spec = WindSpec(speed=U_REF, reference_height=H_REF, direction=0.3, turbulence_intensity=TI)
    fields = [build_wind_field(spec, duration=3000.0, z_max=350.0, dz=25.0, dt=0.1, extent=0.0,
                               rng=np.random.default_rng(s)) for s in SEEDS]
    t = np.arange(0.0, 3000.0, 0.5)
    c, s = math.cos(0.3), math.sin(0.3)
    for h in (175.0, 187.5, 262.5):  # on a level, and half-way between levels
        sig = []
        for f in fields:
            w = f.series(t, [0.0, 0.0, h])[:, 0]
            u = w[:, 0] * c + w[:, 1] * s
            v = -w[:, 0] * s + w[:, 1] * c
            sig.append([(u - u.mean()).std(), v.std(), w[:, 2].std()])
        got = np.mean(sig, axis=0)
        k = h / fields[0].arrays.grid[0]
        tgt = np.array(fields[0].metadata["sigma_target"])
        lo, hi = tgt[math.floor(k)], tgt[math.ceil(k)]
        expect = np.sqrt(0.5 * (lo**2 + hi**2))
        np.testing.assert_allclose(got, expect, rtol=TOL)


@pytest.mark.parametrize(("comp", "c"), [("u", 0), ("v", 1), ("w", 2)])
def test_psd_follows_von_karman_and_minus_five_thirds(ensemble: list[GustRecords], comp: str,
                                                      c: int) -> None:
    g = ensemble[0]
    k = round(H_REF / g.dz)
    f, S = signal.welch(np.array([e.records[k, :, c] for e in ensemble]), fs=1.0 / g.dt,
                        nperseg=4096, axis=-1)
    S = S.mean(axis=0)
    target = psd(f, g.sigmas[k, c], g.lengths[k, c], g.advection[k], comp)
    # band-averaged ratio within 20 % over 0.01-2 Hz (octave bands)
    for f0 in 0.01 * 2.0 ** np.arange(0, 7):
        band = (f >= f0) & (f < 2 * f0)
        assert np.mean(S[band]) / np.mean(target[band]) == pytest.approx(1.0, abs=0.2)
    # inertial range 0.3-3 Hz (x = 2π f a L / U ≫ 1): log-log slope −5/3 within 0.1
    band = (f >= 0.3) & (f <= 3.0)
    slope = np.polyfit(np.log(f[band]), np.log(S[band]), 1)[0]
    assert slope == pytest.approx(-5.0 / 3.0, abs=0.1)


def test_vertical_coherence_is_davenport(ensemble: list[GustRecords]) -> None:
    g = ensemble[0]
    k = round(H_REF / g.dz)
    f, coh = signal.coherence(g.records[k, :, 0], g.records[k + 1, :, 0], fs=1.0 / g.dt,
                              nperseg=2048)
    band = (f > 0.01) & (f < 0.08)
    expected = np.exp(-10.0 * f[band] * g.dz / U_REF) ** 2  # magnitude-squared coherence
    assert np.mean(np.abs(coh[band] - expected)) < 0.08


def test_frozen_turbulence_structure() -> None:
    theta = math.radians(185.0)
    spec = WindSpec(speed=U_REF, reference_height=H_REF, direction=theta, turbulence_intensity=TI)
    f = build_wind_field(spec, duration=120.0, dz=25.0, rng=np.random.default_rng(3))
    e_u = np.array([math.cos(theta), math.sin(theta), 0.0])
    e_v = np.array([-math.sin(theta), math.cos(theta), 0.0])
    h = 175.0
    U = 8.0
    for t in (3.0, 47.3):
        here = f.sample(t, [0.0, 0.0, h])[0]
        # 80 m downwind the same gust arrives 80/U later (Taylor), exactly on a level
        down = f.sample(t + 80.0 / U, 80.0 * e_u + [0.0, 0.0, h])[0]
        np.testing.assert_allclose(down, here, rtol=1e-9, atol=1e-12)
        # across the wind the gust is the same at the same time (full lateral coherence)
        side = f.sample(t, 60.0 * e_v + [0.0, 0.0, h])[0]
        np.testing.assert_allclose(side, here, rtol=1e-9, atol=1e-12)
        # the records are periodic: wrap-around is seamless
        again = f.sample(t + f.period, [0.0, 0.0, h])[0]
        np.testing.assert_allclose(again, here, rtol=1e-9, atol=1e-12)
    # at the ground there is neither mean wind nor gust
    np.testing.assert_array_equal(f.sample(5.0, [[10.0, 20.0, 0.0], [1.0, 2.0, -4.0]]), 0.0)
    assert f.period >= 120.0 + 2 * 500.0 / 3.4  # duration + advection over ±extent


def test_same_seed_same_wind_different_seed_different() -> None:
    spec = WindSpec(speed=5.0, reference_height=175.0, direction=1.0, turbulence_intensity=0.14)
    a = build_wind_field(spec, duration=60.0, rng=np.random.default_rng(42))
    b = build_wind_field(spec, duration=60.0, rng=np.random.default_rng(42))
    c = build_wind_field(spec, duration=60.0, rng=np.random.default_rng(43))
    for x, y in zip(a.arrays, b.arrays, strict=True):
        np.testing.assert_array_equal(x, y)
    assert not np.array_equal(a.arrays.gusts, c.arrays.gusts)
    pts = np.array([[0.0, 0.0, 175.0], [30.0, -40.0, 300.0]])
    np.testing.assert_array_equal(a.sample(12.345, pts), b.sample(12.345, pts))
    assert not np.allclose(a.sample(12.345, pts), c.sample(12.345, pts))


def test_sample_point_equals_sample_points() -> None:
    @njit
    def both(W, t, pts):
        out = np.empty_like(pts)
        one = np.empty_like(pts)
        sample_points(W, t, pts, out)
        for i in range(pts.shape[0]):
            one[i, 0], one[i, 1], one[i, 2] = sample_point(W, t, pts[i, 0], pts[i, 1], pts[i, 2])
        return out, one

    spec = WindSpec(speed=6.0, reference_height=175.0, direction=2.0, turbulence_intensity=0.1,
                    trend=((0.0, 1.0), (60.0, 1.3)))
    f = build_wind_field(spec, duration=60.0)
    rng = np.random.default_rng(0)
    pts = np.column_stack([rng.uniform(-300, 300, 200), rng.uniform(-300, 300, 200),
                           rng.uniform(-5, 600, 200)])
    out, one = both(f.arrays, 17.7, pts)
    np.testing.assert_array_equal(out, one)
    np.testing.assert_array_equal(f.series([3.0, 17.7], pts)[1], out)


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"spectrum": "kaimal"}, UnknownSpectrumError, r"unknown spectrum 'kaimal'"),
        ({"duration": -1.0}, WindParameterError, r"duration must be > 0 s, got -1.0"),
        ({"dz": 0.0}, WindParameterError, r"dz must be > 0 m, got 0.0"),
        ({"dt": math.nan}, WindParameterError, r"dt must be > 0 s, got nan"),
        ({"extent": -5.0}, WindParameterError, r"extent must be >= 0 m, got -5.0"),
        ({"coherence_decay": -1.0}, WindParameterError, r"coherence_decay must be >= 0"),
        ({"vertical_ratio": -0.5}, WindParameterError, r"vertical_ratio must be finite and >= 0"),
        ({"duration": 1e7}, WindParameterError, r"gust records would take .* GB"),
    ],
)
def test_bad_turbulence_parameters(kwargs: dict[str, object], exc: type[Exception],
                                   match: str) -> None:
    spec: dict[str, object] = {"speed": 8.0, "reference_height": 175.0, "direction": 0.0,
                               "turbulence_intensity": 0.1}
    settings: dict[str, object] = {"duration": 60.0}
    for key, value in kwargs.items():
        (spec if key in {f.name for f in dataclasses.fields(WindSpec)} else settings)[key] = value
    with pytest.raises(exc, match=match):
        build_wind_field(WindSpec(**spec), **settings)  # type: ignore[arg-type]


def test_non_finite_queries_give_nan_not_a_crash() -> None:
    f = build_wind_field(WindSpec(speed=6.0, reference_height=175.0, direction=2.0,
                                  turbulence_intensity=0.1), duration=30.0)
    pts = np.array([[0.0, 0.0, math.nan], [math.inf, 0.0, 100.0], [0.0, -math.inf, 50.0],
                    [1e13, 0.0, 10.0], [0.0, 0.0, 100.0]])
    w = f.sample(3.0, pts)
    assert np.all(np.isnan(w[:4])) and np.all(np.isfinite(w[4]))
    assert np.all(np.isnan(f.sample(math.nan, pts)))
    assert np.all(np.isnan(f.series([math.inf], pts)))
