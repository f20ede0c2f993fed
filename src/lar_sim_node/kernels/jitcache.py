"""A numba cache directory keyed by the source of every compiled file a kernel inlines.

numba's ``cache=True`` invalidates a cached function only when *its own* source file
changes; a caller in ``kernel.py`` keeps the old inlined copy of a callee from
``aerostat_kernel.py`` or ``lar_wind/kernel.py`` after that file is edited or upgraded.
:func:`keyed_cache_dir` hashes all the files a kernel depends on into the cache path, so
any change to any of them starts a fresh cache (compiled once, ~20 s, then loaded).

The base directory is ``$LAR_NUMBA_CACHE`` or ``$NUMBA_CACHE_DIR`` or
``~/.cache/lar-sim/numba``. numba loads pickles from its cache, so a directory another
user can write into would let that user run code in ``lar``: the keyed directory is made
mode 0700 and used only when it and the base are directories (not symlinks) owned by
this user that nobody else can write (:func:`private_dir`). If the base cannot be made
(a read-only home) or fails that check, the cache goes to a per-user private folder in
the temporary directory (``lar-sim-numba-<uid>``, same check); failing that too, to a
fresh folder of this process only (compiled every run, deleted at exit), with a one-line
warning naming the reason. When a keyed directory holds no compiled index yet (a cold
cache: first run after an install or an edit), :func:`push_cache_dir` logs one INFO line
before numba compiles, so that the user of ``lar`` knows why the first run waits.
"""

from __future__ import annotations

import atexit
import hashlib
import logging
import os
import shutil
import stat
import sys
import tempfile
from collections.abc import Iterable
from pathlib import Path

import numba

__all__ = ["is_cold", "keyed_cache_dir", "pop_cache_dir", "private_dir", "push_cache_dir"]

_stack: list[str] = []
_told = False  # the cold-cache notice is given once per process
_process_cache: str | None = None  # the folder of this process when no cache is safe

logger = logging.getLogger(__name__)


def is_cold(cache_dir: str | Path) -> bool:
    """True when ``cache_dir`` holds no numba index file (``*.nbi``): nothing compiled yet."""
    return not any(Path(cache_dir).rglob("*.nbi"))


def private_dir(path: Path) -> str | None:
    """Why ``path`` is not a safe cache directory (None when it is): it must be a real
    directory (no symlink) owned by this user and writable by nobody else."""
    try:
        st = path.lstat()
    except OSError as exc:
        return f"{path}: {exc.strerror or exc}"
    if stat.S_ISLNK(st.st_mode) or not stat.S_ISDIR(st.st_mode):
        return f"{path} is not a directory (a symlink or a file)"
    if st.st_uid != os.geteuid():
        return f"{path} is owned by uid {st.st_uid}, not by this user ({os.geteuid()})"
    if st.st_mode & 0o022:
        return f"{path} is writable by other users (mode {stat.S_IMODE(st.st_mode):o})"
    return None


def _make_private(path: Path, base: Path) -> str | None:
    """Create ``path`` (mode 0700) under ``base``; why it cannot be used, or None."""
    try:
        base.mkdir(mode=0o700, parents=True, exist_ok=True)
        if (why := private_dir(base)) is not None:
            return why  # nothing is written into a folder others can write
        path.mkdir(mode=0o700, exist_ok=True)
        if path.lstat().st_uid == os.geteuid() and not path.is_symlink():
            path.chmod(0o700)  # an older cache made with the umask's mode
    except OSError as exc:
        return f"{path}: {exc.strerror or exc}"
    return private_dir(path)


def _process_dir() -> str:
    """A fresh private folder of this process (deleted at exit): caching off across runs."""
    path = tempfile.mkdtemp(prefix="lar-sim-numba-")  # mode 0700, unpredictable name
    atexit.register(shutil.rmtree, path, True)
    return path


def keyed_cache_dir(files: Iterable[str | Path]) -> str:
    """Cache directory for kernels compiled from ``files`` (their contents hashed); a
    private one (see the module docstring)."""
    h = hashlib.sha256()
    for f in sorted(str(Path(p).resolve()) for p in files):
        h.update(f.encode())
        h.update(Path(f).read_bytes())
    h.update(numba.__version__.encode())
    key = h.hexdigest()[:16]
    base = Path(os.environ.get("LAR_NUMBA_CACHE") or os.environ.get("NUMBA_CACHE_DIR")
                or str(Path.home() / ".cache" / "lar-sim" / "numba"))
    why = _make_private(base / key, base)
    if why is None:
        return str(base / key)
    tmp = Path(tempfile.gettempdir()) / f"lar-sim-numba-{os.geteuid()}"
    why_tmp = _make_private(tmp / key, tmp)
    if why_tmp is None:
        logger.info("lar: numba cache in %s (%s)", tmp, why)
        return str(tmp / key)
    global _process_cache
    if _process_cache is None:
        _process_cache = _process_dir()
        logger.warning("lar: numba cache off for this process (%s; %s): the kernels are "
                       "compiled on every run", why, why_tmp)
    path = Path(_process_cache) / key
    path.mkdir(mode=0o700, exist_ok=True)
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
