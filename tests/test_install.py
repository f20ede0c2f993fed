"""Installable anywhere: the wheel carries the scenarios, parts, thesis values and reference
data, and the installed ``lar`` works from a directory outside the checkout.

The test builds the wheel from a copy of the sources (``pip wheel --no-deps
--no-build-isolation``: offline, nothing written into the checkout), installs it with
``--no-deps`` into a fresh venv, and makes the dependencies importable from the checkout's
own venv (the one running this test, found from ``sys.prefix``) through a ``.pth`` file that
names that venv's site-packages as a plain path: the ``.pth`` files *there* (among them the
editable install of this checkout) are not processed, so ``lar_sim_node`` can only come
from the fresh venv, and the test asserts it does. Then, from an empty temporary directory,
it runs ``lar config --list``, ``lar static symmetric --json``, a 2 s ``lar simulate`` and
``lar run symmetric --duration 10`` (real node processes over Fast DDS on loopback).
"""

from __future__ import annotations

import configparser
import contextlib
import io
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

pytestmark = [pytest.mark.slow, pytest.mark.ros]

ROOT = Path(__file__).resolve().parents[1]
#: what a wheel is built from (setup.cfg, pyproject.toml, the README it reads, the LICENSE)
SOURCES = ("setup.cfg", "pyproject.toml", "README.md", "LICENSE", "src")


def _version() -> str:
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg", encoding="utf-8")
    return cfg["metadata"]["version"]


def _host_env(tmp: Path) -> dict[str, str]:
    """The environment of the installed commands: no PYTHONPATH (the checkout must not leak
    in), DDS on loopback, the ROS libraries of the host venv on LD_LIBRARY_PATH (what its
    ``ros_wheels_bootstrapper.pth`` would set), a private numba cache."""
    host_site = Path(sysconfig.get_paths()["purelib"])
    ros_libs = [str(p) for p in sorted(host_site.glob("ros_*.libs")) if p.is_dir()]
    ld = [*ros_libs, str(Path(sys.prefix) / "lib"),
          *[p for p in os.environ.get("LD_LIBRARY_PATH", "").split(os.pathsep) if p]]
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "LAR_CONFIG_PATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env.update({"LD_LIBRARY_PATH": os.pathsep.join(ld), "_ROS_WHEELS_BOOTSTRAP_COMPLETE": "1",
                "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
                "LAR_NUMBA_CACHE": str(tmp / "numba"), "PYTHONNOUSERSITE": "1"})
    return env


def _run(cmd: list[str], cwd: Path, env: dict[str, str], timeout: float = 300.0) -> str:
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout, check=False)
    assert proc.returncode == 0, f"{' '.join(cmd)} -> {proc.returncode}\n{proc.stderr[-3000:]}"
    return proc.stdout


@pytest.fixture(scope="module")
def installed() -> Iterator[tuple[Path, Path, dict[str, str]]]:
    """(venv, an empty working directory outside the checkout, environment).

    In a private temporary directory, removed afterwards: pytest's own ``tmp_path`` folders
    are pruned by any later pytest session of the same user, which on a shared machine
    can delete the venv while the commands run.
    """
    tmp = Path(tempfile.mkdtemp(prefix="lar-install-test-"))
    try:
        yield _install(tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _install(tmp: Path) -> tuple[Path, Path, dict[str, str]]:
    """Build the wheel, make the venv, install the wheel into it (see the module docstring)."""
    src = tmp / "sources"
    src.mkdir()
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", "build")
    for name in SOURCES:
        p = ROOT / name
        if p.is_dir():
            shutil.copytree(p, src / name, ignore=ignore)
        else:
            shutil.copy2(p, src / name)
    # no PYTHONPATH (a Ray session of an earlier test puts the checkout's src/ there, and
    # pip would take its lar_sim.egg-info for an installed lar-sim and skip the install)
    clean = {k: v for k, v in os.environ.items()
             if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    dist = tmp / "dist"
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
          "--no-index", "-q", "-w", str(dist), str(src)], tmp, clean)
    wheel = next(dist.glob("lar_sim-*.whl"))
    venv = tmp / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)], tmp, clean)
    _run([sys.executable, "-m", "pip", "--python", str(venv / "bin" / "python"), "install",
          "--no-deps", "--no-index", "-q", str(wheel)], tmp, clean)
    site = next((venv / "lib").glob("python3.*/site-packages"))
    host_site = sysconfig.get_paths()["purelib"]
    (site / "zz_host_dependencies.pth").write_text(host_site + "\n", encoding="utf-8")
    work = tmp / "elsewhere"
    work.mkdir()
    assert not work.is_relative_to(ROOT)
    return venv, work, _host_env(tmp)


