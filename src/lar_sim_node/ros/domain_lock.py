"""Exclusive claim of a ROS domain by one graph on this machine (no rclpy here).

Two graphs on one ROS domain see each other's topics: their data merge and their
latched handshakes mix. Every launcher of a graph (``lar run`` and whatever calls
:func:`lar_sim_node.launch.run_graph`: studies, ``lar bench``) therefore holds an
advisory lock, :func:`fcntl.flock`, on ``domain-<id>.lock`` in a private folder of the
user (:func:`lock_dir`) for as long as its graph runs. The kernel drops the lock when
the process ends, however it ends (a SIGKILL included), so a stale file never blocks a
domain. The file holds the holder's pid, for the error message.

The lock is per user: another user's graph on the same machine is not seen here; the
launcher's probe for foreign nodes on the domain (:mod:`lar_sim_node.launch.handshake`)
catches it, and any ROS process that is no ``lar`` graph.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from pathlib import Path

from lar_msgs.errors import UserError
from lar_sim_node.errors import LarError

__all__ = ["DomainLock", "DomainTakenError", "claim_domain", "holder", "lock_dir",
           "try_claim"]


class DomainTakenError(LarError, UserError, RuntimeError):
    """The ROS domain asked for is in use by another graph (or a foreign ROS node)."""


def lock_dir() -> Path:
    """The folder of the domain locks: ``$XDG_RUNTIME_DIR/lar`` when that is a folder of
    ours, else ``<tempdir>/lar-<uid>``; created with mode 0700. A folder of that name that
    belongs to another user or is open to others is refused (someone could hold or fake
    our locks)."""
    base = os.environ.get("XDG_RUNTIME_DIR", "")
    if base and Path(base).is_dir() and os.access(base, os.W_OK):
        path = Path(base) / "lar"
    else:
        path = Path(tempfile.gettempdir()) / f"lar-{os.getuid()}"
    path.mkdir(mode=0o700, exist_ok=True)
    st = path.lstat()
    if not stat.S_ISDIR(st.st_mode) or st.st_uid != os.getuid() or st.st_mode & 0o077:
        raise DomainTakenError(f"domain lock folder {path} is not a private folder of this "
                               "user (mode 0700); remove it or fix its mode")
    return path


class DomainLock:
    """A held claim of one domain; :meth:`release` (or process exit) gives it up."""

    def __init__(self, domain: int, fd: int, path: Path) -> None:
        self.domain, self._fd, self.path = domain, fd, path

    @property
    def held(self) -> bool:
        """True until :meth:`release`."""
        return self._fd >= 0

    def release(self) -> None:
        """Give the domain up (idempotent)."""
        if self._fd >= 0:
            import fcntl

            with contextlib.suppress(OSError):
                os.ftruncate(self._fd, 0)
                fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = -1

    def __enter__(self) -> DomainLock:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def _path(domain: int) -> Path:
    return lock_dir() / f"domain-{int(domain)}.lock"


def try_claim(domain: int) -> DomainLock | None:
    """Claim ``domain`` if no other process holds it; None when one does."""
    import fcntl

    path = _path(domain)
    fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o600)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        return None
    except BaseException:
        os.close(fd)
        raise
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
    return DomainLock(int(domain), fd, path)


def holder(domain: int) -> int | None:
    """Pid of the process that holds ``domain``'s lock, as its file says (None when the
    file names no live process). Reads without locking: a look never blocks a claim."""
    try:
        text = _path(domain).read_text(errors="replace").strip()
    except OSError:
        return None
    if not text.isdigit():
        return None
    pid = int(text)
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return None
    except PermissionError:
        pass
    return pid


def claim_domain(domain: int) -> DomainLock:
    """Claim ``domain`` or raise :class:`DomainTakenError` naming the holder's pid."""
    lock = try_claim(domain)
    if lock is None:
        pid = holder(domain)
        who = f"pid {pid}" if pid else "another process"
        raise DomainTakenError(f"ROS domain {domain} is in use by another graph ({who}); "
                               "pick another --domain-id or leave it out for a free one")
    return lock
