"""The summary picture of a run: panels and lines from histories, from a bag of today's
format and from a bag written before bags carried provenance and header stamps."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lar_sim_node.config.loader import load_scenario
from lar_sim_node.io.bag import BagWriter, read_messages
from lar_sim_node.io.sim_bag import SimBagRecorder
from lar_sim_node.sim.loop import run_in_process
from lar_sim_node.studies.run_figure import (
    PANEL_TITLES,
    RunSeries,
    series_from_bag,
    series_from_histories,
    summary_figure,
)


def _titles_and_lines(fig: object) -> list[tuple[str, int]]:
    return [(a.get_title(), len(a.get_lines())) for a in fig.axes]  # type: ignore[attr-defined]


def test_figure_of_histories_and_of_the_bag_agree(tmp_path: Path) -> None:
    sc = load_scenario("calm", [])
    with SimBagRecorder(tmp_path / "bag") as rec:
        res = run_in_process(sc, duration=0.5, seed=1, controller="pid", observer=rec)
    target = sc.geometry.platform_target()
    a = series_from_histories(res.histories, target, "hist")
    b = series_from_bag(tmp_path / "bag")
    np.testing.assert_array_equal(a.platform, b.platform)  # the 100 Hz truth rows
    np.testing.assert_allclose(a.t, b.t, rtol=0, atol=1e-12)
    assert b.setpoint is None  # this bag has no provenance: about the mean
    fig = summary_figure(a)
    assert _titles_and_lines(fig) == [(PANEL_TITLES[0], 3), (PANEL_TITLES[1], 3),
                                      (PANEL_TITLES[2], 3), (PANEL_TITLES[3], 0)]
    line = fig.axes[0].get_lines()[2]  # z about the set point, in m
    np.testing.assert_allclose(line.get_ydata(), a.platform[:, 2] - target[2])
    assert b.payout.shape == (5 * 50 + 50, 3)  # 500 Hz drive samples incl. the batch at T


def test_bag_written_before_provenance_and_header_stamps(tmp_path: Path) -> None:
    """Re-log a bag the old way: every message at the latest /clock, no metadata, no
    compression; lar plot reads the sample times from the headers all the same."""
    sc = load_scenario("calm", [])
    with SimBagRecorder(tmp_path / "new") as rec:
        run_in_process(sc, duration=0.3, seed=2, controller="pid", observer=rec)
    msgs = sorted(read_messages(tmp_path / "new"), key=lambda m: m.t_ns)
    clock = 0
    with BagWriter(tmp_path / "old", compression="") as w:
        for m in msgs:
            if m.topic == "/clock":
                clock = m.t_ns
            w.write(m.topic, m.msgtype, clock, m.data)
    old = series_from_bag(tmp_path / "old")
    new = series_from_bag(tmp_path / "new")
    np.testing.assert_array_equal(old.t, new.t)
    np.testing.assert_array_equal(old.platform, new.platform)
    fig = summary_figure(old)
    assert fig.axes[0].get_title() == "platform position about its mean"
    assert [len(a.get_lines()) for a in fig.axes] == [3, 3, 3, 0]


def test_attitude_panel_draws_roll_pitch_yaw() -> None:
    t = np.linspace(0.0, 1.0, 11)
    e = np.stack([0.01 * t, 0.02 * t, 0.03 * t], axis=1)
    s = RunSeries("t", t, np.zeros((11, 3)), np.zeros(3), t, np.ones((11, 2)), t,
                  np.zeros((11, 2)), t, e)
    fig = summary_figure(s)
    ax = fig.axes[3]
    assert ax.get_title() == PANEL_TITLES[3] and len(ax.get_lines()) == 3
    np.testing.assert_allclose(ax.get_lines()[2].get_ydata(), np.degrees(0.03 * t))
