"""A numba cache directory keyed by the source of every compiled file a kernel inlines.

numba's ``cache=True`` invalidates a cached function only when *its own* source file
changes; a caller in ``kernel.py`` keeps the old inlined copy of a callee from
``aerostat_kernel.py`` or ``lar_wind/kernel.py`` after that file is edited or upgraded.
:func:`keyed_cache_dir` hashes all the files a kernel depends on into the cache path, so
any change to any of them starts a fresh cache (compiled once, ~20 s, then loaded).

The base directory is ``$LAR_NUMBA_CACHE`` or ``$NUMBA_CACHE_DIR`` or
``~/.cache/lar-sim/numba``.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections.abc import Iterable
from pathlib import Path

import numba

__all__ = ["keyed_cache_dir", "pop_cache_dir", "push_cache_dir"]

_stack: list[str] = []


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
    _stack.append(numba.config.CACHE_DIR)
    numba.config.CACHE_DIR = keyed_cache_dir(files)


def pop_cache_dir() -> None:
    """Restore the cache directory in force before :func:`push_cache_dir`."""
    numba.config.CACHE_DIR = _stack.pop()
