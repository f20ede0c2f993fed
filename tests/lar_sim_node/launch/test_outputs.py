"""Safe outputs of the main job: it runs again and again, each run in a folder of its own
with its bag in sim time; taken or unwritable outputs are refused before anything starts;
a reused run folder never reports an earlier run; a node's reason for dying reaches the
terminal. Real processes (the main job's script, ``lar run``, the recorder node)."""

from __future__ import annotations

import os
import re
import shutil
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lar_sim_node.ros.env import fresh_domain_id, graph_env
from lar_sim_node.sim.chunks import has_histories, load_histories

pytestmark = pytest.mark.ros

REPO = Path(__file__).resolve().parents[3]
LAR = [sys.executable, "-m", "lar_sim_node.cli"]
DOMAIN = int(os.environ.get("LAR_TEST_DOMAIN_ID") or fresh_domain_id())


def _env() -> dict[str, str]:
    env = graph_env(DOMAIN)
    env["PYTHONPATH"] = str(REPO / "src")
    return env


def _lar(*args: str, cwd: Path, timeout: float = 240) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*LAR, *args], capture_output=True, text=True, cwd=cwd, env=_env(),
                          timeout=timeout, check=False)


def _checkout(tmp: Path) -> Path:
    """A copy of the repository's scripts whose ``.venv`` runs this interpreter and this
    source tree (``setup.sh``'s pip steps do nothing), to run the main job as it is."""
    root = tmp / "checkout"
    shutil.copytree(REPO / "scripts", root / "scripts")
    bin_ = root / ".venv" / "bin"
    bin_.mkdir(parents=True)
    py = bin_ / "python"
    py.write_text(f'#!/bin/sh\nif [ "$1" = "-m" ] && [ "$2" = "pip" ]; then exit 0; fi\n'
                  f'exec {sys.executable} "$@"\n')
    lar = bin_ / "lar"
    lar.write_text(f"#!/bin/sh\nexec {sys.executable} -m lar_sim_node.cli \"$@\"\n")
    for f in (py, lar):
        f.chmod(f.stat().st_mode | stat.S_IXUSR)
    return root


