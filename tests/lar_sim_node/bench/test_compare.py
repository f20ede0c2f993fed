"""``lar bench --compare``: the MoorDyn model written from our scenario is the same rig."""

from __future__ import annotations

import builtins
import contextlib
import io

import numpy as np
import pytest

from lar_sim_node.bench.compare import MOORDYN_VERSION, MoorDynModel, require_moordyn
from lar_sim_node.bench.core import REFERENCE
from lar_sim_node.cli import main
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.plant import build_scenario_wind
from lar_sim_node.statics.equilibrium import solve_static


def test_moordyn_model_from_our_scenario_has_our_static_tensions() -> None:
    """Still air (no drag): both codes hold the same lumped-mass chains (N segments, EA,
    net weight per length) between the winches and the platform, so the top tensions
    agree up to how far MoorDyn's initial condition has converged. Its dynamic
    relaxation stops after TmaxIC = 5 s or at ICthresh = 0.1 % change, hence 1e-3
    relative. The check is sharp: the tethers are taut (strain T/EA ≈ 0.2 %), so an
    unstretched length off by 1e-5 of itself moves T by EA·1e-5 ≈ 7 N (0.5 %), and a
    wrong EA or mass per length shows at the percent level."""
    md = require_moordyn()
    name, overrides = REFERENCE
    sc = load_scenario(name, [*overrides, "wind.speed_mps=0", "wind.turbulence_intensity=0"])
    wind = build_scenario_wind(sc, duration=1.0, steady=True)
    sol = solve_static(sc, wind=lambda p: wind.mean_velocity(p, t=0.0))
    model = MoorDynModel(sc, sol, dt=2e-4)
    try:
        assert f"{sc.tether.EA:.9g}" in model.text and "Coupled" in model.text
        system = model.create()
        try:
            model.init(system)
            T = model.fairlead_tensions(system)
            assert md.GetNumberLines(system) == 3
        finally:
            md.Close(system)
    finally:
        model.close()
    np.testing.assert_allclose(T, sol.tether_tension_top, rtol=1e-3)


def test_without_moordyn_the_compare_path_says_how_to_get_it(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    real_import = builtins.__import__

    def no_moordyn(name, *args, **kwargs):
        if name == "moordyn":
            raise ImportError("No module named 'moordyn'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_moordyn)
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["bench", "--compare"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"pip install moordyn=={MOORDYN_VERSION}" in err[0]
