"""CLI helpers: the library's log lines reach the user on stderr, JSON output is strict."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pytest

from lar_sim_node import version
from lar_sim_node.cli.common import configure_logging, emit
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.config.search import shipped_config_dir
from lar_sim_node.design import gain_design as gd

REF = shipped_config_dir() / "scenarios" / "chapter6_may27.yaml"


class _FakeGains:
    """Stands in for a GainSet: only ``save`` is used by the cache."""

    def save(self, path: Path) -> None:
        np.savez(path, K=np.eye(3))


def test_design_progress_is_logged_not_printed(monkeypatch: pytest.MonkeyPatch,
                                               tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("LAR_GAINS_CACHE", str(tmp_path))
    monkeypatch.setattr(gd, "design_for_scenario", lambda *a, **k: (_FakeGains(), {}))
    sc = load_scenario(REF)
    logger = logging.getLogger("lar_sim_node")
    monkeypatch.setattr(logger, "handlers", [])
    monkeypatch.setattr(logger, "level", logging.NOTSET)
    path = gd.cached_gains(sc, "lqg")  # no handler: the library itself writes nothing
    assert path.exists()
    assert capsys.readouterr().err == ""
    path.unlink()
    configure_logging()
    configure_logging()  # idempotent: one handler, each line once
    gd.cached_gains(sc, "lqg")
    err = capsys.readouterr().err.splitlines()
    assert err[0] == f"lar: designing lqg gains for {sc.name} at 10 Hz (cached in {tmp_path})"
    assert err[1].startswith("lar: lqg gains designed in ") and err[1].endswith(" s")
    assert len(err) == 2
    path.unlink()
    gd.cached_gains(sc, "lqg", quiet=True)
    assert capsys.readouterr().err == ""


def test_emit_json_is_strict(capsys: pytest.CaptureFixture[str]) -> None:
    emit({"a": np.float64(np.nan), "b": np.arange(3), "c": np.int64(4)}, True)
    assert json.loads(capsys.readouterr().out) == {"a": None, "b": [0, 1, 2], "c": 4,
                                                   "lar_sim_version": version()}


def test_json_outputs_and_npz_files_carry_the_package_version(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``--json`` (through ``emit``) and a ``.npz`` the command writes record
    ``lar_sim_version`` (``lar_sim_node.version()``, the installed distribution's)."""
    from importlib import metadata

    from lar_sim_node import __version__
    from lar_sim_node.cli import main

    assert version() == __version__ == metadata.version("lar-sim")
    emit({"x": 1.5}, True)
    assert json.loads(capsys.readouterr().out) == {"x": 1.5, "lar_sim_version": version()}
    emit({"x": 1.5}, False)
    assert "lar_sim_version" not in capsys.readouterr().out  # the text view stays as it was
    out = tmp_path / "w.npz"
    assert main(["wind", "generate", "symmetric", "--duration", "2", "--out", str(out)]) == 0
    with np.load(out) as z:
        assert str(z["lar_sim_version"]) == version()
        assert json.loads(str(z["metadata"]))["lar_sim_version"] == version()
