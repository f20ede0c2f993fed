"""Flight CSV schema: validation errors, eq. 4.2, CSV → bag → CSV round trip."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from lar_msgs.topics import GPS_PLATFORM, LEASH_FORCE, LOAD_CELLS, WINCH_STATE, WIND_PLATFORM
from lar_sim_node.io.bag import bag_info
from lar_sim_node.io.flight_csv import (
    FlightDataError,
    FlightRecord,
    bag_to_flight,
    export_bag_csv,
    import_flight_csv,
    leash_force,
    read_flight_csv,
    write_flight_csv,
)


def synthetic_record(k: int = 50, n: int = 3, seed: int = 4) -> FlightRecord:
    rng = np.random.default_rng(seed)
    t = 0.1 * np.arange(k) + 12.3
    return FlightRecord(
        t=t,
        platform_position=np.array([0.1, -0.2, 175.0]) + 0.05 * rng.standard_normal((k, 3)),
        aerostat_position=np.array([20.0, 3.0, 330.0]) + 0.5 * rng.standard_normal((k, 3)),
        tether_tension=1400.0 + 40.0 * rng.standard_normal((k, n)),
        leash_tension=3000.0 + 100.0 * rng.standard_normal(k),
        wind_speed=np.abs(4.0 + rng.standard_normal(k)),
        wind_direction=np.deg2rad(185.0 + 5.0 * rng.standard_normal(k)),
        payout=0.01 * np.cumsum(rng.standard_normal((k, n)), axis=0),
        metadata={"synthetic": "true", "seed": str(seed)},
    )


def test_leash_force_is_eq_4_2() -> None:
    w = leash_force(np.array([100.0]), np.array([[0.0, 0.0, 0.0]]), np.array([[3.0, 0.0, 4.0]]))
    np.testing.assert_allclose(w, [[60.0, 0.0, 80.0]])
    with pytest.raises(FlightDataError, match="sample 0: platform and aerostat GPS coincide"):
        leash_force(np.array([1.0]), np.zeros((1, 3)), np.zeros((1, 3)))


def test_csv_round_trip_is_exact(tmp_path: Path) -> None:
    rec = synthetic_record()
    write_flight_csv(rec, tmp_path / "f.csv")
    text = (tmp_path / "f.csv").read_text().splitlines()
    assert text[0] == "# synthetic: true"
    assert text[2].startswith("time_s,platform_x_m,platform_y_m,platform_z_m,aerostat_x_m")
    assert "tether_3_N,leash_N,wind_speed_mps,wind_dir_deg,payout_1_m" in text[2]
    back = read_flight_csv(tmp_path / "f.csv")
    assert back.n_tethers == 3 and back.n_samples == 50
    assert back.metadata == {"synthetic": "true", "seed": "4"}
    for name in ("t", "platform_position", "aerostat_position", "tether_tension", "payout"):
        np.testing.assert_array_equal(getattr(back, name), getattr(rec, name), err_msg=name)
    np.testing.assert_allclose(back.wind_direction, rec.wind_direction, rtol=1e-15)


def test_import_export_round_trip(tmp_path: Path) -> None:
    rec = synthetic_record(k=40, n=4)
    write_flight_csv(rec, tmp_path / "in.csv")
    n_msgs = import_flight_csv(tmp_path / "in.csv", tmp_path / "bag")
    assert n_msgs == 40 * 6
    info = bag_info(tmp_path / "bag")
    counts = {t.topic: t.count for t in info.topics}
    assert counts == {
        "/lar/gps/aerostat": 40,
        GPS_PLATFORM: 40,
        LEASH_FORCE: 40,
        LOAD_CELLS: 40,
        WINCH_STATE: 40,
        WIND_PLATFORM: 40,
    }
    assert info.start_ns == round(12.3e9)
    # an independent decoder sees eq. 4.2 on /lar/leash_force and the load-cell layout
    with (tmp_path / "bag" / "bag.mcap").open("rb") as fh:
        decoded = list(
            make_reader(fh, decoder_factories=[DecoderFactory()]).iter_decoded_messages()
        )
    force = [d for _, ch, _, d in decoded if ch.topic == LEASH_FORCE]
    cells = [d for _, ch, _, d in decoded if ch.topic == LOAD_CELLS]
    np.testing.assert_allclose(
        [[f.vector.x, f.vector.y, f.vector.z] for f in force], rec.leash_force(), rtol=1e-12
    )
    assert list(cells[0].name) == ["tether_1", "tether_2", "tether_3", "tether_4", "leash"]
    assert force[0].header.frame_id == "lar_world"

    rows = export_bag_csv(tmp_path / "bag", tmp_path / "out.csv")
    assert rows == 40
    back = read_flight_csv(tmp_path / "out.csv")
    assert back.metadata["synthetic"] == "true" and back.metadata["seed"] == "4"
    np.testing.assert_allclose(back.t, rec.t, atol=1e-9, rtol=0)
    for name in ("platform_position", "aerostat_position", "tether_tension", "payout"):
        np.testing.assert_array_equal(getattr(back, name), getattr(rec, name), err_msg=name)
    np.testing.assert_array_equal(back.leash_tension, rec.leash_tension)
    np.testing.assert_allclose(back.wind_speed, rec.wind_speed, rtol=1e-13)
    np.testing.assert_allclose(back.wind_direction, rec.wind_direction, rtol=1e-13)
    np.testing.assert_allclose(back.leash_force(), rec.leash_force(), rtol=1e-12)


def test_cli_import_and_export(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from lar_sim_node.cli import main

    write_flight_csv(synthetic_record(k=5), tmp_path / "in.csv")
    assert main(["import-flight", str(tmp_path / "in.csv"), str(tmp_path / "bag")]) == 0
    assert "wrote 30 messages" in capsys.readouterr().out
    assert main(["export", str(tmp_path / "bag"), str(tmp_path / "out.csv")]) == 0
    assert read_flight_csv(tmp_path / "out.csv").n_samples == 5
    assert main(["export", str(tmp_path / "bag"), str(tmp_path / "out.csv")]) == 2
    assert "exists already; pass --force" in capsys.readouterr().err
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,platform_x_m\n0,1\n")
    # the installed console script: one line on stderr, no traceback, no bag left behind
    out = subprocess.run(
        [str(Path(sys.executable).parent / "lar"), "import-flight", str(bad), str(tmp_path / "b2")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert out.returncode == 1
    assert "no tether load-cell columns" in out.stderr and "Traceback" not in out.stderr
    assert not (tmp_path / "b2").exists()


def _good_csv(tmp_path: Path) -> tuple[Path, list[str]]:
    write_flight_csv(synthetic_record(k=6, n=3), tmp_path / "good.csv")
    return tmp_path / "good.csv", (tmp_path / "good.csv").read_text().splitlines()


def _write(tmp_path: Path, lines: list[str], end: str = "\n") -> Path:
    p = tmp_path / "bad.csv"
    p.write_text("\n".join(lines) + end)
    return p


def test_missing_and_unknown_columns(tmp_path: Path) -> None:
    _, lines = _good_csv(tmp_path)
    header = lines[2].split(",")
    dropped = [h for h in header if h not in ("leash_N", "payout_2_m")]
    body = [",".join("1" for _ in dropped)]
    with pytest.raises(FlightDataError, match=r"bad.csv line 1: missing columns payout_2_m"):
        _write(tmp_path, [",".join(h for h in header if h != "payout_2_m"), *body])
        read_flight_csv(tmp_path / "bad.csv")
    with pytest.raises(FlightDataError, match=r"line 1: missing columns leash_N, payout_2_m"):
        read_flight_csv(_write(tmp_path, [",".join(dropped), *body]))
    with pytest.raises(FlightDataError, match=r"line 1: unknown columns humidity_pct"):
        read_flight_csv(_write(tmp_path, [lines[2] + ",humidity_pct"]))
    with pytest.raises(FlightDataError, match=r"line 1: duplicate columns leash_N"):
        read_flight_csv(_write(tmp_path, [lines[2] + ",leash_N"]))


def test_bad_values_name_line_and_column(tmp_path: Path) -> None:
    _, lines = _good_csv(tmp_path)
    header = lines[2].split(",")
    row = lines[5].split(",")  # line 6 of the file
    col = header.index("tether_2_N")
    bad = [*row]
    bad[col] = "abc"
    with pytest.raises(FlightDataError, match=r"line 6, column tether_2_N: not a number: 'abc'"):
        read_flight_csv(_write(tmp_path, [*lines[:5], ",".join(bad), *lines[6:]]))
    bad[col] = "nan"
    with pytest.raises(FlightDataError, match=r"line 6, column tether_2_N: value is nan"):
        read_flight_csv(_write(tmp_path, [*lines[:5], ",".join(bad), *lines[6:]]))
    swapped = [*lines[:4], lines[5], lines[4], *lines[6:]]  # time goes backwards at line 6
    with pytest.raises(FlightDataError, match=r"line 6, column time_s: .* is not after"):
        read_flight_csv(_write(tmp_path, swapped))
    with pytest.raises(FlightDataError, match=r"line 7: 15 fields, expected 16"):
        read_flight_csv(_write(tmp_path, [*lines[:6], ",".join(row[:-1]), *lines[7:]]))


def test_truncated_and_empty_files(tmp_path: Path) -> None:
    _, lines = _good_csv(tmp_path)
    cut = "\n".join(lines)[:-25]  # the last line loses its tail and the newline
    p = tmp_path / "cut.csv"
    p.write_text(cut)
    with pytest.raises(
        FlightDataError, match=r"cut.csv line 9: \d+ fields, expected 16 \(file cut off\?\)"
    ):
        read_flight_csv(p)
    with pytest.raises(FlightDataError, match="no header line"):
        read_flight_csv(_write(tmp_path, ["# only: comments"]))
    with pytest.raises(FlightDataError, match="header but no data rows"):
        read_flight_csv(_write(tmp_path, lines[:3]))
    with pytest.raises(FlightDataError, match="does not exist"):
        read_flight_csv(tmp_path / "nope.csv")


def test_export_of_bag_without_flight_topics(tmp_path: Path) -> None:
    from lar_sim_node.io.bag import BagWriter

    with BagWriter(tmp_path / "bag") as w:
        w.add_topic("/lar/other", "std_msgs/msg/String")
    with pytest.raises(FlightDataError, match=r"no /lar/gps/platform messages to export"):
        bag_to_flight(tmp_path / "bag")


def test_flight_from_run_histories_samples_at_the_control_instants() -> None:
    from lar_sim_node.io.flight_csv import flight_from_histories

    t = 0.001 * np.arange(1, 501)  # 1 kHz plant rows, end of each step
    k = t.size
    h = {
        "t": t,
        "platform_position": np.column_stack([t, 2 * t, 175.0 + 0 * t]),
        "aerostat_position": np.column_stack([t, 0 * t, 330.0 + 0 * t]),
        "tether_tension_top": np.column_stack([1000 + t, 1100 + t, 1200 + t]),
        "leash_tension": 3000 + t,
        "wind_platform": np.tile([0.0, 4.0, 0.5], (k, 1)),
        "control_t": np.array([0.1, 0.2, 0.3, 0.4]),
        "gps_platform": np.array([[0.1, 0.2, 175.0]] * 4) + 0.001,
        "gps_aerostat": np.array([[0.0, 0.0, 330.0]] * 4),
        "measured_payout": np.zeros((4, 3)),
    }
    rec = flight_from_histories(h, metadata={"synthetic": "true", "seed": "3"})
    np.testing.assert_array_equal(rec.t, [0.1, 0.2, 0.3, 0.4])
    np.testing.assert_allclose(rec.tether_tension[:, 0], 1000 + rec.t)  # row at t, not after
    np.testing.assert_allclose(rec.leash_tension, 3000 + rec.t)
    np.testing.assert_allclose(rec.platform_position, h["gps_platform"])  # GPS by default
    np.testing.assert_allclose(rec.wind_speed, 4.0)
    np.testing.assert_allclose(np.rad2deg(rec.wind_direction), 90.0)  # blowing toward +Y
    np.testing.assert_allclose(rec.wind_velocity(), np.tile([0.0, 4.0, 0.5], (4, 1)), atol=1e-12)
    truth = flight_from_histories(h, use_truth=True)
    np.testing.assert_allclose(truth.platform_position[:, 1], 2 * rec.t)
    assert rec.metadata == {"synthetic": "true", "seed": "3"}
    with pytest.raises(FlightDataError, match="no controller rows"):
        flight_from_histories({**h, "control_t": np.zeros(0)})
