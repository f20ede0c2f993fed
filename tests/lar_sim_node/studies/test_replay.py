"""``lar replay``: a flight record through the tether-only model (sections 4.2.1, 5.2.3).

The reference flights in ``data/flights/`` are SYNTHETIC (our complete model, see
``scripts/make_reference_flights.py``); replaying one must reproduce its platform motion.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from lar_sim_node.config.search import shipped_data_dir
from lar_sim_node.io.bag import BagCorruptError
from lar_sim_node.io.flight import FlightDataError, FlightRecord, flight_to_bag, read_flight_csv
from lar_sim_node.studies.replay import (
    ReplayResult,
    load_flight,
    replay_flight,
    resolve_controller,
    write_report,
)

ROOT = Path(__file__).resolve().parents[3]
FLIGHTS = shipped_data_dir() / "flights"
#: The record of the 10 % reproduction test and its length [s] (< 60 s test on this machine).
REPRO_FLIGHT = "flight_2004_03_23"
REPRO_SECONDS = 120.0


def _slice(rec: FlightRecord, seconds: float, start: float = 0.0) -> FlightRecord:
    t = rec.t - rec.t[0]
    keep = (t >= start) & (t <= start + seconds + 1e-9)
    return dataclasses.replace(rec, **{f.name: getattr(rec, f.name)[keep]
                                       for f in dataclasses.fields(rec)
                                       if f.name != "metadata"})


def _reference(name: str) -> FlightRecord:
    return read_flight_csv(FLIGHTS / f"{name}_synthetic.csv")


@pytest.fixture(scope="module")
def short_record() -> FlightRecord:
    """4 s of the May 6, 2005 reference flight (flown with the field PID)."""
    return _slice(_reference("flight_2005_05_06"), 4.0)


@pytest.fixture(scope="module")
def short_result(short_record: FlightRecord) -> ReplayResult:
    return replay_flight(short_record, "flight_2005_05_06", seed=3, source="a.csv")


def test_reference_flights_are_labelled_synthetic() -> None:
    names = sorted(p.name for p in FLIGHTS.glob("*_synthetic.csv"))
    assert len(names) == 6, names
    for name in names:
        rec = read_flight_csv(FLIGHTS / name)
        assert rec.metadata["synthetic"] == "true"
        assert rec.metadata["generator"] == "scripts/make_reference_flights.py"
        assert int(rec.metadata["seed"]) >= 0
        assert rec.metadata["flight"] == name.removesuffix("_synthetic.csv")
        dt = np.diff(rec.t)
        assert np.allclose(dt, 0.1, atol=1e-6), name  # the rig's 10 Hz GPS
    assert "SYNTHETIC" in (FLIGHTS / "README.md").read_text()


def test_controller_as_flown_and_opposite(short_record: FlightRecord) -> None:
    from lar_sim_node.config.loader import load_scenario

    sc05 = load_scenario("flight_2005_05_06")
    sc04 = load_scenario("flight_2004_03_11")
    assert resolve_controller("as-flown", sc05, short_record) == ("pid", "pid")
    assert resolve_controller("opposite", sc05, short_record) == ("none", "pid")
    passive = dataclasses.replace(short_record, metadata={"controller": "none"})
    assert resolve_controller("opposite", sc05, passive) == ("pid", "none")
    # no metadata: the scenario's controller flew; a passive scenario's opposite is a PID
    bare = dataclasses.replace(short_record, metadata={})
    assert resolve_controller("as-flown", sc04, bare) == ("none", "none")
    assert resolve_controller("opposite", sc04, bare) == ("pid", "none")
    assert resolve_controller("lqg", sc04, bare) == ("lqg", "none")


def test_replay_is_deterministic_and_writes_the_report(short_record: FlightRecord,
                                                       short_result: ReplayResult,
                                                       tmp_path: Path) -> None:
    a = short_result
    b = replay_flight(short_record, "flight_2005_05_06", seed=3, source="a.csv")
    assert a.numbers() == b.numbers()
    assert np.array_equal(a.simulated_position, b.simulated_position)
    assert a.controller == "pid" and a.controller_flown == "pid"
    # the replay starts from the static equilibrium under w(t_0): the platform is near the
    # measured one (within the motion plus a few cm of model/equilibrium difference)
    assert np.linalg.norm(a.simulated_truth[0] - short_record.platform_position[0]) < 0.1
    paths = write_report(a, tmp_path / "rep")
    for key in ("json", "md", "positions", "psd", "tensions"):
        assert paths[key].stat().st_size > 0, key
    for key in ("positions", "psd", "tensions"):
        assert paths[key].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    md = paths["md"].read_text()
    assert "| quantity | unit | measured σ | simulated σ | diff %" in md
    sx = a.stat("platform_x")
    assert f"| platform_x | m | {sx.measured_std:.4f} | {sx.simulated_std:.4f} |" in md
    assert "**synthetic**" in md
    doc = json.loads(paths["json"].read_text())
    names = [s["name"] for s in doc["stats"]]
    assert names == ["platform_x", "platform_y", "platform_z", "platform_horizontal",
                     "tether_1", "tether_2", "tether_3"]
    assert doc["stats"][0]["measured_std"] == pytest.approx(sx.measured_std, rel=1e-12)
    assert doc["controller"] == "pid" and doc["timing"]["wall_s"] > 0


def test_replay_of_the_bag_equals_the_csv(short_record: FlightRecord,
                                         short_result: ReplayResult, tmp_path: Path) -> None:
    flight_to_bag(short_record, tmp_path / "bag")
    rec = load_flight(tmp_path / "bag")
    assert rec.metadata["controller"] == "pid"
    b = replay_flight(rec, "flight_2005_05_06", seed=3)
    # the bag stores times in integer ns: equal up to that rounding
    for sa, sb in zip(short_result.stats, b.stats, strict=True):
        assert sb.measured_std == pytest.approx(sa.measured_std, rel=1e-9)
        assert sb.simulated_std == pytest.approx(sa.simulated_std, rel=1e-6)


@pytest.mark.slow
def test_replay_reproduces_the_platform_motion_within_10_percent() -> None:
    """Replay (docs/recording.md): tether-only model driven by the record's leash force gives the
    platform standard deviations of the complete-model flight within 10 % (Table 4.3).

    March 23 is the most sensitive 2004 flight (tether 3 nearly slack, σ ≈ 1 m); with the
    plain chord direction of eq. 4.2 its replay is ≈ 29 % too soft (docs/recording.md),
    with the sag-corrected direction ≈ 2.5 %."""
    rec = _slice(_reference(REPRO_FLIGHT), REPRO_SECONDS)
    res = replay_flight(rec, REPRO_FLIGHT, seed=0, leash_direction="sag")
    for name in ("platform_x", "platform_y", "platform_z"):
        s = res.stat(name)
        assert abs(s.diff_pct) < 10.0, (name, s.measured_std, s.simulated_std)
    for i in (1, 2, 3):
        assert abs(res.stat(f"tether_{i}").diff_pct) < 10.0


def test_corrupt_or_truncated_records_are_clear_errors(tmp_path: Path,
                                                       short_record: FlightRecord) -> None:
    text = (FLIGHTS / "flight_2005_05_06_synthetic.csv").read_text()
    cut = tmp_path / "cut.csv"
    cut.write_text(text[:4000])  # cut inside a row
    with pytest.raises(FlightDataError, match=r"cut.csv line \d+: \d+ fields, expected 17 "
                                              r"\(file cut off\?\)"):
        load_flight(cut)
    lines = text.splitlines(keepends=True)
    head = [ln for ln in lines if ln.startswith("#")]
    short = tmp_path / "short.csv"
    short.write_text("".join(lines[: len(head) + 6]))
    with pytest.raises(FlightDataError, match=r"5 samples; replay needs at least 16"):
        load_flight(short)
    bad = tmp_path / "bad.csv"
    row = lines[len(head) + 3].split(",")
    row[3] = "x" + row[3]  # platform_z_m of the third data row
    bad.write_text("".join([*lines[: len(head) + 3], ",".join(row), *lines[len(head) + 4:]]))
    with pytest.raises(FlightDataError, match=rf"bad.csv line {len(head) + 4}, column "
                                              r"platform_z_m: not a number: 'x"):
        load_flight(bad)
    with pytest.raises(FlightDataError, match=r"nope.csv does not exist"):
        load_flight(tmp_path / "nope.csv")
    flight_to_bag(short_record, tmp_path / "bag")
    mcap = next((tmp_path / "bag").glob("*.mcap"))
    mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
    with pytest.raises(BagCorruptError, match=r"is unreadable: .*try `lar bag repair"):
        load_flight(tmp_path / "bag")
    (tmp_path / "bag" / "metadata.yaml").unlink()
    with pytest.raises(BagCorruptError, match=r"has no metadata.yaml"):
        load_flight(mcap)
    # a bag of a run without an aerostat has no aerostat fixes to replay
    no_aero = dataclasses.replace(
        short_record, aerostat_position=np.full_like(short_record.aerostat_position, np.nan))
    flight_to_bag(no_aero, tmp_path / "no_aero")
    with pytest.raises(FlightDataError, match=r"no_aero: no /lar/gps/platform stamp after "
                                              r"the first sample of every topic"):
        load_flight(tmp_path / "no_aero")


def test_bad_replay_settings_are_config_errors(short_record: FlightRecord) -> None:
    from lar_sim_node.errors import LarConfigError

    with pytest.raises(LarConfigError, match=r"leash direction must be chord or sag, "
                                             r"got 'tangent'"):
        replay_flight(short_record, "flight_2005_05_06", leash_direction="tangent")
    with pytest.raises(LarConfigError, match=r"skip must be in \[0, 4\) s, got 5"):
        replay_flight(short_record, "flight_2005_05_06", skip=5)


def test_cli_replay_errors_are_one_line(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    from lar_sim_node.cli import main

    cut = tmp_path / "cut.csv"
    cut.write_text((FLIGHTS / "flight_2005_05_06_synthetic.csv").read_text()[:4000])
    assert main(["replay", str(cut), "--scenario", "flight_2005_05_06"]) == 2  # a user error
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "file cut off?" in err and err.startswith("lar replay: ")
    ok = tmp_path / "ok.csv"
    ok.write_text((FLIGHTS / "flight_2005_05_06_synthetic.csv").read_text())
    assert main(["replay", str(ok), "--scenario", "flight_2005_05_06", "--skip", "1e6"]) == 2
    assert "skip must be in [0, " in capsys.readouterr().err
