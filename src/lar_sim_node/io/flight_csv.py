"""Flight data as CSV: the documented schema, validation, and conversion to and from bags.

Schema (one row per logged sample; the field rig logged every sensor at one rate)
--------------------------------------------------------------------------------
Optional leading comment lines ``# key: value`` carry metadata (``synthetic: true``,
``generator``, ``seed``, ``flight``, ...). The first non-comment line is the header; every
column name ends in its unit:

==========================  =======  ===============================================
column                      unit     meaning
==========================  =======  ===============================================
``time_s``                  s        sample time, strictly increasing
``platform_{x,y,z}_m``      m        platform GPS antenna, world frame
``aerostat_{x,y,z}_m``      m        aerostat GPS antenna (leash attachment), world
``tether_{i}_N``            N        load cell of tether i = 1..n at the platform
``leash_N``                 N        leash load cell T_L at the aerostat attachment
``wind_speed_mps``          m/s      horizontal wind speed (2-axis anemometer)
``wind_dir_deg``            deg      direction the wind blows *toward*, from +X
                                     (north) toward +Y (west): the thesis' θ_w,
                                     180° = wind from the north (as ``WindParams``)
``payout_{i}_m``            m        winch payout u_i (> 0 pays out), i = 1..n
``wind_up_mps`` (optional)  m/s      vertical wind, 0 if absent
==========================  =======  ===============================================

World frame: origin at the winch-circle centre, X north, Y west, Z up. The number of
tethers n is the number of ``tether_i_N`` columns; ``payout_i_m`` must match it.

Bag mapping (topic names from :mod:`lar_msgs.topics`): ``/lar/gps/platform`` and
``/lar/gps/aerostat`` (PointStamped), ``/lar/load_cells`` (JointState, ``tether_1..n,
leash``, effort [N]), ``/lar/wind/platform`` (Vector3Stamped velocity [m/s]),
``/lar/winch/state`` (JointState, ``winch_i``, position = payout [m], velocity = its
finite-difference rate [m/s]) and ``/lar/leash_force`` (Vector3Stamped, eq. 4.2).
Messages are serialized with the rosbags typestore (no rclpy); header stamps and bag
log times are ``time_s`` (plus an optional offset of the log time).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from lar_msgs.topics import (
    GPS_AEROSTAT,
    GPS_PLATFORM,
    LEASH_FORCE,
    LOAD_CELLS,
    TOPIC_BY_NAME,
    WINCH_STATE,
    WIND_PLATFORM,
    WORLD_FRAME,
)
from lar_sim_node.errors import LarError
from lar_sim_node.io.bagio import (
    BagWriter,
    StorageFormat,
    bag_topics,
    default_typestore,
    read_messages,
    serialize,
)
from lar_sim_node.model.leash_force import leash_force as _eq_4_2

__all__ = [
    "FLIGHT_TOPICS",
    "FlightDataError",
    "FlightRecord",
    "bag_to_flight",
    "export_bag_csv",
    "flight_from_histories",
    "flight_to_bag",
    "import_flight_csv",
    "leash_force",
    "read_flight_csv",
    "write_flight_csv",
]

#: Topics a flight record maps to (the one place this module names them).
FLIGHT_TOPICS: tuple[str, ...] = (
    GPS_PLATFORM,
    GPS_AEROSTAT,
    LOAD_CELLS,
    WIND_PLATFORM,
    WINCH_STATE,
    LEASH_FORCE,
)
_POS_COLS = ("x", "y", "z")


class FlightDataError(LarError, ValueError):
    """A flight CSV (or a bag being exported) does not follow the schema."""


def leash_force(
    leash_tension: np.ndarray, platform_position: np.ndarray, aerostat_position: np.ndarray
) -> np.ndarray:
    r"""Leash force on the platform side from the measured tension and the two GPS fixes.

    .. math:: \mathbf{w} = T_L \, (\mathbf{r}_a - \mathbf{r}_p) / \|\mathbf{r}_a - \mathbf{r}_p\|

    Parameters
    ----------
    leash_tension : array_like, shape (n,)
        T_L, leash load cell [N].
    platform_position, aerostat_position : array_like, shape (n, 3)
        r_p and r_a, GPS fixes [m] (world frame).

    Returns
    -------
    numpy.ndarray, shape (n, 3)
        w [N], pointing from the platform toward the aerostat.

    Notes
    -----
    Eq. 4.2 (section 4.2.1): the load cell gives only |w|; its direction is taken along
    the platform→aerostat GPS baseline. Raises :class:`FlightDataError` where the two
    antennas coincide.
    """
    d = np.asarray(aerostat_position, dtype=float) - np.asarray(platform_position, dtype=float)
    norm = np.linalg.norm(d, axis=1)
    if np.any(norm <= 0.0):
        k = int(np.flatnonzero(norm <= 0.0)[0])
        raise FlightDataError(f"sample {k}: platform and aerostat GPS coincide; eq. 4.2 undefined")
    return _eq_4_2(leash_tension, aerostat_position, platform_position)


@dataclass(frozen=True)
class FlightRecord:
    """A flight's measurements on a common time base (all SI, world frame).

    Attributes
    ----------
    t : numpy.ndarray, shape (k,)
        Sample times [s], strictly increasing.
    platform_position, aerostat_position : numpy.ndarray, shape (k, 3)
        GPS fixes r_p, r_a [m].
    tether_tension : numpy.ndarray, shape (k, n)
        Load cells at the platform end of tethers 1..n [N].
    leash_tension : numpy.ndarray, shape (k,)
        T_L [N].
    wind_speed : numpy.ndarray, shape (k,)
        Horizontal wind speed [m/s].
    wind_direction : numpy.ndarray, shape (k,)
        θ_w, direction the wind blows toward, from +X toward +Y [rad].
    payout : numpy.ndarray, shape (k, n)
        Winch payouts u_i [m].
    wind_up : numpy.ndarray, shape (k,)
        Vertical wind [m/s] (zeros if not measured).
    metadata : Mapping[str, str]
        ``# key: value`` lines of the CSV (e.g. ``synthetic: true``).

    Notes
    -----
    What the replay against the model (sections 4.2.1, 5.2.3) needs: :attr:`t`,
    :meth:`leash_force` (w(t), eq. 4.2) as the prescribed input and
    :attr:`platform_position` as the measurement to compare with.
    """

    t: np.ndarray
    platform_position: np.ndarray
    aerostat_position: np.ndarray
    tether_tension: np.ndarray
    leash_tension: np.ndarray
    wind_speed: np.ndarray
    wind_direction: np.ndarray
    payout: np.ndarray
    wind_up: np.ndarray = field(default_factory=lambda: np.zeros(0))
    metadata: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        k = self.t.shape[0]
        if self.wind_up.shape[0] == 0 and k:
            object.__setattr__(self, "wind_up", np.zeros(k))
        shapes = {
            "platform_position": (k, 3),
            "aerostat_position": (k, 3),
            "tether_tension": (k, self.n_tethers),
            "leash_tension": (k,),
            "wind_speed": (k,),
            "wind_direction": (k,),
            "payout": (k, self.n_tethers),
            "wind_up": (k,),
        }
        for name, shape in shapes.items():
            got = getattr(self, name).shape
            if got != shape:
                raise FlightDataError(f"flight record: {name} must have shape {shape}, got {got}")

    @property
    def n_tethers(self) -> int:
        """Number of support tethers n."""
        return int(self.tether_tension.shape[1]) if self.tether_tension.ndim == 2 else 0

    @property
    def n_samples(self) -> int:
        """Number of samples k."""
        return int(self.t.shape[0])

    def leash_force(self) -> np.ndarray:
        """w(t) of eq. 4.2, shape (k, 3) [N]; see :func:`leash_force`."""
        return leash_force(self.leash_tension, self.platform_position, self.aerostat_position)

    def wind_velocity(self) -> np.ndarray:
        """Wind velocity at the platform, shape (k, 3) [m/s] (from speed and θ_w)."""
        c, s = np.cos(self.wind_direction), np.sin(self.wind_direction)
        return np.column_stack([self.wind_speed * c, self.wind_speed * s, self.wind_up])

    def payout_rate(self) -> np.ndarray:
        """Finite-difference payout speed u̇, shape (k, n) [m/s] (zeros for one sample)."""
        if self.n_samples < 2:
            return np.zeros_like(self.payout)
        return np.gradient(self.payout, self.t, axis=0)

    def leash_force_series(self) -> np.ndarray:
        """Columns ``t, wx, wy, wz`` (k, 4) for ``LeashForceSpec.series_file``."""
        return np.column_stack([self.t, self.leash_force()])


# -- CSV ------------------------------------------------------------------------------
def _columns(n: int, wind_up: bool) -> list[str]:
    cols = ["time_s"]
    cols += [f"platform_{a}_m" for a in _POS_COLS] + [f"aerostat_{a}_m" for a in _POS_COLS]
    cols += [f"tether_{i + 1}_N" for i in range(n)] + ["leash_N"]
    cols += ["wind_speed_mps", "wind_dir_deg"] + [f"payout_{i + 1}_m" for i in range(n)]
    return cols + (["wind_up_mps"] if wind_up else [])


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
    expected = _columns(n, "wind_up_mps" in names)
    missing = [c for c in expected if c not in names]
    if missing:
        raise FlightDataError(f"{path} line {line}: missing columns {', '.join(missing)}")
    extra = [c for c in names if c not in expected]
    if extra:
        raise FlightDataError(
            f"{path} line {line}: unknown columns {', '.join(extra)} "
            f"(schema: {', '.join(_columns(n, True))})"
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
        platform_position=stack([f"platform_{a}_m" for a in _POS_COLS]),
        aerostat_position=stack([f"aerostat_{a}_m" for a in _POS_COLS]),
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
            writer.writerow(_columns(n, wind_up))
            for row in cols:
                writer.writerow([repr(float(v)) for v in row])
    except OSError as exc:
        raise FlightDataError(f"cannot write {path}: {exc.strerror}") from None


# -- bags -----------------------------------------------------------------------------
def _stamp(ts: Any, t_ns: int) -> Any:
    return ts.types["builtin_interfaces/msg/Time"](t_ns // 1_000_000_000, t_ns % 1_000_000_000)


def flight_to_bag(
    record: FlightRecord,
    out: str | Path,
    *,
    storage: StorageFormat = StorageFormat.MCAP,
    log_offset_ns: int = 0,
) -> int:
    """Write ``record`` as standard messages into a new bag; returns the message count.

    Parameters
    ----------
    record : FlightRecord
    out : str or Path
        New bag folder.
    storage : StorageFormat
    log_offset_ns : int
        Added to the header stamps to form the bag log times [ns] (0: log time = t).
    """
    ts = default_typestore()
    T = ts.types
    w = record.leash_force()
    wind = record.wind_velocity()
    rate = record.payout_rate()
    n = record.n_tethers
    tether_names = [f"tether_{i + 1}" for i in range(n)] + ["leash"]
    winch_names = [f"winch_{i + 1}" for i in range(n)]
    empty = np.zeros(0)

    def header(t_ns: int, frame: str) -> Any:
        return T["std_msgs/msg/Header"](_stamp(ts, t_ns), frame)

    def point(t_ns: int, p: np.ndarray) -> Any:
        return T["geometry_msgs/msg/PointStamped"](
            header(t_ns, WORLD_FRAME), T["geometry_msgs/msg/Point"](*map(float, p))
        )

    def vector(t_ns: int, v: np.ndarray) -> Any:
        return T["geometry_msgs/msg/Vector3Stamped"](
            header(t_ns, WORLD_FRAME), T["geometry_msgs/msg/Vector3"](*map(float, v))
        )

    def joints(
        t_ns: int, names: list[str], pos: np.ndarray, vel: np.ndarray, eff: np.ndarray
    ) -> Any:
        return T["sensor_msgs/msg/JointState"](header(t_ns, ""), names, pos, vel, eff)

    count = 0
    with BagWriter(out, storage=storage) as bag:
        for key, value in record.metadata.items():
            bag.set_custom_data(f"flight.{key}", str(value))
        for k in range(record.n_samples):
            t_ns = round(float(record.t[k]) * 1e9)
            msgs = {
                GPS_PLATFORM: point(t_ns, record.platform_position[k]),
                GPS_AEROSTAT: point(t_ns, record.aerostat_position[k]),
                LOAD_CELLS: joints(
                    t_ns,
                    tether_names,
                    empty,
                    empty,
                    np.append(record.tether_tension[k], record.leash_tension[k]),
                ),
                WIND_PLATFORM: vector(t_ns, wind[k]),
                WINCH_STATE: joints(
                    t_ns, winch_names, record.payout[k].astype(float), rate[k].astype(float), empty
                ),
                LEASH_FORCE: vector(t_ns, w[k]),
            }
            for topic, msg in msgs.items():
                msgtype = TOPIC_BY_NAME[topic].msg_type
                bag.write(topic, msgtype, t_ns + log_offset_ns, serialize(msg, msgtype, ts))
                count += 1
    return count


def import_flight_csv(
    csv_path: str | Path, out: str | Path, *, storage: StorageFormat = StorageFormat.MCAP
) -> int:
    """``lar import-flight``: validate a flight CSV and write it into a new bag."""
    return flight_to_bag(read_flight_csv(csv_path), out, storage=storage)


def _series(path: Path, topic: str) -> tuple[np.ndarray, list[Any]]:
    ts = default_typestore()
    msgtype = TOPIC_BY_NAME[topic].msg_type
    stamps: list[int] = []
    msgs: list[Any] = []
    if topic not in bag_topics(path):
        return np.array(stamps, dtype=np.int64), msgs
    for m in read_messages(path, topics=[topic]):
        msg = ts.deserialize_cdr(m.data, m.msgtype)
        stamps.append(msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)
        msgs.append(msg)
        if m.msgtype != msgtype:
            raise FlightDataError(f"bag {path}: {topic} has type {m.msgtype}, expected {msgtype}")
    return np.array(stamps, dtype=np.int64), msgs


def _hold(grid: np.ndarray, stamps: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Zero-order hold: for each grid time, the latest value stamped at or before it."""
    idx = np.searchsorted(stamps, grid, side="right") - 1
    out = np.full((grid.size, *values.shape[1:]), np.nan)
    ok = idx >= 0
    out[ok] = values[idx[ok]]
    return out


