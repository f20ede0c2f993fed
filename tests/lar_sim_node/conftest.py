"""Shared fixtures of the plant-core tests: shipped scenarios loaded with overrides."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from lar_sim_node.config.loader import load_scenario
from lar_sim_node.config.search import shipped_config_dir
from lar_sim_node.model.scenario import Scenario

SCENARIOS = shipped_config_dir() / "scenarios"


@pytest.fixture(scope="session")
def scenario() -> Callable[..., Scenario]:
    """``scenario("calm", "wind.speed_mps=3")`` → a loaded Scenario."""

    def load(name: str, *overrides: str) -> Scenario:
        return load_scenario(SCENARIOS / f"{name}.yaml", list(overrides))

    return load
