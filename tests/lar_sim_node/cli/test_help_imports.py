"""``lar --help``, ``lar <cmd> --help`` and argument errors import no heavy module.

The 0.3 s start-up target (``lar bench cli``) is met by importing NumPy, SciPy, numba,
python-control, rclpy, matplotlib, Ray and rosbags only inside the function that runs a
command. Timing it here would flake on a loaded machine, so the test checks the cause
instead: one fresh interpreter builds the parser, asks every subcommand (enumerated from
the parser, so a new one is covered) for its help and feeds each an unknown option, then
reports which heavy packages ended up in ``sys.modules``. The figure itself is printed by
``lar bench cli``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]

HEAVY = ("numpy", "scipy", "numba", "llvmlite", "control", "rclpy", "matplotlib", "ray",
         "rosbags", "pandas")

PROBE = r"""
import contextlib, io, json, sys
from lar_sim_node.cli import build_parser, iter_commands, main

out = io.StringIO()
codes = {}
with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
    codes["--help"] = main(["--help"])
    codes["--version"] = main(["--version"])
    for path, _ in iter_commands(build_parser()):
        name = " ".join(path)
        codes[name + " --help"] = main([*path, "--help"])
        codes[name + " --bogus"] = main([*path, "--bogus"])
    codes["simulate calm --seed -1"] = main(["simulate", "calm", "--seed", "-1"])
    codes["simulate calm --controller pidd"] = main(["simulate", "calm", "--controller", "pidd"])
    codes["run calm --domain-id 233"] = main(["run", "calm", "--domain-id", "233"])
heavy = sorted({m.split(".")[0] for m in sys.modules} & set(json.loads(sys.argv[1])))
print(json.dumps({"codes": codes, "heavy": heavy}))
"""


def test_help_and_argument_errors_import_no_heavy_module() -> None:
    env = {**os.environ, "PYTHONPATH": str(REPO / "src")}
    out = subprocess.run([sys.executable, "-c", PROBE, json.dumps(HEAVY)], capture_output=True,
                         text=True, env=env, timeout=120, check=True)
    report = json.loads(out.stdout.splitlines()[-1])
    assert report["heavy"] == [], report["heavy"]
    codes = report["codes"]
    assert len(codes) > 40  # every subcommand was asked (27 today, two lines each)
    for line, code in codes.items():
        assert code == (0 if line.endswith(("--help", "--version")) else 2), (line, code)


def test_version_comes_from_the_package_metadata(capsys: object) -> None:
    from importlib import metadata

    import lar_sim_node
    from lar_sim_node.cli import main, version

    assert version() == metadata.version("lar-sim")
    assert lar_sim_node.__version__ == version()  # the source tree's fallback agrees
    assert main(["--version"]) == 0
    assert capsys.readouterr().out == f"lar {version()}\n"  # type: ignore[attr-defined]
