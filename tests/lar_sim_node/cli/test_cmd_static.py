"""``lar static`` loads no numba (nor matplotlib, python-control, rclpy, Ray), and its
answer is the one the compiled wind lookup gives.

Issue 15.4 asks for ``lar static calm`` in ≤ 1 s warm; numba's first call alone (loading
its registries from a warm cache) costs about that, so the static path is NumPy/SciPy
only: the mean wind from :mod:`lar_wind.mean`, the residual check from
:mod:`lar_sim_node.statics.residual`. Timing is left to the benchmark; this test checks
the cause: a fresh interpreter runs the ``static`` subcommand's parser and ``run`` on
three scenarios and reports the heavy packages left in ``sys.modules``. (It goes through
``cmd_static`` itself rather than ``lar_sim_node.cli.main``, whose parser imports every
``cmd_*`` module; the lazy CLI makes the two the same.)

The solution must not change: the probe's JSON is compared, to 1e-9 relative, with the
equilibrium solved here in the wind of the compiled lookup (``WindField.sample`` on the
steady field, numba), the path ``lar static`` took before.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lar_sim_node.model.wind import build_scenario_wind
from lar_sim_node.statics.equilibrium import solve_static

REPO = Path(__file__).resolve().parents[3]
SCENARIOS = ("calm", "symmetric", "flight_2004_03_23")
HEAVY = ("numba", "llvmlite", "control", "rclpy", "matplotlib", "ray")

PROBE = r"""
import argparse, contextlib, io, json, sys
from lar_sim_node.cli import cmd_static

parser = argparse.ArgumentParser(prog="lar")
cmd_static.register(parser.add_subparsers(dest="command"))
results = {}
for name in json.loads(sys.argv[1]):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        args = parser.parse_args(["static", name, "--json"])
        assert args.func(args) == 0
    results[name] = json.loads(out.getvalue())
heavy = sorted({m.split(".")[0] for m in sys.modules} & set(json.loads(sys.argv[2])))
print(json.dumps({"results": results, "heavy": heavy}))
"""


@pytest.fixture(scope="module")
def probe() -> dict:
    env = {**os.environ, "PYTHONPATH": str(REPO / "src")}
    out = subprocess.run([sys.executable, "-c", PROBE, json.dumps(SCENARIOS), json.dumps(HEAVY)],
                         capture_output=True, text=True, env=env, timeout=300, check=True)
    return json.loads(out.stdout.splitlines()[-1])


def test_lar_static_imports_no_numba(probe) -> None:
    assert probe["heavy"] == [], probe["heavy"]
    assert set(probe["results"]) == set(SCENARIOS)


@pytest.mark.parametrize("name", SCENARIOS)
def test_lar_static_answer_is_the_compiled_wind_one(probe, scenario, name) -> None:
    sc = scenario(name)
    field = build_scenario_wind(sc, duration=1.0, steady=True)
    ref = solve_static(sc, wind=lambda pts: field.sample(0.0, pts))  # numba lookup
    got = probe["results"][name]
    if name != "calm":
        assert np.max(np.abs(field.sample(0.0, ref.platform_position[None, :]))) > 1.0
    for key, value in (("tether_unstretched_length_m", ref.tether_lengths),
                       ("tether_tension_top_N", ref.tether_tension_top),
                       ("tether_tension_bottom_N", ref.tether_tension_bottom),
                       ("top_force_N", ref.top_force),
                       ("leash_tension_N", ref.leash_tension)):
        np.testing.assert_allclose(got[key], value, rtol=1e-9, err_msg=key)
    assert got["iterations"] == ref.iterations
    if ref.aerostat is not None:
        np.testing.assert_allclose(got["aerostat_position_m"], ref.aerostat.position,
                                   rtol=1e-9)
    assert got["max_residual_N"] < 1e-5
