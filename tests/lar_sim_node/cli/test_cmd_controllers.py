"""Controller plugins (``lar.controllers`` entry points) of a package really installed for
the test: listed by ``lar controllers``, run by ``lar simulate`` and ``lar run``; a broken
one is one line naming it and spares the built-ins."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from controller_plugins import install_plugins, plugin_env

from lar_sim_node.ros.env import fresh_domain_id, graph_env

LAR = [sys.executable, "-m", "lar_sim_node.cli"]


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return install_plugins(tmp_path_factory.mktemp("plugins"))


def _lar(site: Path, *args: str, env: dict[str, str] | None = None,
         ) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*LAR, *args], env=plugin_env(site, env), capture_output=True,
                          text=True, timeout=600, check=False)


def test_plugin_is_listed_beside_the_builtins(site: Path) -> None:
    out = _lar(site, "controllers", "--json")
    assert out.returncode == 0, out.stderr
    rows = {r["name"]: r for r in json.loads(out.stdout)}
    assert {"none", "pid", "lqg", "ff_lqg", "ff_pid", "reel", "broken", "external"} <= set(rows)
    assert rows["reel"]["origin"] == "plugin lar-tiny-plugin 0.1"
    assert rows["reel"]["parameters"] == ["speed_mps"]
    assert rows["pid"]["origin"] == "built-in" and "kp" in rows["pid"]["parameters"]
    assert "controller plugin 'broken'" in rows["broken"]["error"]
    assert "lar-broken-plugin 0.1" in rows["broken"]["error"]
    # the names a --controller accepts include it
    bad = _lar(site, "simulate", "calm", "--controller", "reeel")
    assert bad.returncode == 2 and "available: " in bad.stderr and "reel" in bad.stderr


def test_plugin_cannot_take_a_builtin_name(tmp_path: Path) -> None:
    site = install_plugins(tmp_path, taken=True)
    out = _lar(site, "controllers", "--json")
    assert out.returncode == 0, out.stderr
    assert {r["name"]: r["origin"] for r in json.loads(out.stdout)}["pid"] == "built-in"
    assert "controller plugin 'pid' (lar.controllers entry point of lar-taken-plugin 0.1) " \
           "skipped: the name is taken" in out.stderr


def _payout_rate_end(site: Path, tmp_path: Path, name: str, *args: str) -> np.ndarray:
    npz = tmp_path / f"{name}.npz"
    out = _lar(site, "simulate", "calm", *args, "--duration", "1", "--out", str(npz), "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["controller"] == "reel"
    with np.load(npz) as z:
        assert z["payout"][-1] == pytest.approx(np.full(3, -0.02 * 0.9 if name == "default"
                                                        else -0.01 * 0.9), abs=2e-4)
        return z["payout_rate"][-1]


def test_plugin_law_drives_lar_simulate(site: Path, tmp_path: Path) -> None:
    # from the command line with its default speed, and named by the scenario with its own
    # parameter: the drives reel in at the plugin's speed (commands from t = 0.1 s)
    u = _payout_rate_end(site, tmp_path, "default", "--controller", "reel")
    assert u == pytest.approx(np.full(3, -0.02), abs=1e-12)
    u = _payout_rate_end(site, tmp_path, "set", "--set", "controller.name=reel",
                         "--set", "controller.speed_mps=0.01")
    assert u == pytest.approx(np.full(3, -0.01), abs=1e-12)
    bad = _lar(site, "simulate", "calm", "--set", "controller.name=reel",
               "--set", "controller.speed_mps=-1")
    assert bad.returncode == 2 and "speed_mps" in bad.stderr and "must be > 0" in bad.stderr


def test_broken_plugin_is_one_line_and_spares_the_builtins(site: Path) -> None:
    out = _lar(site, "simulate", "calm", "--controller", "broken", "--duration", "1")
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert lines[0].startswith("lar simulate: configuration error: controller plugin 'broken'")
    assert "lar-broken-plugin 0.1" in lines[0]
    assert "ModuleNotFoundError: No module named 'lar_no_such_module_for_the_test'" in lines[0]
    ok = _lar(site, "simulate", "calm", "--controller", "pid", "--duration", "0.5", "--json")
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["controller"] == "pid"


STUDY = """
import json
from lar_sim_node.studies.base import Case
from lar_sim_node.studies.cache import case_document
from lar_sim_node.studies.engine import EngineOptions, run_cases
from lar_tiny_plugin import study_case
cases = [Case(study="t", key="reel", scenario="calm", controller="reel", duration_s=0.5)]
out = run_cases(study_case, cases, EngineOptions(workers=1), label="t")
print(json.dumps({"values": out["reel"].values, "error": out["reel"].error,
                  "doc": case_document(cases[0], "v"),
                  "pid_doc": case_document(Case(study="t", key="p", controller="pid"), "v")}))
"""


def test_plugin_law_runs_in_a_study_worker(site: Path) -> None:
    # the engine's worker process finds the plugin; its version is part of the case key
    out = subprocess.run([sys.executable, "-c", STUDY], env=plugin_env(site),
                         capture_output=True, text=True, timeout=600, check=False)
    assert out.returncode == 0, out.stderr
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["error"] is None
    assert got["values"]["payout_rate_end"] == pytest.approx([-0.02] * 3, abs=1e-12)
    assert '"controller_plugin":"lar-tiny-plugin 0.1"' in got["doc"]
    assert "controller_plugin" not in got["pid_doc"]


@pytest.mark.ros
def test_plugin_law_runs_in_the_graph(site: Path, tmp_path: Path) -> None:
    # the controller node (its own process) finds the plugin through the same entry point
    domain = int(os.environ.get("ROS_DOMAIN_ID") or fresh_domain_id())
    run = tmp_path / "run"
    out = _lar(site, "run", "calm", "--controller", "reel", "--duration", "1", "--json",
               "--run-dir", str(run), "--domain-id", str(domain), env=graph_env(domain))
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["controller"] == "reel"
    from lar_sim_node.sim.chunks import load_histories

    hist = load_histories(run)
    assert hist is not None
    assert hist["payout_rate"][-1] == pytest.approx(np.full(3, -0.02), abs=1e-12)
    with np.load(run / "controller.npz") as z:
        assert len(z["active_controller"]) == 10 and set(z["active_controller"]) == {"reel"}
