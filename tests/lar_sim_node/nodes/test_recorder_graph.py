"""``lar run … --record``: the recorder in a real lockstep graph loses nothing."""

from __future__ import annotations

from pathlib import Path

import pytest

from lar_sim_node.io.bag import bag_info
from lar_sim_node.io.recorder import bag_gaps

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_lockstep_run_records_every_sample(tmp_path: Path) -> None:
    from lar_sim_node.launch import LaunchOptions, run_graph

    out = run_graph(
        LaunchOptions(
            scenario="calm",
            controller="pid",
            duration=1.0,
            run_dir=tmp_path / "run",
            record=tmp_path / "bag",
        )
    )
    assert out.message is None, out.message
    info = bag_info(tmp_path / "bag")
    counts = {t.topic: t.count for t in info.topics}
    gaps = bag_gaps(tmp_path / "bag")
    assert gaps and set(gaps.values()) == {0}, gaps
    assert counts["/lar/truth/platform"] == 100  # 100 Hz truth over 1 s of sim time
    assert counts["/lar/gps/platform"] == 10 and counts["/lar/load_cells"] == 10
    # log time = sim time (header stamps): the truth ends at T; the last drive batch, for
    # the period after T, starts at T + 2 ms, its single-instant joint states run to
    # T + 0.1 s (every 5th of its 50 samples)
    last = {t.topic: t.last_ns for t in info.topics}
    assert info.start_ns == 0 and last["/lar/truth/platform"] == 1_000_000_000
    assert last["/lar/winch/state"] == 1_002_000_000
    assert info.end_ns == last["/lar/winch/joint_states"] == 1_100_000_000
