"""Reading and writing flight CSV files, with errors that name the line and the column.

The schema (columns, units, ``# key: value`` metadata lines) is documented in
:mod:`lar_sim_node.io.flight.schema`; a file that breaks it raises
:class:`~lar_sim_node.io.flight.schema.FlightDataError` naming the file, the line and
what was expected.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from lar_sim_node.io.flight.schema import POS_COLS, FlightDataError, FlightRecord, columns

__all__ = ["read_flight_csv", "write_flight_csv"]


def _parse_header(path: Path, header: list[str], line: int) -> tuple[int, bool]:
    """Check the header; return (number of tethers, has wind_up)."""
    names = [h.strip() for h in header]
    dup = sorted({h for h in names if names.count(h) > 1})
    if dup:
        raise FlightDataError(f"{path} line {line}: duplicate columns {', '.join(dup)}")
    n = 0
    while f"tether_{n + 1}_N" in names:
        n += 1
    if n == 0:
        raise FlightDataError(f"{path} line {line}: no tether load-cell columns (tether_1_N, ...)")
    expected = columns(n, "wind_up_mps" in names)
    missing = [c for c in expected if c not in names]
    if missing:
        raise FlightDataError(f"{path} line {line}: missing columns {', '.join(missing)}")
    extra = [c for c in names if c not in expected]
    if extra:
        raise FlightDataError(
            f"{path} line {line}: unknown columns {', '.join(extra)} "
            f"(schema: {', '.join(columns(n, True))})"
        )
    return n, "wind_up_mps" in names


def _read_rows(path: Path) -> Iterator[tuple[int, list[str], bool]]:
    """Yield (line number, fields, True if this is a last line without newline)."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FlightDataError(f"flight CSV {path} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise FlightDataError(f"flight CSV {path} cannot be read: {exc}") from None
    lines = text.splitlines()
    truncated_last = bool(text) and not text.endswith(("\n", "\r"))
    for lineno, row in enumerate(csv.reader(lines), start=1):
        yield lineno, row, truncated_last and lineno == len(lines)


def read_flight_csv(path: str | Path) -> FlightRecord:
    """Read and validate a flight CSV (schema in the module docstring).

    Parameters
    ----------
    path : str or Path
        CSV file.

    Returns
    -------
    FlightRecord

    Raises
    ------
    FlightDataError
        Missing or unknown columns, a row with the wrong number of fields or a
        non-number, NaN or infinite values, non-increasing time, a last line cut off
        (no final newline and too few fields); the message names the line and column.
    """
    path = Path(path)
    meta: dict[str, str] = {}
    header: list[str] | None = None
    rows: list[list[float]] = []
    for lineno, row, truncated in _read_rows(path):
        if not row or not "".join(row).strip():
            continue
        if row[0].lstrip().startswith("#"):
            key, _, value = ",".join(row).lstrip()[1:].partition(":")
            if key.strip():
                meta[key.strip()] = value.strip()
            continue
        if header is None:
            n, wind_up = _parse_header(path, row, lineno)
            header = [h.strip() for h in row]
            continue
        if len(row) != len(header):
            hint = " (file cut off?)" if truncated else ""
            raise FlightDataError(
                f"{path} line {lineno}: {len(row)} fields, expected {len(header)}{hint}"
            )
        values = []
        for col, cell in zip(header, row, strict=True):
            try:
                v = float(cell)
            except ValueError:
                raise FlightDataError(
                    f"{path} line {lineno}, column {col}: not a number: {cell.strip()!r}"
                ) from None
            if not math.isfinite(v):
                raise FlightDataError(
                    f"{path} line {lineno}, column {col}: value is {cell.strip()}"
                )
            values.append(v)
        t = values[header.index("time_s")]
        if rows and t <= rows[-1][0]:
            raise FlightDataError(
                f"{path} line {lineno}, column time_s: {t!r} s is not after the previous "
                f"sample {rows[-1][0]!r} s (time must increase)"
            )
        rows.append([t, *values])
    if header is None:
        raise FlightDataError(f"{path}: no header line (empty file?)")
    if not rows:
        raise FlightDataError(f"{path}: header but no data rows")
    data = np.array(rows)[:, 1:]
    col = {name: data[:, j] for j, name in enumerate(header)}

    def stack(names: list[str]) -> np.ndarray:
        return np.column_stack([col[c] for c in names])

    return FlightRecord(
        t=col["time_s"].copy(),
        platform_position=stack([f"platform_{a}_m" for a in POS_COLS]),
        aerostat_position=stack([f"aerostat_{a}_m" for a in POS_COLS]),
        tether_tension=stack([f"tether_{i + 1}_N" for i in range(n)]),
        leash_tension=col["leash_N"].copy(),
        wind_speed=col["wind_speed_mps"].copy(),
        wind_direction=np.deg2rad(col["wind_dir_deg"]),
        payout=stack([f"payout_{i + 1}_m" for i in range(n)]),
        wind_up=col["wind_up_mps"].copy() if wind_up else np.zeros(len(rows)),
        metadata=meta,
    )


def write_flight_csv(record: FlightRecord, path: str | Path) -> None:
    """Write ``record`` in the schema of :func:`read_flight_csv` (values round-trip exactly).

    ``wind_up_mps`` is written only if any vertical wind is non-zero.
    """
    path = Path(path)
    wind_up = bool(np.any(record.wind_up != 0.0))
    n = record.n_tethers
    cols = np.column_stack(
        [
            record.t,
            record.platform_position,
            record.aerostat_position,
            record.tether_tension,
            record.leash_tension,
            record.wind_speed,
            np.rad2deg(record.wind_direction),
            record.payout,
            *([record.wind_up] if wind_up else []),
        ]
    )
    try:
        with path.open("w", newline="", encoding="utf-8") as fh:
            for key, value in record.metadata.items():
                fh.write(f"# {key}: {value}\n")
            writer = csv.writer(fh, lineterminator="\n")
            writer.writerow(columns(n, wind_up))
            for row in cols:
                writer.writerow([repr(float(v)) for v in row])
    except OSError as exc:
        raise FlightDataError(f"cannot write {path}: {exc.strerror}") from None