def _winch_samples(msgs: list[Any], stamps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Expand batched winch states (``lar_msgs`` layout) into per-sample stamps and payouts."""
    period_ns = round(1e9 / (TOPIC_BY_NAME[WINCH_STATE].rate_hz or 500.0))
    t_out, u_out = [], []
    for t0, msg in zip(stamps, msgs, strict=True):
        n = len(dict.fromkeys(msg.name))
        pos = np.asarray(msg.position, dtype=float)
        if n == 0 or pos.size % n:
            raise FlightDataError(f"winch state at {t0} ns: {pos.size} payouts for {n} winches")
        k = pos.size // n
        t_out.extend(int(t0) + j * period_ns for j in range(k))
        u_out.extend(pos.reshape(k, n))
    return np.array(t_out, dtype=np.int64), np.array(u_out)


def bag_to_flight(path: str | Path) -> FlightRecord:
    """Rebuild a :class:`FlightRecord` from a bag (inverse of :func:`flight_to_bag`).

    Rows are the stamps of ``/lar/gps/platform``; every other topic is sampled by
    zero-order hold (latest message stamped at or before the row). Leading rows before
    the first message of every topic are dropped. Batched ``/lar/winch/state`` messages
    are expanded at the topic's nominal rate.
    """
    path = Path(path)
    grid, gps_p = _series(path, GPS_PLATFORM)
    if grid.size == 0:
        raise FlightDataError(f"bag {path}: no {GPS_PLATFORM} messages to export")
    t_a, gps_a = _series(path, GPS_AEROSTAT)
    t_l, cells = _series(path, LOAD_CELLS)
    t_w, winds = _series(path, WIND_PLATFORM)
    t_u, winch = _series(path, WINCH_STATE)
    t_u, payouts = _winch_samples(winch, t_u)
    order = np.argsort(t_u, kind="stable")
    efforts = [np.asarray(m.effort, dtype=float) for m in cells]
    if not efforts or len({e.size for e in efforts}) != 1:
        raise FlightDataError(f"bag {path}: {LOAD_CELLS} messages missing or of varying length")
    n = efforts[0].size - 1
    if payouts.ndim != 2 or payouts.shape[1] != n:
        raise FlightDataError(
            f"bag {path}: {n} load-cell tethers but winch payouts {payouts.shape}"
        )
    xyz = lambda msgs, f: np.array([[getattr(f(m), a) for a in _POS_COLS] for m in msgs])  # noqa: E731
    p = xyz(gps_p, lambda m: m.point)
    a = _hold(grid, t_a, xyz(gps_a, lambda m: m.point))
    cell = _hold(grid, t_l, np.array(efforts))
    wind = _hold(grid, t_w, xyz(winds, lambda m: m.vector))
    u = _hold(grid, t_u[order], payouts[order])
    ok = ~np.isnan(np.column_stack([a, cell, wind, u])).any(axis=1)
    if not ok.any():
        raise FlightDataError(
            f"bag {path}: no {GPS_PLATFORM} stamp after the first sample of every topic"
        )
    return FlightRecord(
        t=grid[ok] * 1e-9,
        platform_position=p[ok],
        aerostat_position=a[ok],
        tether_tension=cell[ok, :n],
        leash_tension=cell[ok, n],
        wind_speed=np.hypot(wind[ok, 0], wind[ok, 1]),
        wind_direction=np.mod(np.arctan2(wind[ok, 1], wind[ok, 0]), 2.0 * np.pi),
        payout=u[ok],
        wind_up=wind[ok, 2],
        metadata={**_flight_metadata(path), "exported_from": path.name},
    )


def _flight_metadata(path: Path) -> dict[str, str]:
    """The ``flight.*`` entries of the bag's ``custom_data`` (set by :func:`flight_to_bag`)."""
    import yaml

    try:
        meta = yaml.safe_load((path / "metadata.yaml").read_text())
        custom = meta["rosbag2_bagfile_information"].get("custom_data") or {}
    except (OSError, yaml.YAMLError, KeyError, TypeError, AttributeError):
        return {}
    return {k[len("flight.") :]: str(v) for k, v in custom.items() if k.startswith("flight.")}


def export_bag_csv(path: str | Path, out_csv: str | Path) -> int:
    """``lar export``: write a bag's flight topics as a flight CSV; returns the row count."""
    record = bag_to_flight(path)
    write_flight_csv(record, out_csv)
    return record.n_samples


def flight_from_histories(
    histories: Mapping[str, np.ndarray],
    *,
    use_truth: bool = False,
    metadata: Mapping[str, str] | None = None,
) -> FlightRecord:
    """A flight record as the field rig would have logged a simulated run.

    Rows are the 10 Hz controller instants ``control_t`` of a run (``RunResult.histories``
    of :func:`lar_sim_node.loop.run_in_process` or ``lar run``): GPS fixes
    ``gps_platform`` / ``gps_aerostat`` (or the true positions with ``use_truth``), the
    load cells ``tether_tension_top`` and ``leash_tension``, the anemometer
    ``wind_platform`` and the encoder payouts ``measured_payout``, the 1 kHz plant rows
    sampled by zero-order hold at each instant.

    Parameters
    ----------
    histories : mapping of str to numpy.ndarray
        Run histories (keys as documented on ``RunResult``).
    use_truth : bool
        Positions from the plant's truth instead of the noisy GPS fixes.
    metadata : mapping of str to str, optional
        ``# key: value`` lines for the CSV (say ``synthetic: true`` and the seed).

    Notes
    -----
    For the synthetic reference flights of issue 7 (the thesis' records are not available);
    replaying them uses w(t) of eq. 4.2 built from these same columns.
    """
    h = histories
    t_plant = np.asarray(h["t"], dtype=float)
    t = np.asarray(h["control_t"], dtype=float)
    if t.size == 0:
        raise FlightDataError("run histories: no controller rows (control_t is empty)")
    idx = np.clip(np.searchsorted(t_plant, t + 1e-12, side="right") - 1, 0, t_plant.size - 1)
    if use_truth:
        p, a = h["platform_position"][idx], h["aerostat_position"][idx]
    else:
        p, a = h["gps_platform"], h["gps_aerostat"]
    wind = np.asarray(h["wind_platform"], dtype=float)[idx]
    return FlightRecord(
        t=t.copy(),
        platform_position=np.array(p, dtype=float),
        aerostat_position=np.array(a, dtype=float),
        tether_tension=np.array(h["tether_tension_top"], dtype=float)[idx],
        leash_tension=np.array(h["leash_tension"], dtype=float)[idx],
        wind_speed=np.hypot(wind[:, 0], wind[:, 1]),
        wind_direction=np.mod(np.arctan2(wind[:, 1], wind[:, 0]), 2.0 * np.pi),
        payout=np.array(h["measured_payout"], dtype=float),
        wind_up=wind[:, 2].copy(),
        metadata=dict(metadata or {}),
    )
