"""CLI helpers: the library's log lines reach the user on stderr, JSON output is strict."""

from __future__ import annotations

import io
import json
import logging
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from lar_sim_node import version
from lar_sim_node.cli import main
from lar_sim_node.cli.common import Progress, configure_logging, emit, verbosity_level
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


class _Tty(io.StringIO):
    """A stderr that says it is a terminal (the progress bar draws only on one)."""

    def isatty(self) -> bool:
        return True


def test_quiet_and_verbose_set_the_log_level() -> None:
    assert verbosity_level() == logging.INFO
    assert verbosity_level(quiet=1) == logging.WARNING
    assert verbosity_level(quiet=2) == logging.ERROR
    assert verbosity_level(verbose=1) == logging.DEBUG
    assert verbosity_level(verbose=3) == logging.DEBUG
    assert main(["-q", "config", "--list"]) == 0
    assert logging.getLogger("lar_sim_node").level == logging.WARNING
    assert logging.getLogger("lar_controller").level == logging.WARNING
    assert main(["-v", "config", "--list"]) == 0
    assert logging.getLogger("lar_sim_node").level == logging.DEBUG
    configure_logging()


def test_progress_bar_shows_eta_on_a_terminal_only(monkeypatch: pytest.MonkeyPatch) -> None:
    tty = _Tty()
    monkeypatch.setattr(sys, "stderr", tty)
    configure_logging()
    bar = Progress(20.0, "lar simulate calm", min_interval=0.0)
    assert bar.enabled
    for t in (5.0, 10.0, 20.0):
        bar(t)
    bar.close()
    text = tty.getvalue()
    assert "lar simulate calm" in text and "20.0/20.0 s" in text
    assert re.search(r"\[\d\d:\d\d<\d\d:\d\d, +[\d.]+x real time\]", text), text  # elapsed<ETA
    configure_logging(verbosity_level(quiet=1))  # -q: no bar
    quiet = _Tty()
    monkeypatch.setattr(sys, "stderr", quiet)
    bar = Progress(20.0, "lar simulate calm")
    bar(10.0)
    bar.close()
    assert not bar.enabled and quiet.getvalue() == ""
    configure_logging()
    monkeypatch.setattr(sys, "stderr", io.StringIO())  # not a terminal: no bar
    assert not Progress(1.0).enabled


def test_cold_numba_cache_is_announced_once(monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                            caplog: pytest.LogCaptureFixture) -> None:
    import numba

    from lar_sim_node.kernels import jitcache

    monkeypatch.setenv("LAR_NUMBA_CACHE", str(tmp_path))
    monkeypatch.setattr(jitcache, "_told", False)
    monkeypatch.setattr(sys, "stderr", _Tty())  # the notice is for a terminal only
    src = tmp_path / "kernel_source.py"
    src.write_text("x = 1\n")
    previous_dir = numba.config.CACHE_DIR
    with caplog.at_level(logging.INFO, logger="lar_sim_node"):
        jitcache.push_cache_dir([src])
        keyed = numba.config.CACHE_DIR
        jitcache.pop_cache_dir()
        jitcache.push_cache_dir([src])  # still cold, but said once per process
        jitcache.pop_cache_dir()
    restored_dir = numba.config.CACHE_DIR
    assert restored_dir == previous_dir
    notices = [r.getMessage() for r in caplog.records if "compiling the numba" in r.getMessage()]
    assert notices == [f"lar: compiling the numba kernels (first run after an install or an "
                       f"edit; cached in {tmp_path} for later runs)"]
    assert jitcache.is_cold(keyed)
    (Path(keyed) / "sub").mkdir()
    (Path(keyed) / "sub" / "tethers.advance-1.py311.nbi").write_bytes(b"")
    assert not jitcache.is_cold(keyed)  # a compiled index: warm, no notice
    monkeypatch.setattr(jitcache, "_told", False)
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="lar_sim_node"):
        jitcache.push_cache_dir([src])
        jitcache.pop_cache_dir()
    assert not [r for r in caplog.records if "compiling the numba" in r.getMessage()]
    monkeypatch.setattr(sys, "stderr", io.StringIO())  # not a terminal (a log, a test): none
    (Path(keyed) / "sub" / "tethers.advance-1.py311.nbi").unlink()
    assert jitcache.is_cold(keyed)
    with caplog.at_level(logging.INFO, logger="lar_sim_node"):
        jitcache.push_cache_dir([src])
        jitcache.pop_cache_dir()
    assert not [r for r in caplog.records if "compiling the numba" in r.getMessage()]
