"""The exclusive per-domain lock of a graph (lar_sim_node.ros.domain_lock)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lar_sim_node.ros import domain_lock as dl
from lar_sim_node.ros.env import fresh_domain_id


@pytest.fixture(autouse=True)
def _private_runtime_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    run = tmp_path / "xdg"
    run.mkdir(mode=0o700)
    monkeypatch.setenv("XDG_RUNTIME_DIR", str(run))
    return run


def _holder_process(domain: int) -> subprocess.Popen[str]:
    """A process that claims ``domain`` and sleeps (prints 'held' once it holds it)."""
    code = ("import sys, time; from lar_sim_node.ros.domain_lock import claim_domain; "
            f"lock = claim_domain({domain}); print('held', flush=True); time.sleep(600)")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                            env=dict(os.environ))
    assert proc.stdout is not None and proc.stdout.readline().strip() == "held"
    return proc


def test_lock_folder_is_private(_private_runtime_dir: Path) -> None:
    path = dl.lock_dir()
    assert path == _private_runtime_dir / "lar"
    assert path.stat().st_mode & 0o777 == 0o700


def test_open_lock_folder_is_refused(_private_runtime_dir: Path) -> None:
    (_private_runtime_dir / "lar").mkdir(mode=0o777)
    os.chmod(_private_runtime_dir / "lar", 0o777)
    with pytest.raises(dl.DomainTakenError, match="not a private folder"):
        dl.lock_dir()


def test_claim_is_exclusive_and_names_the_holder() -> None:
    proc = _holder_process(42)
    try:
        assert dl.holder(42) == proc.pid
        assert dl.try_claim(42) is None
        with pytest.raises(dl.DomainTakenError,
                           match=rf"^ROS domain 42 is in use by another graph \(pid {proc.pid}\)"):
            dl.claim_domain(42)
        other = dl.claim_domain(43)  # another domain is free
        assert other.held and dl.holder(43) == os.getpid()
        other.release()
        assert not other.held and dl.holder(43) is None
    finally:
        proc.kill()
        proc.wait()


def test_a_killed_holder_frees_the_domain() -> None:
    proc = _holder_process(44)
    os.kill(proc.pid, signal.SIGKILL)  # no cleanup: the kernel drops the flock
    proc.wait()
    lock = dl.try_claim(44)
    assert lock is not None and dl.holder(44) == os.getpid()
    lock.release()


def test_same_process_second_claim_is_refused() -> None:
    with dl.claim_domain(45) as lock:
        assert lock.held
        assert dl.try_claim(45) is None  # one graph per domain, even in one process
    assert dl.try_claim(45) is not None


def test_fresh_domain_skips_held_domains() -> None:
    held = [dl.claim_domain(d) for d in range(1, 101)]  # all but 101
    try:
        t0 = time.perf_counter()
        assert fresh_domain_id() == 101
        assert time.perf_counter() - t0 < 2.0
    finally:
        for lock in held:
            lock.release()


def _follower_process(domain: int, graph_id: str) -> subprocess.Popen[str]:
    """A process that joins ``domain`` as a follower host of ``graph_id`` and sleeps."""
    code = ("import time; from lar_sim_node.ros.domain_lock import join_domain; "
            f"lock = join_domain({domain}, {graph_id!r}); print('held', flush=True); "
            "time.sleep(600)")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                            env=dict(os.environ))
    assert proc.stdout is not None and proc.stdout.readline().strip() == "held"
    return proc


def test_hosts_of_one_graph_share_a_domain_and_another_graph_is_refused() -> None:
    follower = _follower_process(46, "ga")  # a follower host of graph ga on this machine
    try:
        with pytest.raises(dl.DomainTakenError, match=r"in use by another graph \(hosts of "
                                                      r"graph ga on this machine\)"):
            dl.claim_domain(46, "gb")  # the lead of another graph
        with pytest.raises(dl.DomainTakenError, match="in use by another graph"):
            dl.claim_domain(46)  # a single-host graph
        lead = dl.claim_domain(46, "ga")  # graph ga's lead joins its follower
        second = dl.join_domain(46, "ga")  # a second follower host of ga
        with pytest.raises(dl.DomainTakenError,
                           match=rf"pid {os.getpid()}, graph ga\), not graph gb"):
            dl.join_domain(46, "gb")  # a follower of another graph: refused
        second.release()
        lead.release()
    finally:
        follower.kill()
        follower.wait()
    assert dl.claim_domain(46, "gb").held  # both gone: the domain is free again


def test_a_follower_alone_leaves_the_lead_lock_free() -> None:
    with dl.join_domain(47, "ga") as lock:
        assert lock.held and dl.holder(47) is None
    with dl.claim_domain(47, "gb"):
        pass
