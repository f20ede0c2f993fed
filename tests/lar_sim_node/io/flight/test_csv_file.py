"""Flight CSV files: exact round trip; missing, unknown, bad and truncated input named by line
and column."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from flight_samples import synthetic_record

from lar_sim_node.io.flight import (
    FlightDataError,
    read_flight_csv,
    write_flight_csv,
)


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
