"""The scenario search path: user directories (``--config-dir``, ``$LAR_CONFIG_PATH``) before
the ``config/`` and ``data/`` shipped inside the package (found with importlib.resources)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import lar_sim_node
from lar_sim_node.config.loader import (
    available_scenarios,
    load_scenario,
    resolve_scenario_path,
)
from lar_sim_node.config.parts import PART_FILES
from lar_sim_node.config.search import (
    ENV_VAR,
    scenario_files,
    search_dirs,
    shipped_config_dir,
    shipped_data_dir,
    where_looked,
)
from lar_sim_node.errors import LarConfigError
from lar_sim_node.studies.thesis import values_path

SHIPPED = ("calm", "chapter6_may27", "flight_2004_03_11", "flight_2004_03_23",
           "flight_2004_04_21", "flight_2004_06_15", "flight_2005_05_06", "flight_2005_05_27",
           "symmetric")


def _scenario(path: Path, description: str) -> Path:
    """A valid scenario file: the shipped calm one with its own description."""
    text = (shipped_config_dir() / "scenarios" / "calm.yaml").read_text(encoding="utf-8")
    lines = [ln for ln in text.splitlines() if not ln.startswith("description:")]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join([f"description: {description}", *lines]) + "\n", encoding="utf-8")
    return path


@pytest.fixture(autouse=True)
def _no_user_path(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(ENV_VAR, raising=False)


def test_shipped_resources_are_inside_the_package() -> None:
    package = Path(lar_sim_node.__file__).resolve().parent
    config, data = shipped_config_dir(), shipped_data_dir()
    assert config.is_relative_to(package) and data.is_relative_to(package)
    assert tuple(sorted(scenario_files(config))) == SHIPPED
    assert all((config / f).is_file() for f in PART_FILES)
    assert values_path() == config / "thesis" / "values.yaml" and values_path().is_file()
    assert len(list((data / "flights").glob("*_synthetic.csv"))) == 6
    assert (data / "chapter6_may27_synthetic.csv").is_file()
    # the relative series_file of the chapter 6 scenario reaches the shipped record
    sc = load_scenario("chapter6_may27")
    assert sc.leash_force.series_file == str(data / "chapter6_may27_synthetic.csv")


def test_order_is_config_dir_then_environment_then_shipped(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    cli_dir, env_a, env_b = tmp_path / "cli", tmp_path / "env_a", tmp_path / "env_b"
    _scenario(cli_dir / "symmetric.yaml", "mine, shadows the shipped one")
    _scenario(env_a / "scenarios" / "symmetric.yaml", "env, shadowed by --config-dir")
    _scenario(env_a / "scenarios" / "windy.yaml", "env only")
    env_b.mkdir()
    monkeypatch.setenv(ENV_VAR, os.pathsep.join([str(env_a), "", str(env_b)]))
    dirs = search_dirs([cli_dir])
    assert [(d.path, d.origin) for d in dirs] == [
        (cli_dir, "--config-dir"), (env_a, ENV_VAR), (env_b, ENV_VAR),
        (shipped_config_dir(), "shipped")]
    assert resolve_scenario_path("symmetric", [cli_dir]) == cli_dir / "symmetric.yaml"
    assert resolve_scenario_path("symmetric") == env_a / "scenarios" / "symmetric.yaml"
    assert resolve_scenario_path("windy", [cli_dir]) == env_a / "scenarios" / "windy.yaml"
    assert resolve_scenario_path("calm", [cli_dir]) == shipped_config_dir() / "scenarios" \
        / "calm.yaml"
    assert load_scenario("symmetric", config_dirs=[cli_dir]).description.startswith("mine")
    assert available_scenarios(config_dirs=[cli_dir]) == sorted({*SHIPPED, "windy"})
    looked = where_looked(dirs)
    assert f"{cli_dir} (--config-dir, 1 scenario)" in looked
    assert f"{env_a / 'scenarios'} ({ENV_VAR}, 2 scenarios)" in looked
    assert f"{env_b} ({ENV_VAR}, 0 scenarios)" in looked
    assert f"(shipped, {len(SHIPPED)} scenarios)" in looked


def test_a_flat_user_dir_lists_yaml_files_but_not_parts(tmp_path: Path) -> None:
    _scenario(tmp_path / "a.yaml", "a")
    _scenario(tmp_path / "b.yml", "b")
    (tmp_path / "tethers.yaml").write_text("materials: {}\n", encoding="utf-8")
    (tmp_path / "notes.txt").write_text("not a scenario\n", encoding="utf-8")
    assert sorted(scenario_files(tmp_path)) == ["a", "b"]


def test_a_failed_lookup_says_where_it_looked(tmp_path: Path) -> None:
    _scenario(tmp_path / "mine.yaml", "mine")
    with pytest.raises(LarConfigError) as info:
        resolve_scenario_path("mien", [tmp_path])
    msg = str(info.value)
    assert "did you mean 'mine'?" in msg and "available: calm, chapter6_may27" in msg
    assert f"searched {tmp_path} (--config-dir, 1 scenario), {shipped_config_dir()}" in msg
    assert "\n" not in msg


@pytest.mark.parametrize("origin", ["--config-dir", ENV_VAR])
def test_a_missing_user_dir_is_an_error_naming_its_origin(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, origin: str) -> None:
    missing, a_file = tmp_path / "nope", tmp_path / "f.yaml"
    a_file.write_text("{}\n", encoding="utf-8")
    for bad, what in ((missing, "no such directory"), (a_file, "not a directory")):
        cli = [bad] if origin == "--config-dir" else []
        if origin == ENV_VAR:
            monkeypatch.setenv(ENV_VAR, str(bad))
        with pytest.raises(LarConfigError, match=f"{origin}.*{bad}.*: {what}$"):
            resolve_scenario_path("calm", cli)
