"""Run folders and bag outputs that a new run can never mix up with an earlier one.

* :func:`fresh_run_dir` creates a run folder of its own (``runs/<name>-<time>``, with
  ``-2``, ``-3``, ... when that name is taken, e.g. two runs started in the same second):
  the default of ``lar run``, so the main job can run again and again.
* :func:`clear_stale_results` removes the result files an earlier run left in a reused
  ``--run-dir`` before the new run starts, so a run whose plant dies reports nothing
  rather than the earlier run's statistics under the new seed.
* :func:`remove_bag_folder` is ``--overwrite`` for ``--record``: it removes a folder only
  if it is a bag (never any other folder).
* :func:`log_reason` picks the line of a node's log that says why it ended, so the
  terminal shows it (e.g. "bag ... exists already") and not only the log.
"""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

from lar_sim_node.errors import LarConfigError

__all__ = [
    "DEFAULT_BAG_NAME",
    "STALE_RESULTS",
    "clear_stale_results",
    "default_run_dir",
    "fresh_run_dir",
    "is_bag_folder",
    "log_reason",
    "remove_bag_folder",
]

DEFAULT_BAG_NAME = "bag"
"""Name of the bag folder inside the run folder for a bare ``--record`` (no ``.bag``
suffix: rosbags' ``AnyReader`` takes ``*.bag`` for a ROS 1 bag)."""

STALE_RESULTS = ("plant.npz", "plant.parts", "plant_timing.json", "controller.npz",
                 "summary.png", "recorder_stats.json")
"""Files (and the plant's folder of history parts) of a run folder that the run's summary
is read from (cleared before a new run)."""

_BAG_FILES = {"metadata.yaml", ".lar_reserve"}


def fresh_run_dir(base: str | Path) -> Path:
    """Create and return a new, empty run folder ``base`` (or ``base-2``, ``base-3``, ...
    when taken; atomic, so concurrent runs never share one)."""
    base = Path(base)
    try:
        base.parent.mkdir(parents=True, exist_ok=True)
        for k in range(1, 10_000):
            path = base if k == 1 else base.with_name(f"{base.name}-{k}")
            try:
                path.mkdir()
            except FileExistsError:
                continue
            return path
    except OSError as exc:
        raise LarConfigError(f"cannot create the run folder {base} ({exc.strerror or exc}); "
                             "give a writable --run-dir") from None
    raise LarConfigError(f"no free run folder name next to {base}")


def default_run_dir(name: str) -> Path:
    """A fresh ``runs/<name>-<YYYYmmdd-HHMMSS>[-k]`` (:func:`fresh_run_dir`)."""
    return fresh_run_dir(Path("runs") / f"{name}-{time.strftime('%Y%m%d-%H%M%S')}")


def clear_stale_results(run_dir: str | Path) -> list[str]:
    """Delete :data:`STALE_RESULTS` from ``run_dir``; return the names deleted."""
    gone = []
    for name in STALE_RESULTS:
        f = Path(run_dir) / name
        if f.is_file():
            f.unlink()
            gone.append(name)
        elif f.is_dir() and not f.is_symlink():
            for part in f.iterdir():
                part.unlink()
            f.rmdir()
            gone.append(name)
    return gone


def is_bag_folder(path: Path) -> bool:
    """True for a rosbag2 folder: ``metadata.yaml`` and/or storage files, nothing else."""
    names = {p.name for p in path.iterdir()}
    storage = {n for n in names if n.endswith((".mcap", ".db3", ".db3-wal", ".db3-shm"))}
    return bool(storage or "metadata.yaml" in names) and names <= storage | _BAG_FILES \
        | {"metadata.yaml.tmp"}


def remove_bag_folder(path: str | Path, option: str = "--record") -> None:
    """``--overwrite``: remove the bag folder ``path`` (nothing if it does not exist).

    Raises :class:`LarConfigError` (exit 2) if ``path`` is not a bag folder, so that no
    other folder or file is ever deleted.
    """
    path = Path(path)
    if not path.exists():
        return
    if not path.is_dir() or not is_bag_folder(path):
        raise LarConfigError(f"{option} {path}: exists and is not a bag folder; "
                             "--overwrite replaces only bags")
    try:
        shutil.rmtree(path)
    except OSError as exc:
        raise LarConfigError(f"{option} {path}: cannot remove it ({exc.strerror})") from None


def log_reason(log: str | Path, start: int = 0, limit: int = 240) -> str | None:
    """The line of a node's log (from byte ``start``) that says why it ended: the last
    line naming an error (``None`` if there is none, e.g. after a SIGKILL)."""
    try:
        with Path(log).open("rb") as fh:
            fh.seek(start)
            fh.seek(max(start, os.fstat(fh.fileno()).st_size - 64 * 1024))
            text = fh.read().decode("utf-8", "replace")
    except OSError:
        return None
    errors = [x.strip() for x in text.splitlines()
              if "error" in x.lower() or "exists already" in x or "Traceback" in x]
    if not errors:
        return None
    line = errors[-1]
    return line if len(line) <= limit else line[: limit - 3] + "..."
