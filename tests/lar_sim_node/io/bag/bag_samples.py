"""Sample messages shared by the bag tests (and the subprocesses they start)."""

from __future__ import annotations

from pathlib import Path

from lar_sim_node.io.bag import BagWriter, StorageFormat, default_typestore

POINT = "geometry_msgs/msg/PointStamped"
STRING = "std_msgs/msg/String"


def point_cdr(i: int) -> bytes:
    ts = default_typestore()
    T = ts.types
    msg = T[POINT](
        T["std_msgs/msg/Header"](T["builtin_interfaces/msg/Time"](i, 500), "world"),
        T["geometry_msgs/msg/Point"](float(i), 2.0, -3.5),
    )
    return bytes(ts.serialize_cdr(msg, POINT))


def string_cdr(text: str) -> bytes:
    ts = default_typestore()
    return bytes(ts.serialize_cdr(ts.types[STRING](text), STRING))


def write_sample(path: Path, storage: StorageFormat, n: int = 300) -> list[tuple[str, int, bytes]]:
    """Write n point messages and n//3 strings interleaved; return what was written."""
    written: list[tuple[str, int, bytes]] = []
    with BagWriter(path, storage=storage) as w:
        for i in range(n):
            t = 1_000_000_000 + i * 1_000_000
            w.write("/lar/gps/platform", POINT, t, point_cdr(i))
            written.append(("/lar/gps/platform", t, point_cdr(i)))
            if i % 3 == 0:
                w.write("/diagnostics_test", STRING, t + 1, string_cdr(f"m{i}"))
                written.append(("/diagnostics_test", t + 1, string_cdr(f"m{i}")))
    return written