def test_the_package_and_its_resources_come_from_the_fresh_venv(
        installed: tuple[Path, Path, dict[str, str]]) -> None:
    venv, work, env = installed
    code = ("import json, lar_sim_node; from lar_sim_node.config.search import "
            "shipped_config_dir, shipped_data_dir; from lar_sim_node.studies.thesis import "
            "values_path; print(json.dumps([lar_sim_node.__file__, str(shipped_config_dir()), "
            "str(shipped_data_dir()), str(values_path()), lar_sim_node.__version__]))")
    module, config, data, values, version = json.loads(
        _run([str(venv / "bin" / "python"), "-c", code], work, env))
    for path in (module, config, data, values):
        assert Path(path).is_relative_to(venv), path
    assert Path(values).is_file() and (Path(data) / "chapter6_may27_synthetic.csv").is_file()
    assert version == _version()
    listing = _run([str(venv / "bin" / "lar"), "config", "--list"], work, env)
    assert listing.splitlines()[0] == f"{Path(config) / 'scenarios'} (shipped): 9 scenarios"
    assert "  symmetric " in listing and "  chapter6_may27 " in listing
    lic = next(venv.glob("lib/python3.*/site-packages/lar_sim-*.dist-info/LICENSE"))
    assert "MIT License" in lic.read_text(encoding="utf-8")


def test_static_and_simulate_from_any_directory(
        installed: tuple[Path, Path, dict[str, str]]) -> None:
    from lar_sim_node.cli import main

    venv, work, env = installed
    lar = str(venv / "bin" / "lar")
    static = json.loads(_run([lar, "static", "symmetric", "--json"], work, env))
    assert static["lar_sim_version"] == _version() and static["scenario"] == "symmetric"
    # the same numbers as the checkout computes in this process
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["static", "symmetric", "--json"]) == 0
    ref = json.loads(buf.getvalue())
    assert static["leash_tension_N"] == pytest.approx(ref["leash_tension_N"], rel=1e-9)
    assert np.allclose(static["platform_position_m"], ref["platform_position_m"], atol=1e-9)
    summary = json.loads(_run([lar, "simulate", "symmetric", "--duration", "2", "--json",
                               "--out", "sim.npz"], work, env))
    assert summary["lar_sim_version"] == _version()
    with np.load(work / "sim.npz") as z:
        assert str(z["lar_sim_version"]) == _version()
        assert z["t"][-1] == pytest.approx(2.0, abs=1e-3)


def test_lar_run_starts_the_installed_nodes(
        installed: tuple[Path, Path, dict[str, str]]) -> None:
    venv, work, env = installed
    lar = str(venv / "bin" / "lar")
    domain = ["--domain-id", env["ROS_DOMAIN_ID"]] if env.get("ROS_DOMAIN_ID") else []
    commands = _run([lar, "run", "symmetric", "--dry-run", "--run-dir", "dry", *domain],
                    work, env).splitlines()
    assert len(commands) >= 4
    assert all(c.startswith(f"{venv / 'bin' / 'python'} -m ") for c in commands), commands
    out = json.loads(_run([lar, "run", "symmetric", "--duration", "10", "--json",
                           "--run-dir", "run", *domain], work, env, timeout=240.0))
    assert out["lar_sim_version"] == _version()
    assert out["dead_nodes"] == [] and set(out["exit_codes"].values()) == {0}, out
    parts = sorted((work / "run" / "plant.parts").glob("part-*.npz"))
    assert parts, "no history parts in the run folder"
    with np.load(parts[-1]) as z:  # the last part ends at the run's end
        assert str(z["lar_sim_version"]) == _version()
        assert z["t"][-1] == pytest.approx(10.0, abs=0.01)
