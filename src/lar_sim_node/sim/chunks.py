"""Histories streamed to disk in chunks, so a long run keeps a bounded amount in RAM.

A graph run's plant writes its rows (:class:`~lar_sim_node.sim.loop.History` keys) into
the run folder as append-only parts, ``plant.parts/part-000000.npz``,
``part-000001.npz``, … (each an ordinary uncompressed ``.npz`` with the same keys, rows
in time order, and ``lar_sim_version``), one every :data:`CHUNK_ROWS` plant steps (5 s
of simulated time at 1 kHz, ≈ 1.5 MB) and the rest at the end. A part is written to a
hidden temporary file and renamed, so a part is either complete or absent: a plant that
crashes loses at most the rows of the chunk it was filling. :func:`load_histories`
assembles the parts (or reads the single ``plant.npz`` of run folders written before
parts existed).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from lar_sim_node.sim.loop import History

__all__ = ["CHUNK_ROWS", "PARTS", "StreamedHistory", "has_histories", "load_histories"]

#: Plant steps per part (5 s at the 1 kHz plant rate; a part is written in the slack of a
#: realtime window, after the window's outputs: a few milliseconds).
CHUNK_ROWS = 5_000
#: Folder of the parts in a run folder.
PARTS = "plant.parts"
_PART = re.compile(r"^part-(\d{6})\.npz$")
_SINGLE = "plant.npz"  # the one-file form of earlier run folders


class StreamedHistory(History):
    """A :class:`History` that moves its rows into ``folder/plant.parts`` every
    ``chunk_rows`` rows (see the module docstring). Parts of an earlier run in the same
    folder are removed first, so the folder never mixes two runs.

    ``deferred``: :meth:`plant` only marks a part as due and the owner writes it with
    :meth:`flush_due` when it has time — the realtime plant after a window's outputs are
    published, in the slack before the next window (writing a part takes a few ms, which
    made the steps of every fifth second late when it was done inside the window).
    """

    def __init__(self, folder: str | Path, chunk_rows: int = CHUNK_ROWS, *,
                 deferred: bool = False) -> None:
        super().__init__()
        self.deferred = bool(deferred)
        self.dir = Path(folder) / PARTS
        self.chunk_rows = int(chunk_rows)
        self.flushed = 0  # rows already on disk
        self._parts = 0
        self.dir.mkdir(parents=True, exist_ok=True)
        for f in self.dir.iterdir():
            if _PART.match(f.name) or f.name.startswith(".part-"):
                f.unlink()
        (Path(folder) / _SINGLE).unlink(missing_ok=True)

    @property
    def rows(self) -> int:
        """Rows recorded so far (on disk and in RAM)."""
        return self.flushed + super().rows

    def plant(self, out: object, payout: np.ndarray, rate: np.ndarray) -> None:
        super().plant(out, payout, rate)
        if not self.deferred and super().rows >= self.chunk_rows:
            self.flush()

    def flush_due(self) -> bool:
        """Write a part if ``chunk_rows`` rows are held (``deferred`` mode); True if one was."""
        if super().rows < self.chunk_rows:
            return False
        self.flush()
        return True

    def flush(self) -> None:
        """Write the rows held in RAM as the next part (nothing when none are held)."""
        n = super().rows
        if n == 0:
            return
        from lar_sim_node import version

        arrays = {**self.histories(), "lar_sim_version": np.array(version())}
        name = f"part-{self._parts:06d}.npz"
        tmp = self.dir / f".{name}.tmp"
        with open(tmp, "wb") as fh:  # no fsync: a crash of the process, not of the machine
            np.savez(fh, **arrays)
        os.replace(tmp, self.dir / name)
        self._parts += 1
        self.flushed += n
        for v in self.parts.values():
            v.clear()


def _part_files(run_dir: Path) -> list[Path]:
    """The complete parts of ``run_dir`` in order, up to the first missing index."""
    d = run_dir / PARTS
    if not d.is_dir():
        return []
    idx = sorted((int(m.group(1)), f) for f in d.iterdir() if (m := _PART.match(f.name)))
    out = []
    for want, (i, f) in enumerate(idx):
        if i != want:
            break
        out.append(f)
    return out


def has_histories(run_dir: str | Path) -> bool:
    """True when ``run_dir`` holds plant histories (parts or the one-file form)."""
    run_dir = Path(run_dir)
    return (run_dir / PARTS).is_dir() or (run_dir / _SINGLE).is_file()


def load_histories(run_dir: str | Path) -> dict[str, np.ndarray] | None:
    """The plant histories of a run folder, one array per key (None when it has none).

    Parts are concatenated in order; a folder without parts but with ``plant.npz`` (the
    form of earlier versions) is read from that file. Keys that are not histories
    (``lar_sim_version``) are left out.
    """
    run_dir = Path(run_dir)
    if (run_dir / PARTS).is_dir():
        files = _part_files(run_dir)
        if not files:  # the plant ended before its first part
            return None
        sizes = []
        for f in files:  # the row counts first: each key is filled in place (one copy)
            with np.load(f) as z:
                sizes.append(len(z["t"]))
        out: dict[str, np.ndarray] = {}
        row = 0
        for f, n in zip(files, sizes, strict=True):
            with np.load(f) as z:
                for k in z.files:
                    if k == "lar_sim_version":
                        continue
                    a = z[k]
                    if k not in out:
                        out[k] = np.empty((sum(sizes), *a.shape[1:]), dtype=a.dtype)
                    out[k][row:row + n] = a
            row += n
        return out
    if (run_dir / _SINGLE).is_file():
        with np.load(run_dir / _SINGLE) as z:
            return {k: z[k] for k in z.files if k != "lar_sim_version"}
    return None
