"""A child tied to its parent (``die_with_parent``) ends when the parent is SIGKILLed."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lar_msgs.lifetime import PARENT_ENV

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="parent-death signal: Linux")

CHILD = """
import signal, sys, time
from lar_msgs.lifetime import die_with_parent
# a job started in the background by a script inherits SIGINT ignored; a node has a handler
signal.signal(signal.SIGINT, signal.default_int_handler)
die_with_parent(grace_s=float(sys.argv[2]))
if sys.argv[3] == "ignore":
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a node that does not stop by itself
open(sys.argv[1], "w").write("up")
time.sleep(600)
print("slept")
"""
MIDDLE = """
import os, subprocess, sys, time
env = dict(os.environ, LAR_PARENT_PID=str(os.getpid()))
p = subprocess.Popen([sys.executable, "-c", sys.argv[1], *sys.argv[2:]], env=env)
print(p.pid, flush=True)
time.sleep(600)
"""


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"


def _wait_gone(pid: int, timeout_s: float) -> float:
    t0 = time.perf_counter()
    while _alive(pid):
        if time.perf_counter() - t0 > timeout_s:
            os.kill(pid, signal.SIGKILL)
            raise AssertionError(f"child {pid} still alive {timeout_s} s after its parent")
        time.sleep(0.05)
    return time.perf_counter() - t0


@pytest.mark.parametrize(("mode", "limit_s"), [("stop", 2.0), ("ignore", 4.0)])
def test_child_dies_with_sigkilled_parent(tmp_path: Path, mode: str, limit_s: float) -> None:
    # "stop": the parent-death signal (SIGINT) ends it at once; "ignore": a child that
    # ignores SIGINT is ended by the watcher after its grace (1 s here)
    up = tmp_path / "up"
    middle = subprocess.Popen([sys.executable, "-c", MIDDLE, CHILD, str(up), "1.0", mode],
                              stdout=subprocess.PIPE, text=True)
    assert middle.stdout is not None
    child = int(middle.stdout.readline())
    try:
        t_end = time.perf_counter() + 30
        while not up.exists():
            assert time.perf_counter() < t_end, "child did not start"
            time.sleep(0.05)
        assert _alive(child)
        middle.kill()
        middle.wait(10)
        took = _wait_gone(child, limit_s)
        assert took < limit_s
        if mode == "ignore":
            assert took > 0.9  # ended by the watcher, after its grace
    finally:
        if _alive(child):
            os.kill(child, signal.SIGKILL)


def test_child_whose_launcher_died_before_it_started_ends_at_once(tmp_path: Path) -> None:
    # the race: the parent named in the environment is not this process's parent
    # any more (here: never was) -> the child stops before doing any work
    env = dict(os.environ, **{PARENT_ENV: str(os.getpid() + 1_000_000)})
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", CHILD, str(tmp_path / "up"), "5.0", "stop"],
                       env=env, capture_output=True, text=True, timeout=60, check=False)
    assert p.returncode != 0 and "slept" not in p.stdout
    assert time.perf_counter() - t0 < 30
    assert "KeyboardInterrupt" in p.stderr  # it stopped as on Ctrl-C


def test_without_a_named_parent_nothing_is_tied(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k != PARENT_ENV}
    code = "from lar_msgs.lifetime import die_with_parent; print(die_with_parent())"
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                       text=True, timeout=60, check=True)
    assert p.stdout.strip() == "False"
