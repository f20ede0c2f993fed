"""``lar simulate --record`` writes a bag and ``summary.png``; ``lar plot`` draws any bag;
``lar bag info`` takes a bare ``.mcap`` and shows the provenance."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lar_sim_node.cli import main
from lar_sim_node.io.provenance import bag_provenance

PNG = b"\x89PNG\r\n\x1a\n"


def test_simulate_record_summary_png_plot_and_bag_info(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag, run = tmp_path / "bag", tmp_path / "run"
    assert main(["simulate", "calm", "--controller", "pid", "--duration", "0.5", "--seed", "5",
                 "--set", "wind.speed_mps=4", "--record", str(bag), "--run-dir", str(run),
                 "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    png = Path(rep["summary_png"])
    assert png == run / "summary.png" and png.read_bytes()[:8] == PNG
    assert png.stat().st_size > 20_000  # four panels of lines, not an empty canvas
    assert rep["bag"] == str(bag) and (run / "params.yaml").is_file()
    prov = bag_provenance(bag)
    assert prov is not None and prov.producer == "lar simulate" and prov.seed == 5
    assert prov.overrides == ("wind.speed_mps=4",) and prov.controller == "pid"
    assert "lar_plant" in prov.params_yaml and prov.scenario_yaml
    # lar plot on the bag folder and on its bare .mcap file
    assert main(["plot", str(bag), "--out", str(tmp_path / "p.png")]) == 0
    assert capsys.readouterr().out.strip() == f"summary: {tmp_path / 'p.png'}"
    assert (tmp_path / "p.png").read_bytes()[:8] == PNG
    assert main(["plot", str(bag / "bag.mcap")]) == 0
    assert (bag / "bag_summary.png").is_file()
    capsys.readouterr()
    assert main(["bag", "info", str(bag / "bag.mcap")]) == 0
    out = capsys.readouterr().out
    assert "chunks:    zstd" in out and "provenance:" in out
    assert "producer:      lar simulate" in out and "seed:          5" in out
    assert main(["bag", "info", str(bag / "bag.mcap"), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["metadata"]["lar_provenance"]["controller"] == "pid"


def test_plot_of_something_else_is_a_user_error(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "empty").mkdir()
    assert main(["plot", str(tmp_path / "empty")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("lar plot: configuration error:") and "neither a bag" in err
    assert len(err.splitlines()) == 1
