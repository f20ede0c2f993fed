"""Flight records as bags and back: ``lar import-flight`` and ``lar export``.

Bag mapping (topic names from :mod:`lar_msgs.topics`): ``/lar/gps/platform`` and
``/lar/gps/aerostat`` (PointStamped), ``/lar/load_cells`` (JointState, ``tether_1..n,
leash``, effort [N]), ``/lar/wind/platform`` (Vector3Stamped velocity [m/s]),
``/lar/winch/state`` (JointState, ``winch_i``, position = payout [m], velocity = its
finite-difference rate [m/s]) and ``/lar/leash_force`` (Vector3Stamped, eq. 4.2).
Messages are serialized with the rosbags typestore (no rclpy); header stamps and bag
log times are ``time_s`` (plus an optional offset of the log time).
"""

from __future__ import annotations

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
from lar_sim_node.io.bag import (
    BagWriter,
    StorageFormat,
    bag_topics,
    default_typestore,
    read_messages,
    serialize,
)
from lar_sim_node.io.flight.csv_file import read_flight_csv, write_flight_csv
from lar_sim_node.io.flight.schema import POS_COLS, FlightDataError, FlightRecord

__all__ = ["FLIGHT_TOPICS", "bag_to_flight", "export_bag_csv", "flight_to_bag",
           "import_flight_csv"]

#: Topics a flight record maps to (the one place this module names them).
FLIGHT_TOPICS: tuple[str, ...] = (
    GPS_PLATFORM,
    GPS_AEROSTAT,
    LOAD_CELLS,
    WIND_PLATFORM,
    WINCH_STATE,
    LEASH_FORCE,
)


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
    xyz = lambda msgs, f: np.array([[getattr(f(m), a) for a in POS_COLS] for m in msgs])  # noqa: E731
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

