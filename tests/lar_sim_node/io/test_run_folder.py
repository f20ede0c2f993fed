"""Run folders of their own, stale results cleared, --overwrite only for bags, and the
line of a node's log that says why it ended."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from lar_sim_node.errors import LarConfigError
from lar_sim_node.io.run_folder import (
    STALE_RESULTS,
    clear_stale_results,
    fresh_run_dir,
    is_bag_folder,
    log_reason,
    remove_bag_folder,
)

SRC = Path(__file__).resolve().parents[3] / "src"


def test_fresh_run_dirs_never_share_a_name(tmp_path: Path) -> None:
    made = [fresh_run_dir(tmp_path / "runs" / "default-20260101-000000") for _ in range(3)]
    assert [p.name for p in made] == ["default-20260101-000000", "default-20260101-000000-2",
                                      "default-20260101-000000-3"]
    assert all(p.is_dir() and not any(p.iterdir()) for p in made)


def test_stale_results_are_cleared_and_nothing_else(tmp_path: Path) -> None:
    for name in (*STALE_RESULTS, "params.yaml", "plant.log", "notes.txt"):
        (tmp_path / name).write_text("old")
    (tmp_path / "bag").mkdir()
    assert sorted(clear_stale_results(tmp_path)) == sorted(STALE_RESULTS)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bag", "notes.txt", "params.yaml",
                                                          "plant.log"]


def test_overwrite_removes_only_bag_folders(tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "metadata.yaml").write_text("x")
    (bag / "bag.mcap").write_bytes(b"x")
    other = tmp_path / "results"
    other.mkdir()
    (other / "bag.mcap").write_bytes(b"x")
    (other / "thesis.tex").write_text("x")
    assert is_bag_folder(bag) and not is_bag_folder(other)
    with pytest.raises(LarConfigError, match="not a bag folder"):
        remove_bag_folder(other)
    with pytest.raises(LarConfigError, match="not a bag folder"):
        remove_bag_folder(tmp_path / "results" / "thesis.tex")
    remove_bag_folder(bag)
    assert not bag.exists() and (other / "thesis.tex").is_file()


def test_log_reason_takes_the_last_error_line_of_this_run(tmp_path: Path) -> None:
    log = tmp_path / "recorder.log"
    log.write_text("[ERROR] an earlier run's error\n")
    start = log.stat().st_size
    with log.open("a") as fh:
        fh.write("[INFO] recording\n[ERROR] [lar_recorder]: bag b exists already\n[INFO] bye\n")
    assert log_reason(log, start) == "[ERROR] [lar_recorder]: bag b exists already"
    assert log_reason(tmp_path / "none.log") is None
    quiet = tmp_path / "plant.log"
    quiet.write_text("[INFO] ready: all endpoints matched\n")  # killed: nothing to quote
    assert log_reason(quiet) is None


def _simulate(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    return subprocess.run([sys.executable, "-m", "lar_sim_node.cli", "simulate", "calm",
                           "--duration", "1", "--no-plot", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300, check=False)


def test_simulate_record_overwrite_and_bare_record(tmp_path: Path) -> None:
    from lar_sim_node.io.bag import bag_info

    assert _simulate("--record", "b", cwd=tmp_path).returncode == 0
    r = _simulate("--record", "b", cwd=tmp_path)
    assert r.returncode == 2 and "exists already" in r.stderr
    r = _simulate("--record", "b", "--overwrite", "--seed", "3", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert bag_info(tmp_path / "b").metadata["lar_provenance"]["seed"] == "3"
    outs = [_simulate("--record", cwd=tmp_path) for _ in range(2)]  # RUN_DIR/bag, fresh
    bags = sorted(tmp_path.glob("runs/calm-*/bag"))
    assert all(r.returncode == 0 for r in outs) and len(bags) == 2
    assert not any(p.suffix == ".bag" for p in bags)
    (tmp_path / "h.npz").write_bytes(b"old")
    r = _simulate("--out", "h.npz", cwd=tmp_path)
    assert r.returncode == 2 and "exists already" in r.stderr
    assert (tmp_path / "h.npz").read_bytes() == b"old"
