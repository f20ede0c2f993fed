"""Plant histories streamed to disk in parts; bounded lateness statistics."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from lar_sim_node.sim.chunks import PARTS, StreamedHistory, has_histories, load_histories
from lar_sim_node.sim.loop import History
from lar_sim_node.sim.plant_stepper import Lateness

SHAPES = {"t": (), "platform_position": (3,), "platform_velocity": (3,),
          "aerostat_position": (3,), "aerostat_velocity": (3,), "aerostat_euler": (3,),
          "tether_tension_top": (3,), "tether_tension_bottom": (3,), "leash_tension": (),
          "leash_force_platform": (3,), "wind_platform": (3,), "slack": (3,)}


def _window(rng: np.random.Generator, k0: int, n: int) -> tuple[object, np.ndarray, np.ndarray]:
    out = SimpleNamespace(**{k: rng.standard_normal((n, *s)) for k, s in SHAPES.items()})
    out.t = (k0 + 1 + np.arange(n)) * 1e-3
    out.slack = rng.integers(0, 2, (n, 3))
    return out, rng.standard_normal((n, 3)), rng.standard_normal((n, 3))


def _feed(hist: History, windows: int, n: int = 100, seed: int = 0) -> None:
    rng = np.random.default_rng(seed)
    for w in range(windows):
        hist.plant(*_window(rng, w * n, n))


def test_streamed_rows_equal_the_in_ram_rows_bit_for_bit(tmp_path: Path) -> None:
    ram, disk = History(), StreamedHistory(tmp_path, chunk_rows=250)
    _feed(ram, 17)
    rng = np.random.default_rng(0)
    held = []
    for w in range(17):
        disk.plant(*_window(rng, w * 100, 100))
        held.append(History.rows.fget(disk))  # type: ignore[attr-defined]
    assert max(held) < 250 + 100  # never more than a chunk (plus a window) in RAM
    assert disk.rows == ram.rows == 1700
    disk.flush()
    got, want = load_histories(tmp_path), ram.histories()
    assert got is not None and set(got) == set(want)
    for k in want:
        assert got[k].dtype == want[k].dtype and np.array_equal(got[k], want[k]), k
    assert sorted(p.name for p in (tmp_path / PARTS).iterdir()) == [
        f"part-{i:06d}.npz" for i in range(6)]


def test_a_crash_loses_at_most_the_last_chunk(tmp_path: Path) -> None:
    disk = StreamedHistory(tmp_path, chunk_rows=300)
    _feed(disk, 10)  # 1000 rows: 3 parts of 300 on disk, 100 rows in RAM
    (tmp_path / PARTS / ".part-000003.npz.tmp").write_bytes(b"half a part")  # cut off
    (tmp_path / PARTS / "part-000005.npz").write_bytes(b"after a gap")  # not contiguous
    got = load_histories(tmp_path)  # the process died without its final flush
    assert got is not None and len(got["t"]) == 900
    assert np.array_equal(got["t"], (1 + np.arange(900)) * 1e-3)


def test_a_new_run_in_the_same_folder_starts_clean(tmp_path: Path) -> None:
    old = StreamedHistory(tmp_path, chunk_rows=100)
    _feed(old, 5)
    np.savez(tmp_path / "plant.npz", t=np.zeros(3))  # an earlier version's one-file form
    new = StreamedHistory(tmp_path, chunk_rows=100)
    assert not has_histories(tmp_path) or load_histories(tmp_path) is None
    _feed(new, 2, seed=1)
    got = load_histories(tmp_path)
    assert got is not None and len(got["t"]) == 200
    assert not (tmp_path / "plant.npz").exists()


def test_one_file_form_is_still_read(tmp_path: Path) -> None:
    np.savez(tmp_path / "plant.npz", t=np.arange(4.0), lar_sim_version=np.array("x"))
    got = load_histories(tmp_path)
    assert got is not None and list(got) == ["t"] and np.array_equal(got["t"], np.arange(4.0))
    assert load_histories(tmp_path / "nothing") is None


@pytest.mark.parametrize("late_share", [0.0, 0.003, 0.3])
def test_lateness_statistics_are_bounded_and_close_to_exact(late_share: float) -> None:
    rng = np.random.default_rng(3)
    lat, deadlines = Lateness(), []
    for w in range(2000):
        d = rng.uniform(0, 1, 10)
        late = rng.uniform(0, 1, 10) < late_share
        finished = 10.0 + w
        dl = np.where(late, finished - rng.lognormal(-8, 1.5, 10), finished + d)
        lat.add(finished, dl)
        deadlines.append(np.maximum(0.0, finished - dl))
    exact = np.concatenate(deadlines)
    s = lat.stats()
    assert s["late_steps_fraction"] == pytest.approx(np.mean(exact > 0), abs=1e-15)
    if late_share == 0.0:
        assert s["step_lateness_p99_ms"] == 0.0
        return
    assert s["step_lateness_max_ms"] == pytest.approx(exact.max() * 1e3, rel=1e-12)
    p99 = np.percentile(exact, 99) * 1e3
    if p99 == 0.0:
        assert s["step_lateness_p99_ms"] == 0.0
    else:
        assert s["step_lateness_p99_ms"] == pytest.approx(p99, rel=0.025)
    assert s["step_lateness_p99_ms"] <= s["step_lateness_max_ms"]
    assert lat.hist.nbytes < 10_000  # the same few kB however many steps


def test_deferred_parts_are_written_only_when_asked(tmp_path: Path) -> None:
    # the realtime plant writes a part in the slack after a window's outputs, not inside
    disk = StreamedHistory(tmp_path, chunk_rows=100, deferred=True)
    ram = History()
    rng_d, rng_r = np.random.default_rng(1), np.random.default_rng(1)
    for w in range(3):
        disk.plant(*_window(rng_d, w * 100, 100))
        ram.plant(*_window(rng_r, w * 100, 100))
    assert not any((tmp_path / PARTS).iterdir())  # nothing written by plant() itself
    assert disk.flush_due() and not disk.flush_due()  # 300 rows held: one part of all
    disk.plant(*_window(rng_d, 300, 30))
    ram.plant(*_window(rng_r, 300, 30))
    assert not disk.flush_due()  # 30 < chunk_rows
    disk.flush()
    assert len(list((tmp_path / PARTS).iterdir())) == 2
    got = load_histories(tmp_path)
    assert got is not None
    for k, v in ram.histories().items():
        np.testing.assert_array_equal(got[k], v)
