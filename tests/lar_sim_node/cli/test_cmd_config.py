"""Tests of ``lar config``: the CLI face of the configuration layer (exit status 2 on errors)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from lar_sim_node.cli import main
from lar_sim_node.studies.thesis import thesis_value


def test_lar_config_json_shows_resolved_values_and_overrides(
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["config", "flight_2004_03_23", "--set", "wind.speed_mps=3.5", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["name"] == "flight_2004_03_23"
    assert data["wind"]["speed"] == 3.5
    assert data["geometry"]["zenith"] == pytest.approx(math.radians(29))
    assert data["aerostat"]["model"] == "streamlined"
    assert data["tether_EA_N"] == pytest.approx(38e9 * math.pi * 0.003**2)
    assert len(data["winch_positions_m"]) == 3
    # Table 4.1, flight 2 (March 23, 2004): platform height
    height = thesis_value("table_4_1", "flight_2.platform_height").value
    assert data["platform_target_m"][2] == pytest.approx(height, abs=0.05)


def test_lar_config_text_and_list(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["config", "calm"]) == 0
    out = capsys.readouterr().out
    assert "calm:" in out and "bob (prescribed)" in out and "EA 746.1 kN" in out
    assert main(["config", "--list"]) == 0
    listing = capsys.readouterr().out.splitlines()
    names = [line.split()[0] for line in listing]
    assert names[0] == "calm" and "flight_2004_03_11" in names and names == sorted(names)
    assert len(listing) == len(list((Path(__file__).resolve().parents[3] / "config"
                                     / "scenarios").glob("*.yaml")))


@pytest.mark.parametrize(("argv", "match"), [
    (["config", "symmetric", "--set", "wind.sped_mps=3"],
     "wind.sped_mps: unknown key (did you mean 'speed_mps'?)"),
    (["config", "symmetric", "--set", "geometry.n_tethers=three"],
     "geometry.n_tethers: expected an integer, got 'three'"),
    (["config", "symmetric", "--set", "wind.speed_mps"], "expected KEY.PATH=VALUE"),
    (["config", "no_such_scenario"], "no_such_scenario: no such scenario file or name"),
    (["config"], "give a SCENARIO"),
])
def test_lar_config_errors_are_one_line_and_exit_2(
        capsys: pytest.CaptureFixture[str], argv: list[str], match: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("lar config: configuration error: ")
    assert match in err
    assert err.count("\n") == 1
