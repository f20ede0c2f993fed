"""Tests of ``lar config``: the CLI face of the configuration layer (exit status 2 on errors)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from lar_sim_node import version
from lar_sim_node.cli import main
from lar_sim_node.config.search import shipped_config_dir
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
    header, *listing = capsys.readouterr().out.splitlines()
    shipped = shipped_config_dir() / "scenarios"
    n = len(list(shipped.glob("*.yaml")))
    assert header == f"{shipped} (shipped): {n} scenarios"
    names = [line.split()[0] for line in listing]
    assert names[0] == "calm" and "flight_2004_03_11" in names and names == sorted(names)
    assert len(listing) == n == 9


def test_lar_config_list_says_where_each_scenario_came_from(
        capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
        tmp_path: Path) -> None:
    calm = (shipped_config_dir() / "scenarios" / "calm.yaml").read_text(encoding="utf-8")
    mine, env = tmp_path / "mine", tmp_path / "env"
    (mine / "scenarios").mkdir(parents=True)
    env.mkdir()
    (mine / "scenarios" / "symmetric.yaml").write_text(calm.replace("description:",
                                                       "description: MINE"), encoding="utf-8")
    (env / "gusty.yaml").write_text(calm.replace("description:", "description: GUSTY"),
                                    encoding="utf-8")
    (env / "broken.yaml").write_text("wind: [\n", encoding="utf-8")
    monkeypatch.setenv("LAR_CONFIG_PATH", str(env))
    assert main(["config", "--list", "--config-dir", str(mine)]) == 0
    out = capsys.readouterr().out
    assert f"{mine / 'scenarios'} (--config-dir): 1 scenario\n  symmetric            MINE" in out
    assert f"{env} (LAR_CONFIG_PATH): 2 scenarios\n  broken               (cannot be read" in out
    assert "  gusty                GUSTY" in out
    assert (f"{shipped_config_dir() / 'scenarios'} (shipped): 8 scenarios, 1 shadowed by an "
            "earlier directory") in out
    # the scenario commands take the same path: the user's symmetric wins
    assert main(["config", "symmetric", "--config-dir", str(mine), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["source_path"] == str(mine / "scenarios" / "symmetric.yaml")
    assert data["description"].startswith("MINE") and data["lar_sim_version"] == version()
    assert main(["config", "--list", "--json"]) == 0
    listing = json.loads(capsys.readouterr().out)
    assert [d["origin"] for d in listing["search_path"]] == ["LAR_CONFIG_PATH", "shipped"]
    assert listing["lar_sim_version"] == version()
    # a failed lookup names every directory searched, with its count
    assert main(["config", "nosuch", "--config-dir", str(mine)]) == 2
    err = capsys.readouterr().err
    assert (f"searched {mine / 'scenarios'} (--config-dir, 1 scenario), {env} "
            f"(LAR_CONFIG_PATH, 2 scenarios), {shipped_config_dir() / 'scenarios'} (shipped, "
            "9 scenarios)") in err and err.count("\n") == 1


@pytest.mark.parametrize(("argv", "match"), [
    (["config", "symmetric", "--set", "wind.sped_mps=3"],
     "wind.sped_mps: unknown key (did you mean 'speed_mps'?)"),
    (["config", "symmetric", "--set", "geometry.n_tethers=three"],
     "geometry.n_tethers: expected an integer, got 'three'"),
    (["config", "symmetric", "--set", "wind.speed_mps"], "expected KEY.PATH=VALUE"),
    (["config", "no_such_scenario"], "no_such_scenario: no such scenario file or name"),
    (["config"], "give a SCENARIO"),
    (["config", "--list", "--config-dir", "/no/such/dir"],
     "--config-dir /no/such/dir: no such directory"),
    (["config", "calm", "--config-dir", "/no/such/dir"],
     "--config-dir /no/such/dir: no such directory"),
])
def test_lar_config_errors_are_one_line_and_exit_2(
        capsys: pytest.CaptureFixture[str], argv: list[str], match: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("lar config: configuration error: ")
    assert match in err
    assert err.count("\n") == 1
