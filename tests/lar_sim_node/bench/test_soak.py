"""``lar bench soak``: RSS figures of every node of a short realtime run; Ctrl-C is 130."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lar_sim_node.bench.keep import failed
from lar_sim_node.bench.soak import rss_lines, rss_mb
from lar_sim_node.ros.env import fresh_domain_id, graph_env

LAR = [sys.executable, "-m", "lar_sim_node.cli"]


def test_rss_of_this_process_and_of_none() -> None:
    mb = rss_mb(os.getpid())
    assert mb is not None and 5.0 < mb < 10_000.0
    assert rss_mb(2**22 + 12345) is None  # above the default pid_max: never a process
    line = rss_lines({"plant": {"start_mb": 300.0, "end_mb": 301.5, "peak_mb": 302.0,
                                "growth_mb": 1.5, "growth_mb_per_h": 30.0, "hours": 0.05}})
    assert line == {"rss_plant": "start 300.0 MB, end 301.5, peak 302.0, growth +1.5 MB "
                                 "(+30.0 MB/h)"}


def test_a_failed_benchmark_run_keeps_its_folder_and_names_it(tmp_path: Path) -> None:
    run = tmp_path / "run"
    run.mkdir()
    (run / "plant.log").write_text("NumericalInstabilityError: non-finite state\n")
    err = failed("bench soak: the run", run, f"node 'plant' (exit 1) died (logs in {run})")
    kept = Path(str(err).split("logs in ")[1].split(")")[0])
    try:
        assert not run.exists() and kept != run and kept.name == "run"
        assert "non-finite" in (kept / "plant.log").read_text()
        assert str(err).startswith("bench soak: the run failed: node 'plant' (exit 1) died")
        assert str(err).endswith(f"(run folder kept in {kept})")
    finally:
        shutil.rmtree(kept.parent)
    # nothing to keep (the run never made its folder): said so, the message unchanged
    gone = failed("bench graph: lockstep run", tmp_path / "none", "timed out")
    assert str(gone) == "bench graph: lockstep run failed: timed out (it left no run folder)"


@pytest.mark.parametrize("args", [["graph", "--minutes", "3"], ["soak", "--minutes", "0"],
                                  ["soak", "--minutes", "nan"], ["core", "--record"]])
def test_soak_options_are_checked(args: list[str]) -> None:
    p = subprocess.run([*LAR, "bench", *args], capture_output=True, text=True, timeout=60,
                       check=False)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr


@pytest.mark.ros
def test_short_soak_reports_every_node_and_ctrl_c_exits_130() -> None:
    domain = fresh_domain_id()
    p = subprocess.run([*LAR, "bench", "soak", "--minutes", "0.3", "--json"],
                       capture_output=True, text=True, timeout=300, check=False,
                       env=graph_env(domain))
    assert p.returncode == 0, p.stderr[-2000:]
    out = json.loads(p.stdout)
    rss = out["rss"]
    assert {"plant", "gps", "winch", "controller", "launcher"} <= set(rss)
    for v in rss.values():
        assert 10.0 < v["start_mb"] <= v["peak_mb"] and v["end_mb"] <= v["peak_mb"]
        assert v["growth_mb"] == pytest.approx(v["end_mb"] - v["start_mb"], abs=0.11)
        assert v["hours"] > 0.001  # 18 s run, 10 s warm-up
    assert out["plant_parts"] >= 3  # 18 s of 1 kHz rows in 5 s parts
    assert 0.8 < out["rtf"] < 1.1
    # Ctrl-C: the graph is stopped, exit 130
    proc = subprocess.Popen([*LAR, "bench", "soak", "--minutes", "10"], text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=graph_env(fresh_domain_id()))
    time.sleep(15.0)
    assert proc.poll() is None
    proc.send_signal(signal.SIGINT)
    _out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err[-2000:]
    assert err.strip().splitlines()[-1] == "lar bench: interrupted"
