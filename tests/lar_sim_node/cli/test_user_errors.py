"""Every user error of the ``lar`` command exits 2 with one stderr line naming the cause.

Each case runs ``python -m lar_sim_node.cli`` in a subprocess, as a user would, with one
bad input: a controller name, a seed, a duration, a scenario, a ``--set`` override or a
missing input file (flight record, bag, wind file).
All of them must fail while the command line and the scenario are read, before a plant,
a node or a design is built (each case takes about the interpreter's start-up time).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from lar_sim_node.config.search import shipped_data_dir

REPO = Path(__file__).resolve().parents[3]
RECORD = str(shipped_data_dir() / "flights" / "flight_2004_03_11_synthetic.csv")
SCENARIOS = "available: calm, chapter6_may27"
UNKNOWN_KEY = r"calm.yaml: wind.sped_mps: unknown key \(did you mean 'speed_mps'\?\)"
BAD_SET = r"--set 'wind': expected KEY.PATH=VALUE"

CASES = [
    # simulate
    (["simulate", "calm", "--controller", "pidd"], "configuration error",
     r"--controller names an unknown controller 'pidd'; available: .*\bpid\b"),
    (["simulate", "calm", "--seed", "-1"], "configuration error", r"--seed must be >= 0, got -1$"),
    (["simulate", "calm", "--duration", "nan"], "configuration error",
     r"--duration must be > 0 s, got nan$"),
    (["simulate", "calme"], "configuration error",
     r"calme: no such scenario file or name \(did you mean 'calm'"),
    (["simulate", "calm", "--set", "wind.sped_mps=3"], "configuration error", UNKNOWN_KEY),
    (["simulate", "calm", "--set", "controller.name=pidd"], "configuration error",
     r"controller.name: unknown controller 'pidd'"),
    # run (the graph): nothing may start
    (["run", "calm", "--controller", "pidd"], "configuration error",
     r"--controller names an unknown controller 'pidd'"),
    (["run", "calm", "--seed", "-7"], "configuration error", r"--seed must be >= 0, got -7$"),
    (["run", "calm", "--duration", "-2"], "configuration error",
     r"--duration must be > 0 s, got -2.0$"),
    (["run", "nowhere.yaml"], "configuration error", r"nowhere.yaml: file not found$"),
    (["run", "calm", "--set", "wind"], "configuration error", BAD_SET),
    # replay: the record is valid, the options are not
    (["replay", RECORD, "--scenario", "flight_2004_03_11", "--controller", "pidd"],
     "configuration error", r"--controller names an unknown controller 'pidd'; available: "
                            r"as-flown, opposite, "),
    (["replay", RECORD, "--scenario", "flight_2004_03_11", "--seed", "-1"],
     "configuration error", r"--seed must be >= 0, got -1$"),
    (["replay", RECORD, "--scenario", "nosuch"], "configuration error",
     rf"nosuch: no such scenario file or name \({SCENARIOS}"),
    (["replay", RECORD, "--scenario", "flight_2004_03_11", "--set", "wind.speed_mps=abc"],
     "configuration error", r"wind.speed_mps: expected a number, got 'abc'"),
    # static, design, linearize
    (["static", "nosuch"], "configuration error", r"nosuch: no such scenario file or name"),
    (["static", "calm", "--set", "wind.sped_mps=3"], "configuration error", UNKNOWN_KEY),
    (["design", "calm", "--controller", "pidd"], "usage error",
     r"argument --controller: invalid choice: 'pidd' \(choose from 'lqr', .*\) "
     r"\(see 'lar design --help'\)$"),
    (["design", "calm", "--controller", "lqg", "--set", "geometry.n_tethers=9"],
     "configuration error", r"geometry.n_tethers: must be in \[3, 6\], got 9"),
    (["linearize", "nosuch"], "configuration error", r"nosuch: no such scenario file or name"),
    (["linearize", "calm", "--set", "wind.sped_mps=3"], "configuration error", UNKNOWN_KEY),
    # a missing input file (relative to the empty working folder)
    (["replay", "nosuch.csv", "--scenario", "flight_2004_03_11"], "configuration error",
     r"flight record nosuch.csv does not exist$"),
    (["play", "nosuch_bag"], "configuration error", r"bag nosuch_bag does not exist$"),
    (["bag", "info", "nosuch_bag"], "configuration error", r"bag nosuch_bag does not exist$"),
    (["wind", "generate", "calm", "--duration", "5", "--out", str(REPO / "README.md" / "w.npz")],
     "configuration error", r"README.md/w.npz: cannot create its folder"),
    (["wind", "psd", "nosuch.npz"], "configuration error",
     r"nosuch.npz: not a readable wind .npz file \(.*No such file"),
    # a malformed command line is a user error too
    (["simulate", "calm", "--seed"], "usage error", r"argument --seed: expected one argument"),
]


@pytest.mark.parametrize(("argv", "kind", "cause"), CASES,
                         ids=[" ".join(a).replace(RECORD, "RECORD") for a, _, _ in CASES])
def test_user_error_exits_2_with_one_line(argv: list[str], kind: str, cause: str,
                                          tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(REPO / "src")}
    env.pop("LAR_DEBUG", None)
    extra = ["--run-dir", str(tmp_path / "run")] if argv[0] == "run" else []
    out = subprocess.run([sys.executable, "-m", "lar_sim_node.cli", *argv, *extra],
                         capture_output=True, text=True, cwd=tmp_path, env=env, timeout=60,
                         check=False)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.splitlines()
    assert len(lines) == 1, out.stderr
    assert lines[0].startswith(f"lar {argv[0]}: {kind}: "), lines[0]
    assert re.search(cause, lines[0]), lines[0]
    assert out.stdout == ""
    assert list(tmp_path.iterdir()) == []  # no run folder, no output file: nothing started