@pytest.fixture(scope="module")
def main_job_twice(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    """``bash scripts/run_default.sh --duration 2`` twice in a row: the two run folders."""
    root = _checkout(tmp_path_factory.mktemp("job"))
    for _ in range(2):
        r = subprocess.run(["bash", "scripts/run_default.sh", "--duration", "2",
                            "--domain-id", str(DOMAIN), "--no-plot"], cwd=root, env=_env(),
                           capture_output=True, text=True, timeout=400, check=False)
        assert r.returncode == 0, r.stderr[-2000:]
    runs = sorted((root / "runs").iterdir())
    assert len(runs) == 2
    return runs


def test_main_job_runs_twice_each_in_its_own_folder_with_a_sim_time_bag(
        main_job_twice: list[Path]) -> None:
    from lar_sim_node.io.bag import bag_info, check_mcap

    for run in main_job_twice:
        assert run.name.startswith("default-") and has_histories(run)
        info = bag_info(run / "bag")
        assert info.start_ns < 10**9 and 1.9 < info.duration_s < 2.5  # sim time, not epoch
        assert check_mcap(run / "bag" / "bag.mcap").ok


def test_flipped_bytes_in_a_recorded_bag_are_named(main_job_twice: list[Path],
                                                   tmp_path: Path) -> None:
    from mcap.reader import make_reader

    bag = tmp_path / "bag"
    shutil.copytree(main_job_twice[0] / "bag", bag)
    sfile = bag / "bag.mcap"
    with sfile.open("rb") as fh:
        summary = make_reader(fh).get_summary()
    assert summary is not None
    i, ci = max(enumerate(summary.chunk_indexes), key=lambda x: x[1].compressed_size)
    data = bytearray(sfile.read_bytes())
    at = ci.chunk_start_offset + 9 + 40 + len(ci.compression) + ci.compressed_size // 2 - 32
    data[at : at + 64] = bytes(b ^ 0xFF for b in data[at : at + 64])
    sfile.write_bytes(bytes(data))
    r = _lar("bag", "info", "--check", str(bag), cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    t0, t1 = ci.message_start_time * 1e-9, ci.message_end_time * 1e-9
    assert f"chunk {i} at byte {ci.chunk_start_offset}, t {t0:.3f}-{t1:.3f} s, /" in r.stderr
    r = _lar("bag", "repair", str(bag), cwd=tmp_path)
    assert r.returncode == 1 and "healthy" not in r.stdout and f"chunk {i}" in r.stdout


def test_taken_or_unwritable_outputs_are_refused_before_anything_starts(
        main_job_twice: list[Path], tmp_path: Path) -> None:
    taken = main_job_twice[0] / "bag"
    cases = [
        (["run", "symmetric", "--record", str(taken)], "exists already"),
        (["run", "symmetric", "--run-dir", str(main_job_twice[0]), "--record"],
         "exists already"),
        (["run", "symmetric", "--record", "/proc/lar/bag"], "not writable"),
        (["run", "symmetric", "--run-dir", str(REPO / "README.md")], "is a file"),
        (["run", "symmetric", "--record", str(main_job_twice[0]), "--overwrite"],
         "not a bag folder"),
        (["simulate", "calm", "--duration", "1", "--out", str(REPO / "README.md")],
         "exists already"),
        (["simulate", "calm", "--duration", "1", "--record", str(taken)], "exists already"),
    ]
    for argv, why in cases:
        t0 = time.monotonic()
        r = _lar(*argv, cwd=tmp_path)
        assert r.returncode == 2, (argv, r.stderr)
        assert why in r.stderr and r.stderr.count("\n") == 1, (argv, r.stderr)
        assert time.monotonic() - t0 < 30  # refused up front, not after a run
    assert (taken / "bag.mcap").is_file()  # nothing replaced
    for argv in (["run", "calm", "--duration", "1"], ["simulate", "calm", "--duration", "1"]):
        r = _lar(*argv, cwd=Path("/proc"))  # the default run folder cannot be made here
        assert r.returncode == 2 and "run folder" in r.stderr, (argv, r.stderr)


def test_reused_run_dir_never_reports_the_earlier_run(main_job_twice: list[Path]) -> None:
    """The plant of a second run in the same folder is killed before it wrote anything:
    its summary never shows the first run's results (they are cleared at the start: the
    folder holds only what the second run's plant wrote before it died), exit 1."""
    run = main_job_twice[1]
    assert has_histories(run)
    # 600 s: long enough to be still running when the plant is killed (lockstep runs at
    # about 25x real time on a quiet machine, so 60 s could be over before the kill)
    proc = subprocess.Popen([*LAR, "run", "symmetric", "--clock", "lockstep", "--duration",
                             "600", "--seed", "7", "--run-dir", str(run), "--domain-id",
                             str(DOMAIN), "--no-plot"], cwd=run.parent, env=_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        plant = None
        t_end = time.monotonic() + 120
        while plant is None and time.monotonic() < t_end:
            time.sleep(0.5)
            log = (run / "plant.log").read_text()
            if "ready: all endpoints matched" in log.partition("seed 7")[2]:
                time.sleep(3.0)  # the handshake's start: the run is under way
                kids = subprocess.run(["ps", "-o", "pid=,args=", "--ppid", str(proc.pid)],
                                      capture_output=True, text=True).stdout
                plant = next((int(line.split()[0]) for line in kids.splitlines()
                              if "nodes.plant_node" in line), None)
        assert plant is not None, "the plant of the second run did not start"
        os.kill(plant, signal.SIGKILL)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 1, err
    assert re.search(r"^seed +7$", out, re.M) and "'plant'" in err, (out, err)
    h = load_histories(run)
    if h is None:  # killed before its first 5 s part: no statistics at all
        assert "platform_mean_m" not in out, out
    else:  # only the second run's parts: it ran past the first run's 2 s
        assert h["t"][-1] > 2.5, h["t"][-1]


def test_a_recorder_that_cannot_start_says_why_on_the_terminal(tmp_path: Path) -> None:
    """The launcher's error for a node that ended names its reason from the log (here the
    real recorder node on a bag folder that exists already)."""
    from lar_sim_node.io.recorder import recorder_command
    from lar_sim_node.launch.processes import Children, stop_process

    taken = tmp_path / "taken"
    taken.mkdir()
    children = Children({"recorder": recorder_command(taken)}, _env(), tmp_path)
    t_end = time.monotonic() + 60
    while not children.dead() and time.monotonic() < t_end:
        time.sleep(0.2)
    assert stop_process(children.procs["recorder"]) not in (0, None)
    reason = children.reason("recorder")
    assert "exists already" in reason and str(taken) in reason
