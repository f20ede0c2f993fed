"""The graph's environment sets the shipped Fast DDS profiles, and never over the user's."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from lar_sim_node.ros.env import PROFILES_ENV, fastdds_profiles_file, graph_env

NS = {"f": "http://www.eprosima.com"}


@pytest.fixture(autouse=True)
def _clean_cwd(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # no DEFAULT_FASTDDS_PROFILES.xml here


def test_the_shipped_profile_shortens_only_the_writers_heartbeat() -> None:
    env = graph_env(7, base={})
    assert env[PROFILES_ENV] == str(fastdds_profiles_file())
    root = ET.parse(env[PROFILES_ENV]).getroot()
    writers = root.findall("f:profiles/f:data_writer", NS)
    assert [w.get("is_default_profile") for w in writers] == ["true"]
    (times,) = list(writers[0])
    assert times.tag.endswith("times") and len(times) == 1
    hb = times.find("f:heartbeat_period", NS)
    assert hb is not None
    period = int(hb.findtext("f:sec", namespaces=NS) or "0") + \
        int(hb.findtext("f:nanosec", namespaces=NS) or "0") * 1e-9
    assert period == pytest.approx(0.02)  # well inside one 0.1 s control period
    assert len(root.findall("f:profiles/*", NS)) == 1  # no participant or transport


@pytest.mark.parametrize("user", [{PROFILES_ENV: "/my/profiles.xml"},
                                  {"FASTRTPS_DEFAULT_PROFILES_FILE": "/my/old.xml"},
                                  {"RMW_IMPLEMENTATION": "rmw_cyclonedds_cpp"}])
def test_the_users_profiles_or_rmw_are_kept(user: dict[str, str]) -> None:
    env = graph_env(7, base=user)
    assert {k: env[k] for k in user} == user
    if PROFILES_ENV not in user:
        assert PROFILES_ENV not in env


def test_a_profiles_file_in_the_working_directory_is_kept(tmp_path: Path) -> None:
    (tmp_path / "DEFAULT_FASTDDS_PROFILES.xml").write_text("<dds/>")
    assert PROFILES_ENV not in graph_env(7, base={})
    # unless Fast DDS is told to skip it
    assert PROFILES_ENV in graph_env(7, base={"SKIP_DEFAULT_XML_FILE": "1"})


def test_network_graphs_get_the_profile_too() -> None:
    env = graph_env(7, network=True, base={})
    assert env[PROFILES_ENV] == str(fastdds_profiles_file())
    assert "ROS_AUTOMATIC_DISCOVERY_RANGE" not in env
