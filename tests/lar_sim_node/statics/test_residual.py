"""The static residual check in NumPy (statics/residual.py) against the compiled kernel's
node forces on solved equilibria, in the three modes (TOP, PLATFORM, BODY).

Tolerance as in tests/lar_sim_node/kernels/test_kernels_vs_model.py: float round-off
(1e-9 of the largest tension) plus, where there is drag, the kernel's arctangent error
(|Δη| < 1.1e-5 rad) times ½ K max|f_q'| per element end.
"""

from __future__ import annotations

import numpy as np
import pytest

from lar_sim_node.analysis.linearize import tether_only
from lar_sim_node.kernels.workspace import build_workspace
from lar_sim_node.model.assembly import Mode
from lar_sim_node.model.tether import loading_functions
from lar_sim_node.model.wind import build_scenario_wind
from lar_sim_node.statics.equilibrium import solve_static
from lar_sim_node.statics.residual import node_forces_at_rest

ETA_ERR = 1.1e-5  # rad, bound of the kernel's arctangent
_eta = np.linspace(0.0, np.pi / 2, 20001)
FQ_SLOPE = float(np.max(np.abs(np.gradient(loading_functions(_eta)[1], _eta))))


@pytest.mark.parametrize(("name", "mode"), [("calm", Mode.TOP), ("symmetric", Mode.BODY),
                                            ("tether_only", Mode.PLATFORM)])
def test_numpy_residual_matches_the_kernel(scenario, name, mode) -> None:
    sc = tether_only(scenario("symmetric")) if name == "tether_only" else scenario(name)
    field = build_scenario_wind(sc, duration=1.0, steady=True)
    sol = solve_static(sc, wind=lambda pts: field.mean_velocity(pts, t=0.0))
    assert sol.mode is mode
    s = sol.system
    w = np.zeros(3) if mode is Mode.BODY else sol.top_force
    P_aero = None if sol.aerostat is None else sol.aerostat.params
    wind = field.mean_velocity
    ws = build_workspace(s, sol.state, wind=wind, P_aero=P_aero, force=w)
    F_kernel = ws.node_forces(sol.state)
    F_model = node_forces_at_rest(sc, s, sol.state, w, wind, P_aero)
    scale = float(np.max(np.abs(ws.scratch.tension)))
    assert scale > 100.0  # taut tethers: not a trivial comparison
    v2 = np.sum(ws.held.wind_el ** 2, axis=1)
    K = 0.5 * sc.environment.rho_air * s.E[:, 4] * s.E[:, 3] * s.E[:, 0] * v2
    drag_bound = float(np.max(K)) * FQ_SLOPE * ETA_ERR  # two element ends per node
    nf = s.n_free
    err = float(np.max(np.abs(F_kernel[:nf] - F_model[:nf])))
    assert err <= 1e-9 * scale + drag_bound, (err, drag_bound)
    if name == "calm":
        assert drag_bound == 0.0  # still air: the two agree to round-off
    # the equilibrium holds in the exact wind too (the solver uses a height table of it,
    # dz = 0.25 m, whose interpolation error shows here), and in the reported check
    assert float(np.max(np.abs(F_model[:nf]))) < 1e-4
    assert sol.max_residual_N < 1e-5
