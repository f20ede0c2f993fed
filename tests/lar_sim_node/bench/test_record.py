"""``lar bench record`` without DDS: the in-process writer figure."""

from __future__ import annotations

from lar_sim_node.bench.record import bench_write
from lar_sim_node.io.bag import StorageFormat


def test_bench_write_reports_a_rate() -> None:
    rate = bench_write(2000)
    assert rate > 1000.0  # msgs/s; the figure itself is measured by `lar bench record`


def test_bench_write_sqlite3_reports_a_rate() -> None:
    assert bench_write(500, StorageFormat.SQLITE3) > 100.0
