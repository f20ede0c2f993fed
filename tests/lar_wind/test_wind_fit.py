"""Fitting a measured wind record (section 4.2.2) recovers known statistics."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from lar_wind import WindRecordError, WindSpec, build_wind_field
from lar_wind.fit import WindRecord, fit_record, read_record

U, H, TI, THETA = 5.0, 175.0, 0.14, math.radians(185.0)


def _record(seed: int, trend: tuple[tuple[float, float], ...] = ()) -> WindRecord:
    """A 'measured' record: the simulated wind at the platform, sampled at 2 Hz."""
    spec = WindSpec(speed=U, reference_height=H, direction=THETA, turbulence_intensity=TI,
                    trend=trend)
    f = build_wind_field(spec, duration=3000.0, rng=np.random.default_rng(seed),
                         z_max=200.0, dz=25.0, dt=0.1, extent=0.0)  # small and quick
    t = np.arange(0.0, 3000.0, 0.5)
    w = f.series(t, [0.0, 0.0, H])[:, 0]
    return WindRecord(t + 100.0, np.hypot(w[:, 0], w[:, 1]), np.arctan2(w[:, 1], w[:, 0]))


def test_fit_recovers_speed_direction_intensity() -> None:
    fits = [fit_record(_record(s), reference_height=H, trend_degree=0) for s in (0, 1)]
    # tolerance: two 3000-s records, each σ_u scatters ~5 % (see test_wind_turbulence)
    assert np.mean([f.turbulence_intensity for f in fits]) == pytest.approx(TI, rel=0.10)
    for f in fits:
        assert f.speed == pytest.approx(U, rel=0.02)
        assert math.degrees(abs(math.remainder(f.direction - THETA, 2 * math.pi))) < 2.0
        assert f.trend == ()
        assert f.duration == pytest.approx(2999.5)
        # the lateral scatter follows eq. 3.27's σ_v/σ_u = 0.8 + 175/100 = 2.55
        assert f.sigma_v_estimate / f.sigma_u == pytest.approx(2.55, rel=0.15)


def test_fit_recovers_trend_and_round_trips_to_a_wind_spec() -> None:
    rec = _record(2, trend=((0.0, 1.0), (3000.0, 1.3)))
    fit = fit_record(rec, reference_height=H, trend_degree=1, trend_knots=5)
    assert fit.speed == pytest.approx(U * 1.15, rel=0.03)  # mean of the 1 → 1.3 ramp
    t_knots = np.array([k[0] for k in fit.trend])
    speed_knots = np.array([k[1] for k in fit.trend]) * fit.speed
    np.testing.assert_allclose(t_knots, np.linspace(0.0, 2999.5, 5))
    np.testing.assert_allclose(speed_knots, U * (1.0 + 0.3 * t_knots / 3000.0), rtol=0.05)
    # σ_u is TI·U of the base wind; relative to the record mean it is TI/1.15
    assert fit.turbulence_intensity == pytest.approx(TI / 1.15, rel=0.15)
    spec = fit.wind_spec()
    assert spec.reference_height == H and spec.trend == fit.trend
    assert spec.speed == fit.speed and spec.turbulence_intensity == fit.turbulence_intensity
    field = build_wind_field(spec, duration=10.0)
    assert field.mean_velocity([0.0, 0.0, H], t=0.0)[0] == pytest.approx(
        speed_knots[0] * np.array([math.cos(fit.direction), math.sin(fit.direction), 0.0]),
        rel=1e-6, abs=1e-9)
    prof = fit.profile(np.array([H, 300.0]))
    assert prof[0, 0] == pytest.approx(fit.turbulence_intensity, rel=1e-12)
    assert prof[1, 0] / prof[0, 0] == pytest.approx(0.0879566 / 0.1224144, rel=1e-5)


def test_read_record_both_direction_conventions(tmp_path: Path) -> None:
    a = tmp_path / "a.csv"
    a.write_text("# anemometer at 175 m\ntime_s,speed_mps,direction_deg\n0,5,185\n1,6,175\n"
                 + "".join(f"{i},5,180\n" for i in range(2, 12)))
    rec = read_record(a)
    assert rec.t.shape == (12,) and rec.speed[1] == 6.0
    assert rec.direction[0] == pytest.approx(math.radians(185.0))
    b = tmp_path / "b.csv"
    # coming from the south (180° clockwise from north) = blowing toward north (+X): θ_w = 0
    b.write_text("time_s,direction_from_deg,speed_mps\n"
                 + "".join(f"{i},180,4\n" for i in range(12)))
    rec_b = read_record(b)
    assert math.remainder(float(rec_b.direction[0]), 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
    assert rec_b.speed[0] == 4.0


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("time_s,speed_mps\n0,1\n", r"missing column 'direction_from_deg'"),
        ("time_s,speed_mps,direction_deg\n0,x,1\n", r"non-numeric or missing value"),
        ("time_s,speed_mps,direction_deg\n" + "".join(f"{i},1,0\n" for i in range(3)),
         r"need at least 10 samples, got 3"),
        ("time_s,speed_mps,direction_deg\n" + "".join(f"{i % 5},1,0\n" for i in range(12)),
         r"time_s must increase strictly, data row 6: 0.0"),
        ("time_s,speed_mps,direction_deg\n" + "".join(f"{i},-1,0\n" for i in range(12)),
         r"speed_mps must be >= 0, got -1.0"),
        ("time_s,speed_mps,direction_deg\n" + "".join(f"{i},nan,0\n" for i in range(12)),
         r"speed_mps must be finite, got nan at data row 1"),
        ("", r"empty file"),
    ],
)
def test_bad_records(tmp_path: Path, text: str, match: str) -> None:
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(WindRecordError, match=match):
        read_record(p)


def test_bad_fit_parameters(tmp_path: Path) -> None:
    with pytest.raises(WindRecordError, match=r"cannot read"):
        read_record(tmp_path / "missing.csv")
    calm = WindRecord(np.arange(12.0), np.zeros(12), np.zeros(12))
    with pytest.raises(WindRecordError, match=r"mean speed of the record is 0 m/s"):
        fit_record(calm, reference_height=H)
    rec = WindRecord(np.arange(12.0), np.ones(12), np.zeros(12))
    with pytest.raises(WindRecordError, match=r"reference_height must be > 0 m, got -1.0"):
        fit_record(rec, reference_height=-1.0)
    with pytest.raises(WindRecordError, match=r"trend_degree must be in 0..5, got 7"):
        fit_record(rec, reference_height=H, trend_degree=7)
    with pytest.raises(WindRecordError, match=r"trend_knots must be >= 2, got 1"):
        fit_record(rec, reference_height=H, trend_knots=1)
