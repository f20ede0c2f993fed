"""``lar simulate --record``: the in-process bag has the graph's topics and log-time rule,
the run's numbers bit for bit, and recording does not change the run."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from lar_msgs import convert as cv
from lar_msgs import topics as tp
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.io.bag import bag_info, default_typestore, read_messages
from lar_sim_node.io.provenance import PROVENANCE, bag_provenance, provenance_of
from lar_sim_node.io.recorder import has_header, header_stamp_ns
from lar_sim_node.io.sim_bag import SimBagRecorder
from lar_sim_node.sim.loop import run_in_process


def test_in_process_bag_is_stamped_by_headers_and_holds_the_run(tmp_path: Path) -> None:
    sc = load_scenario("calm", [])
    prov = provenance_of(sc, producer="test", overrides=(), seed=3, controller="pid",
                         duration_s=1.0, clock="in-process")
    with SimBagRecorder(tmp_path / "bag", metadata={PROVENANCE: prov.to_metadata()}) as rec:
        res = run_in_process(sc, duration=1.0, seed=3, controller="pid", observer=rec)
    plain = run_in_process(sc, duration=1.0, seed=3, controller="pid")
    for key, value in plain.histories.items():  # the observer changes nothing
        np.testing.assert_array_equal(res.histories[key], value, err_msg=key)
    msgs = list(read_messages(tmp_path / "bag"))
    by_topic: dict[str, list[tuple[int, bytes]]] = defaultdict(list)
    for m in msgs:
        by_topic[m.topic].append((m.t_ns, m.data))
        if has_header(m.msgtype):  # log time = header stamp, every message
            assert m.t_ns == header_stamp_ns(m.data), m.topic
        assert m.t_ns % 1_000_000 == 0, m.topic  # the plant's 1 ms grid
    truth = [t for t, _ in by_topic[tp.TRUTH_PLATFORM]]
    assert truth == [k * 10_000_000 for k in range(1, 101)]  # no two share a timestamp
    assert [t for t, _ in by_topic[tp.WINCH_STATE]] == [k * 100_000_000 + 2_000_000
                                                        for k in range(11)]
    assert [t for t, _ in by_topic[tp.COMMANDS]] == [k * 100_000_000 for k in range(1, 11)]
    assert [t for t, _ in by_topic[tp.CLOCK]] == [k * 100_000_000 for k in range(11)]
    ts = default_typestore()
    pos = np.array([cv.pose_from_msg(ts.deserialize_cdr(d, "geometry_msgs/msg/PoseStamped"))[1]
                    for _, d in by_topic[tp.TRUTH_PLATFORM]])
    np.testing.assert_array_equal(pos, res.histories["platform_position"][9::10])
    cmds = np.array([cv.commands_from_msg(ts.deserialize_cdr(d, "std_msgs/msg/Float64MultiArray"))
                     for _, d in by_topic[tp.COMMANDS]])
    np.testing.assert_array_equal(cmds[:-1], res.histories["commands"])  # + the tick at T
    got = bag_provenance(tmp_path / "bag")
    assert got == prov and got.seed == 3 and got.scenario_yaml.startswith(
        Path(sc.source_path or "").read_text()[:20])
    assert bag_info(tmp_path / "bag").compression == "zstd"


def test_extra_topics_hook_records_what_a_builder_returns(tmp_path: Path) -> None:
    sc = load_scenario("calm", [])

    def marker(out: object, i: int) -> list[tuple[object, ...]]:
        t_ns = round(float(out.t[i]) * 1e9)  # type: ignore[attr-defined]
        return [("/lar/test/marker", "std_msgs/msg/String", cv.string_to_msg(f"row {i}")),
                ("/lar/test/timed", "std_msgs/msg/String", cv.string_to_msg("t"), t_ns)]

    with SimBagRecorder(tmp_path / "bag", extra=[marker]) as rec:
        run_in_process(sc, duration=0.2, seed=0, controller="pid", observer=rec)
    extra = [m for m in read_messages(tmp_path / "bag") if m.topic == "/lar/test/marker"]
    assert len(extra) == 20  # one per truth row
    assert [m.t_ns for m in extra][:2] == [0, 0] and extra[-1].t_ns == 100_000_000
    timed = [m.t_ns for m in read_messages(tmp_path / "bag") if m.topic == "/lar/test/timed"]
    assert timed == [k * 10_000_000 for k in range(1, 21)]
