"""Helpers shared by the CLI subcommands: JSON output, progress bar, number formatting, and
the stderr handler that shows the library's progress log lines to the user.

Imports only the standard library at module level (NumPy and tqdm inside the functions
that use them), so that ``lar --help`` stays fast.
"""

from __future__ import annotations

import json
import logging
import os
import sys
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from lar_sim_node.errors import LarConfigError

__all__ = ["LOGGERS", "Progress", "bag_output", "configure_logging", "emit", "new_folder",
           "new_output_file", "output_file", "output_folder", "progress_enabled",
           "replace_bag", "verbosity_level"]

#: Loggers of the library packages whose records the ``lar`` command shows.
LOGGERS = ("lar_sim_node", "lar_controller", "lar_wind", "lar_msgs")


def verbosity_level(quiet: int = 0, verbose: int = 0) -> int:
    """The :mod:`logging` level of ``-q``/``-v`` counts: INFO by default (progress lines),
    ``-q`` WARNING (errors and warnings only, no progress bar), ``-qq`` ERROR, ``-v`` DEBUG."""
    return min(max(logging.INFO + 10 * (quiet - verbose), logging.DEBUG), logging.CRITICAL)


def configure_logging(level: int = logging.INFO) -> None:
    """Show the log lines of the library (e.g. "lar: designing lqg gains ...") on stderr.

    The library logs through :mod:`logging` (``logging.getLogger(__name__)``) and never
    prints its progress; the ``lar`` command adds one handler per package of
    :data:`LOGGERS` that writes each message as it is, on its own line, at ``level`` and
    above (``-q``/``-v``, :func:`verbosity_level`). Idempotent.
    """
    for name in LOGGERS:
        root = logging.getLogger(name)
        if not any(isinstance(h, _StderrHandler) for h in root.handlers):
            handler = _StderrHandler()
            handler.setFormatter(logging.Formatter("%(message)s"))
            root.addHandler(handler)
        root.setLevel(level)


def progress_enabled() -> bool:
    """True when a progress bar may be drawn: stderr is a terminal and not ``-q``."""
    return sys.stderr.isatty() and logging.getLogger("lar_sim_node").isEnabledFor(logging.INFO)


class _StderrHandler(logging.StreamHandler):  # type: ignore[type-arg]
    """Writes to whatever ``sys.stderr`` is at the time of the record (it may be swapped)."""

    def emit(self, record: logging.LogRecord) -> None:
        self.stream = sys.stderr
        super().emit(record)


def output_file(path: str | Path, option: str = "--out") -> Path:
    """``path`` ready to be written: its folder created, checked before any work is done.

    Raises :class:`LarConfigError` (exit 2, one line) naming ``option`` when the folder
    cannot be created or written, or ``path`` is a directory.
    """
    out = Path(path)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise LarConfigError(f"{option} {out}: cannot create its folder "
                             f"({exc.strerror or exc})") from None
    if out.is_dir():
        raise LarConfigError(f"{option} {out}: is a directory, expected a file name")
    if not _can_write_in(out.parent):
        raise LarConfigError(f"{option} {out}: folder {out.parent} is not writable")
    return out


def _can_write_in(folder: Path) -> bool:
    """True when a file can be created in ``folder`` (tried, then removed: permission bits
    alone say yes to root on a read-only or virtual file system such as /proc)."""
    import tempfile

    try:
        fd, name = tempfile.mkstemp(dir=folder, prefix=".lar-write-check-")
    except OSError:
        return False
    os.close(fd)
    os.unlink(name)
    return True


def _creatable(out: Path, option: str) -> None:
    """Raise unless ``out`` can be created: its nearest existing ancestor is a writable folder."""
    base = out.parent
    while not base.exists() and base != base.parent:
        base = base.parent
    if not base.is_dir():
        raise LarConfigError(f"{option} {out}: {base} is not a folder")
    if not _can_write_in(base):
        raise LarConfigError(f"{option} {out}: folder {base} is not writable")


def new_folder(path: str | Path, option: str) -> Path:
    """``path`` ready to be created as a new folder (a bag): it must not exist yet and its
    nearest existing ancestor must be a writable folder; checked before any work is done,
    nothing is created.

    Raises :class:`LarConfigError` (exit 2, one line) naming ``option``.
    """
    out = Path(path)
    if out.exists():
        raise LarConfigError(f"{option} {out}: exists already; give a new folder name")
    _creatable(out, option)
    return out


