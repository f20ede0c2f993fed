"""Realtime set-up of a graph process: SCHED_FIFO and pinning where permitted, a clean
fallback where not, and a deadline wait that never returns early."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pytest

from lar_sim_node.sim.realtime import SPIN_MARGIN_S, setup_realtime, wait_until

PROBE = ("import json, os, sys, threading, time\n"
         "from lar_sim_node.sim.realtime import setup_realtime\n"
         "if sys.argv[2] == 'drop' and os.geteuid() == 0: os.setuid(65534)\n"
         "other = threading.Thread(target=time.sleep, args=(2.0,), daemon=True)\n"
         "other.start()  # stands for the middleware's threads, started with the node\n"
         "rt = setup_realtime(int(sys.argv[1]), cpu=-1)\n"
         "print(json.dumps({**rt.as_dict(), 'os_policy': os.sched_getscheduler(0),\n"
         "                  'other_policy': os.sched_getscheduler(other.native_id),\n"
         "                  'os_cpus': sorted(os.sched_getaffinity(0))}))\n")


def _probe(priority: int, who: str) -> dict:
    """``setup_realtime`` in a child process (it changes the process it runs in)."""
    out = subprocess.run([sys.executable, "-c", PROBE, str(priority), who], check=True,
                         capture_output=True, text=True, env=os.environ)
    return json.loads(out.stdout)


def test_fifo_and_pinning_where_permitted_else_one_notice() -> None:
    got = _probe(20, "as-is")
    if got["scheduler"] == "SCHED_FIFO":  # root or CAP_SYS_NICE: what the OS says it did
        assert got["os_policy"] == got["other_policy"] == os.SCHED_FIFO
        assert got["priority"] == 20
        assert got["notice"] is None
        if len(os.sched_getaffinity(0)) > 1:
            assert got["os_cpus"] == got["cpus"] == [max(os.sched_getaffinity(0))]
    else:  # a user machine: default scheduler, unpinned, one line saying why
        assert got["os_policy"] == os.SCHED_OTHER and "not permitted" in got["notice"]
        assert got["os_cpus"] == sorted(os.sched_getaffinity(0))


@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to drop to an unprivileged user")
def test_unprivileged_user_falls_back_with_a_notice() -> None:
    got = _probe(20, "drop")
    assert got["scheduler"] == "default" and got["priority"] == 0
    assert got["os_policy"] == got["other_policy"] == os.SCHED_OTHER
    assert got["notice"].startswith("SCHED_FIFO 20 not permitted")
    assert got["os_cpus"] == sorted(os.sched_getaffinity(0))  # not pinned without FIFO


def test_priority_zero_changes_nothing() -> None:
    rt = setup_realtime(0, cpu=-1)
    assert (rt.scheduler, rt.priority, rt.notice) == ("default", 0, None)
    assert os.sched_getscheduler(0) == os.SCHED_OTHER


def test_wait_sleeps_short_of_the_deadline_then_spins() -> None:
    asked: list[float] = []
    t_wall = time.perf_counter() + 0.02
    wait_until(t_wall, lambda s: (asked.append(s), time.sleep(s / 2)))
    assert time.perf_counter() >= t_wall  # never early
    assert asked and all(s > 0 for s in asked)
    # no sleep was asked to end within the spin margin of the deadline
    assert max(asked) <= 0.02 - SPIN_MARGIN_S + 1e-9
