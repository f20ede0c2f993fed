"""A numba cache directory keyed by the source of every compiled file a kernel inlines.

numba's ``cache=True`` invalidates a cached function only when *its own* source file
changes; a caller in ``kernel.py`` keeps the old inlined copy of a callee from
``aerostat_kernel.py`` or ``lar_wind/kernel.py`` after that file is edited or upgraded.
:func:`keyed_cache_dir` hashes all the files a kernel depends on into the cache path, so
any change to any of them starts a fresh cache (compiled once, ~20 s, then loaded).

The base directory is ``$LAR_NUMBA_CACHE`` or ``$NUMBA_CACHE_DIR`` or
``~/.cache/lar-sim/numba``. When a keyed directory holds no compiled index yet (a cold
cache: first run after an install or an edit), :func:`push_cache_dir` logs one INFO line
before numba compiles, so that the user of ``lar`` knows why the first run waits.
"""

from __future__ import annotations

import hashlib
import logging
import os
import sys
import tempfile
from collections.abc import Iterable
from pathlib import Path

import numba

__all__ = ["is_cold", "keyed_cache_dir", "pop_cache_dir", "push_cache_dir"]

_stack: list[str] = []
_told = False  # the cold-cache notice is given once per process

logger = logging.getLogger(__name__)


def is_cold(cache_dir: str | Path) -> bool:
    """True when ``cache_dir`` holds no numba index file (``*.nbi``): nothing compiled yet."""
    return not any(Path(cache_dir).rglob("*.nbi"))


def keyed_cache_dir(files: Iterable[str | Path]) -> str:
    """Cache directory for kernels compiled from ``files`` (their contents hashed)."""
    h = hashlib.sha256()
    for f in sorted(str(Path(p).resolve()) for p in files):
        h.update(f.encode())
        h.update(Path(f).read_bytes())
    h.update(numba.__version__.encode())
    base = (os.environ.get("LAR_NUMBA_CACHE") or os.environ.get("NUMBA_CACHE_DIR")
            or str(Path.home() / ".cache" / "lar-sim" / "numba"))
    path = Path(base) / h.hexdigest()[:16]
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:  # e.g. a read-only home: fall back to the temporary directory
        path = Path(tempfile.gettempdir()) / "lar-sim-numba" / h.hexdigest()[:16]
        path.mkdir(parents=True, exist_ok=True)
    return str(path)


def push_cache_dir(files: Iterable[str | Path]) -> None:
    """Use the keyed directory for the ``@njit(cache=True)`` decorations that follow
    (numba picks the cache location when a function is decorated)."""
    global _told
    _stack.append(numba.config.CACHE_DIR)
    numba.config.CACHE_DIR = keyed_cache_dir(files)
    # for a person waiting at a terminal; a log or a test's captured stderr keeps its
    # one-line errors whatever the state of the cache
    if not _told and sys.stderr.isatty() and is_cold(numba.config.CACHE_DIR):
        _told = True
        logger.info("lar: compiling the numba kernels (first run after an install or an "
                    "edit; cached in %s for later runs)",
                    Path(numba.config.CACHE_DIR).parent)


def pop_cache_dir() -> None:
    """Restore the cache directory in force before :func:`push_cache_dir`."""
    numba.config.CACHE_DIR = _stack.pop()
