"""The numba cache directory is private to the user (numba loads pickles from it)."""

from __future__ import annotations

import logging
import os
import stat
import tempfile
from pathlib import Path

import pytest

from lar_sim_node.kernels import jitcache


@pytest.fixture
def src(tmp_path: Path) -> Path:
    f = tmp_path / "kernel_source.py"
    f.write_text("x = 1\n")
    return f


@pytest.fixture
def tmpdir_(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A temporary directory of the test's own, sticky and world-writable like /tmp."""
    t = tmp_path / "tmp"
    t.mkdir()
    t.chmod(0o1777)
    monkeypatch.setattr(tempfile, "tempdir", str(t))
    monkeypatch.setattr(jitcache, "_process_cache", None)
    return t


def _mode(p: str | Path) -> int:
    return stat.S_IMODE(Path(p).lstat().st_mode)


def test_cache_dir_is_made_private(tmp_path: Path, src: Path, tmpdir_: Path,
                                   monkeypatch: pytest.MonkeyPatch) -> None:
    base = tmp_path / "cache"
    monkeypatch.setenv("LAR_NUMBA_CACHE", str(base))
    d = Path(jitcache.keyed_cache_dir([src]))
    assert d.parent == base and _mode(d) == 0o700 and _mode(base) == 0o700
    d.chmod(0o755)  # a cache made by an older version with the umask's mode
    assert Path(jitcache.keyed_cache_dir([src])) == d and _mode(d) == 0o700


def test_shared_base_falls_back_to_a_per_user_private_dir(
        tmp_path: Path, src: Path, tmpdir_: Path, monkeypatch: pytest.MonkeyPatch,
        caplog: pytest.LogCaptureFixture) -> None:
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o777)  # anyone could plant pickles here
    monkeypatch.setenv("LAR_NUMBA_CACHE", str(shared))
    with caplog.at_level(logging.INFO, logger="lar_sim_node"):
        d = Path(jitcache.keyed_cache_dir([src]))
    mine = tmpdir_ / f"lar-sim-numba-{os.geteuid()}"
    assert d.parent == mine and _mode(d) == 0o700 and _mode(mine) == 0o700
    assert not any(shared.iterdir())
    assert any("writable by other users (mode 777)" in r.getMessage() for r in caplog.records)


def test_planted_per_user_dir_turns_caching_off(
        tmp_path: Path, src: Path, tmpdir_: Path, monkeypatch: pytest.MonkeyPatch,
        caplog: pytest.LogCaptureFixture) -> None:
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o777)
    evil = tmp_path / "evil"
    evil.mkdir()
    (tmpdir_ / f"lar-sim-numba-{os.geteuid()}").symlink_to(evil)  # planted by another user
    monkeypatch.setenv("LAR_NUMBA_CACHE", str(shared))
    with caplog.at_level(logging.WARNING, logger="lar_sim_node"):
        d = Path(jitcache.keyed_cache_dir([src]))
        d2 = Path(jitcache.keyed_cache_dir([src]))
    assert d == d2 and _mode(d.parent) == 0o700 and _mode(d) == 0o700
    assert shared not in d.parents and evil not in d.resolve().parents
    assert not any(evil.iterdir()) and not any(shared.iterdir())
    warnings = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert len(warnings) == 1 and "numba cache off" in warnings[0]
    assert "is not a directory (a symlink or a file)" in warnings[0]


def test_private_dir_names_the_reason(tmp_path: Path) -> None:
    assert jitcache.private_dir(tmp_path / "missing") is not None
    ok = tmp_path / "ok"
    ok.mkdir(mode=0o700)
    assert jitcache.private_dir(ok) is None
    ok.chmod(0o730)
    assert "writable by other users (mode 730)" in str(jitcache.private_dir(ok))
