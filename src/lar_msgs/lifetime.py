"""A node process ends with the launcher that started it, however the launcher ends.

The launcher puts its pid into the child's environment as ``LAR_PARENT_PID``
(:data:`PARENT_ENV`). :func:`die_with_parent`, called first thing in a node's ``main``
(:func:`lar_msgs.ros.node.run_node` does), then

1. asks Linux for a parent-death signal (``prctl(PR_SET_PDEATHSIG, SIGINT)``): when the
   launcher dies — even by SIGKILL, which it cannot handle — the kernel sends the node
   SIGINT, and the node stops as on Ctrl-C (the plant saves its histories, the recorder
   finalises its bag);
2. closes the race of a launcher that died between ``fork`` and the ``prctl`` call: if
   the parent is not the launcher any more (``getppid()`` changed), the node sends itself
   the same signal;
3. starts a daemon thread that checks ``getppid()`` every 0.5 s and, once the launcher is
   gone, ends the process after :data:`ORPHAN_GRACE_S` if the signal did not (a node
   stuck somewhere, or a system without ``prctl``).

No rclpy here: the module is plain standard library (ctypes for ``prctl``).
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import time

__all__ = ["ORPHAN_GRACE_S", "PARENT_ENV", "die_with_parent", "parent_env"]

#: Environment variable with the launcher's pid.
PARENT_ENV = "LAR_PARENT_PID"
#: Wall seconds an orphaned node has to stop by itself before it is ended [s].
ORPHAN_GRACE_S = 8.0
_PR_SET_PDEATHSIG = 1
_started = False


def parent_env() -> dict[str, str]:
    """The environment entry that ties a child to this process (the launcher)."""
    return {PARENT_ENV: str(os.getpid())}


def _set_pdeathsig(sig: int) -> bool:
    """``prctl(PR_SET_PDEATHSIG, sig)``; False where it is not available."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        return int(libc.prctl(_PR_SET_PDEATHSIG, int(sig), 0, 0, 0)) == 0
    except (OSError, AttributeError):
        return False


def _watch(parent: int, sig: int, grace_s: float, signalled: bool) -> None:
    """Daemon thread: once the parent is gone, signal this process (unless the kernel
    did: a second signal would interrupt the clean stop), then end it."""
    while os.getppid() == parent:
        time.sleep(0.5)
    if not signalled:
        with contextlib.suppress(OSError):
            os.kill(os.getpid(), sig)
    time.sleep(grace_s)
    os._exit(128 + int(sig))


def die_with_parent(sig: int = signal.SIGINT, *, grace_s: float = ORPHAN_GRACE_S) -> bool:
    """Tie this process to the launcher named by ``LAR_PARENT_PID`` (see module docstring).

    Returns True when a launcher is named (a node started by hand is left alone). Called
    once per process; later calls do nothing.
    """
    global _started
    raw = os.environ.get(PARENT_ENV, "")
    if _started or not raw.isdigit():
        return False
    _started = True
    parent = int(raw)
    kernel = _set_pdeathsig(sig)
    orphan = os.getppid() != parent  # the launcher died before the prctl call
    threading.Thread(target=_watch, args=(parent, sig, grace_s, kernel or orphan),
                     daemon=True, name="lar-parent-watch").start()
    if orphan:
        os.kill(os.getpid(), sig)
    return True
