"""Helpers shared by the CLI subcommands: JSON output, progress bar, number formatting, and
the stderr handler that shows the library's progress log lines to the user."""

from __future__ import annotations

import json
import logging
import sys
import time
from collections.abc import Mapping
from pathlib import Path

from lar_sim_node.errors import LarConfigError
from lar_sim_node.io.jsonable import to_jsonable, with_version

__all__ = ["Progress", "configure_logging", "emit", "output_file"]


def configure_logging(level: int = logging.INFO) -> None:
    """Show the log lines of ``lar_sim_node`` (e.g. "lar: designing lqg gains ...") on stderr.

    The library logs through :mod:`logging` and never prints; the ``lar`` command adds one
    handler that writes each message as it is, on its own line. Idempotent.
    """
    root = logging.getLogger("lar_sim_node")
    if not any(isinstance(h, _StderrHandler) for h in root.handlers):
        handler = _StderrHandler()
        handler.setFormatter(logging.Formatter("%(message)s"))
        root.addHandler(handler)
    root.setLevel(level)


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
    import os

    if not os.access(out.parent, os.W_OK):
        raise LarConfigError(f"{option} {out}: folder {out.parent} is not writable")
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
    """A one-line progress bar on stderr, drawn only when stderr is a terminal."""

    def __init__(self, total: float, label: str = "") -> None:
        self.total = max(float(total), 1e-12)
        self.label = label
        self.enabled = sys.stderr.isatty()
        self._last = 0.0
        self._t0 = time.perf_counter()

    def __call__(self, done: float, total: float | None = None) -> None:
        """Report ``done`` seconds simulated (of ``total``, default the constructor's)."""
        if total is not None:
            self.total = max(float(total), 1e-12)
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self._last < 0.1 and done < self.total:
            return
        self._last = now
        frac = min(done / self.total, 1.0)
        bar = "#" * int(30 * frac)
        rtf = done / max(now - self._t0, 1e-9)
        sys.stderr.write(f"\r{self.label} [{bar:<30}] {100 * frac:5.1f}%  {rtf:6.1f}x real time")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()
