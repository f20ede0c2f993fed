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

One graph over several hosts (``lar run --nodes ... --graph-id ID``) may have two or more
of its hosts on one machine (network namespaces share the file system). The lock is
therefore keyed by domain *and graph id*: the leading host of a graph (``--lead``, and
every single-host run) holds ``domain-<id>.lock`` exclusively, its file naming pid and graph id
(:func:`try_claim`); a follower host holds a *shared* lock on ``domain-<id>@<graph
id>.lock`` (:func:`join_domain`). Each side takes its own lock first and then looks at the
other's: a leading host refuses a domain whose follower locks of another graph id are
held, a follower one whose leader's lock is held under another graph id. Whichever comes second sees
the first, so a second, different graph on the domain is still refused.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from pathlib import Path

from lar_msgs.errors import UserError
from lar_sim_node.errors import LarError

__all__ = ["DomainLock", "DomainTakenError", "claim_domain", "holder", "join_domain",
           "lock_dir", "try_claim"]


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

    def __init__(self, domain: int, fd: int, path: Path, shared: bool = False) -> None:
        self.domain, self._fd, self.path, self.shared = domain, fd, path, shared

    @property
    def held(self) -> bool:
        """True until :meth:`release`."""
        return self._fd >= 0

    def release(self) -> None:
        """Give the domain up (idempotent)."""
        if self._fd >= 0:
            import fcntl

            with contextlib.suppress(OSError):
                if not self.shared:  # a shared file names the other followers too
                    os.ftruncate(self._fd, 0)
                fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = -1

    def __enter__(self) -> DomainLock:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def _path(domain: int, graph_id: str = "") -> Path:
    tail = f"@{graph_id}" if graph_id else ""
    return lock_dir() / f"domain-{int(domain)}{tail}.lock"


def _held(path: Path) -> bool:
    """True when some process holds a lock on ``path`` (a look: taken and given back)."""
    import fcntl

    try:
        fd = os.open(path, os.O_RDWR | os.O_CLOEXEC)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(fd)  # closing drops a lock we took
    return False


def _lead_file(domain: int) -> tuple[int | None, str]:
    """``(pid, graph id)`` named in the leading host's lock file of ``domain`` (no lock
    taken)."""
    try:
        words = _path(domain).read_text(errors="replace").split()
    except OSError:
        return None, ""
    pid = int(words[0]) if words and words[0].isdigit() else None
    return pid, words[1] if len(words) > 1 else ""


def _other_followers(domain: int, graph_id: str) -> list[str]:
    """Graph ids (not ``graph_id``) whose follower lock on ``domain`` is held."""
    prefix = f"domain-{int(domain)}@"
    return sorted(p.name[len(prefix):-len(".lock")]
                  for p in lock_dir().glob(f"{prefix}*.lock")
                  if p.name[len(prefix):-len(".lock")] != graph_id and _held(p))


def try_claim(domain: int, graph_id: str = "") -> DomainLock | None:
    """Claim ``domain`` for the leading host of graph ``graph_id`` (or a single-host graph) if no
    other process holds it and no follower host of another graph id is on it; None
    otherwise."""
    import fcntl
    import time

    path = _path(domain)
    fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o600)
    for attempt in range(3):  # a follower's look (:func:`_held`) holds it for microseconds
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            break
        except BlockingIOError:
            if attempt == 2:
                os.close(fd)
                return None
            time.sleep(0.01)
        except BaseException:
            os.close(fd)
            raise
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"{os.getpid()} {graph_id}\n".encode(), 0)
    lock = DomainLock(int(domain), fd, path)
    try:
        others = _other_followers(domain, graph_id)
    except BaseException:
        lock.release()
        raise
    if others:
        lock.release()
        return None
    return lock


def holder(domain: int) -> int | None:
    """Pid of the process that holds ``domain``'s lock, as its file says (None when the
    file names no live process). Reads without locking: a look never blocks a claim."""
    pid, _gid = _lead_file(domain)
    if pid is None:
        return None
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return None
    except PermissionError:
        pass
    return pid


def claim_domain(domain: int, graph_id: str = "") -> DomainLock:
    """Claim ``domain`` as the leading host or raise :class:`DomainTakenError` naming the holder."""
    lock = try_claim(domain, graph_id)
    if lock is None:
        pid, gid = holder(domain), _lead_file(domain)[1]
        if pid is None and (others := _other_followers(domain, graph_id)):
            who = f"(hosts of graph {others[0]} on this machine)"
        else:
            who = f"({f'pid {pid}' if pid else 'another process'})" \
                + (f", graph id {gid}" if gid else "")
        raise DomainTakenError(f"ROS domain {domain} is in use by another graph {who}; "
                               "pick another --domain-id or leave it out for a free one")
    return lock


def join_domain(domain: int, graph_id: str) -> DomainLock:
    """Join ``domain`` as a follower host of graph ``graph_id``: a shared lock that the
    graph's other hosts on this machine share; :class:`DomainTakenError` when the leading
    host's lock of ``domain`` is held under another graph id (or none)."""
    import fcntl

    path = _path(domain, graph_id)
    fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_APPEND | os.O_CLOEXEC, 0o600)
    try:
        fcntl.flock(fd, fcntl.LOCK_SH)  # the leading host's look holds it for µs
        os.write(fd, f"{os.getpid()}\n".encode())
    except BaseException:
        os.close(fd)
        raise
    lock = DomainLock(int(domain), fd, path, shared=True)
    if _held(_path(domain)):
        pid, gid = _lead_file(domain)
        if gid != graph_id:
            lock.release()
            raise DomainTakenError(
                f"ROS domain {domain} is in use by another graph (pid {pid or '?'}, "
                f"graph {gid or 'without id'}), not graph {graph_id}; pick another "
                "--domain-id")
    return lock
