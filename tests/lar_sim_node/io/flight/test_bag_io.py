"""Flight records as bags: import/export round trip (read back by the mcap library), the CLI,
a bag without flight topics."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from flight_samples import synthetic_record
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from lar_msgs.topics import GPS_PLATFORM, LEASH_FORCE, LOAD_CELLS, WINCH_STATE, WIND_PLATFORM
from lar_sim_node.io.bag import bag_info
from lar_sim_node.io.flight import (
    FlightDataError,
    bag_to_flight,
    export_bag_csv,
    import_flight_csv,
    read_flight_csv,
    write_flight_csv,
)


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
    assert out.returncode == 2  # a malformed input record is a user error
    assert "no tether load-cell columns" in out.stderr and "Traceback" not in out.stderr
    assert not (tmp_path / "b2").exists()



def test_export_of_bag_without_flight_topics(tmp_path: Path) -> None:
    from lar_sim_node.io.bag import BagWriter

    with BagWriter(tmp_path / "bag") as w:
        w.add_topic("/lar/other", "std_msgs/msg/String")
    with pytest.raises(FlightDataError, match=r"no /lar/gps/platform messages to export"):
        bag_to_flight(tmp_path / "bag")