def output_folder(path: str | Path, option: str = "--out") -> Path:
    """``path`` ready to hold output files (a report folder): an existing writable folder,
    or one that can be created; checked before any work is done, nothing is created.

    Raises :class:`LarConfigError` (exit 2, one line) naming ``option``.
    """
    out = Path(path)
    if out.exists():
        if not out.is_dir():
            raise LarConfigError(f"{option} {out}: is a file, expected a folder")
        if not _can_write_in(out):
            raise LarConfigError(f"{option} {out}: is not writable")
    else:
        _creatable(out, option)
    return out


def _fmt(v: object) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, list):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return str(v)


def emit(result: Mapping[str, object], as_json: bool) -> None:
    """Print a result as JSON (``--json``, with ``lar_sim_version``) or as aligned
    ``key: value`` lines."""
    from lar_sim_node.io.jsonable import to_jsonable, with_version

    data = to_jsonable(result)
    if as_json:
        assert isinstance(data, dict)
        print(json.dumps(with_version(data), indent=2))
        return
    assert isinstance(data, dict)
    width = max((len(k) for k in data), default=0)
    for k, v in data.items():
        print(f"{k:<{width}}  {_fmt(v)}")


class Progress:
    """A progress bar with ETA on stderr (:mod:`tqdm`), drawn only when
    :func:`progress_enabled` (a terminal, not ``-q``).

    Called as ``progress(done)`` or ``progress(done, total)`` with ``done`` in the units of
    ``total`` (simulated seconds for ``lar simulate`` and ``lar run``); the bar shows the
    simulated seconds, the real-time factor and the estimated time left.
    """

    def __init__(self, total: float, label: str = "", unit: str = "s", *,
                 min_interval: float = 0.2, show_rate: bool = True) -> None:
        self.total = max(float(total), 1e-12)
        self.show_rate = show_rate  # the real-time factor (simulated seconds only)
        self.label = label
        self.unit = unit
        self.min_interval = min_interval  # [s] between redraws
        self.enabled = progress_enabled()
        self._bar: Any = None
        self._t0 = time.perf_counter()

    def __call__(self, done: float, total: float | None = None) -> None:
        """Report ``done`` (of ``total``, default the constructor's)."""
        if total is not None:
            self.total = max(float(total), 1e-12)
        if not self.enabled:
            return
        if self._bar is None:
            from tqdm import tqdm

            tqdm.monitor_interval = 0  # no monitor thread
            self._bar = tqdm(total=self.total, desc=self.label, unit=f" {self.unit}",
                             file=sys.stderr, dynamic_ncols=True, leave=False,
                             mininterval=self.min_interval,
                             bar_format="{desc} {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f}"
                                        "{unit} [{elapsed}<{remaining}{postfix}]")
        elif self._bar.total != self.total:
            self._bar.total = self.total
        done = min(float(done), self.total)
        if self.show_rate:
            rtf = done / max(time.perf_counter() - self._t0, 1e-9)
            self._bar.set_postfix_str(f"{rtf:.1f}x real time", refresh=False)
        self._bar.update(done - self._bar.n)

    def close(self) -> None:
        """Remove the bar (the summary follows on stdout)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def bag_output(path: str | Path, option: str = "--record", *, overwrite: bool = False) -> Path:
    """``path`` ready for a new bag, checked before anything starts: as
    :func:`new_folder`, or with ``overwrite`` an existing *bag* folder that may be
    replaced (removed by :func:`replace_bag` just before the run). Exit 2 otherwise."""
    out = Path(path)
    if not (overwrite and out.exists()):
        if out.exists():
            raise LarConfigError(f"{option} {out}: exists already; give a new folder name "
                                 "or --overwrite")
        return new_folder(out, option)
    from lar_sim_node.io.run_folder import is_bag_folder

    if not out.is_dir() or not is_bag_folder(out):
        raise LarConfigError(f"{option} {out}: exists and is not a bag folder; "
                             "--overwrite replaces only bags")
    if not _can_write_in(out.parent):
        raise LarConfigError(f"{option} {out}: folder {out.parent} is not writable")
    return out


def replace_bag(path: str | Path, option: str = "--record") -> None:
    """Remove the bag folder ``path`` that ``--overwrite`` replaces (nothing if none)."""
    from lar_sim_node.io.run_folder import remove_bag_folder

    remove_bag_folder(path, option)


def new_output_file(path: str | Path, option: str = "--out", *, overwrite: bool = False) -> Path:
    """:func:`output_file`, and an existing file refused unless ``overwrite`` (exit 2)."""
    out = Path(path)
    if out.is_file() and not overwrite:
        raise LarConfigError(f"{option} {out}: exists already; give a new file name or "
                             "--overwrite")
    return output_file(out, option)
