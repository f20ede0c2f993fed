"""The kernel's named records: the step outputs record names every plant output, and the
record entry points give the bits of the positional implementations they unpack into."""

from __future__ import annotations

import dataclasses

import numpy as np

from lar_sim_node.kernels import tethers as kn
from lar_sim_node.kernels.records import Outputs
from lar_sim_node.plant import Plant, PlantOutputs


def test_outputs_record_has_the_fields_of_plant_outputs_in_order() -> None:
    # Plant.advance fills Outputs from PlantOutputs by name: a field added to one and not
    # the other would be left at zero (or fail), so the two lists must agree
    assert Outputs._fields == tuple(f.name for f in dataclasses.fields(PlantOutputs))


def test_rhs_over_records_equals_the_positional_kernel(scenario) -> None:
    plant = Plant(scenario("symmetric"), duration=1.0)
    rng = np.random.default_rng(5)
    x = plant.state + rng.normal(0.0, 1e-2, plant.state.shape)
    u = rng.normal(0.0, 0.1, plant.n_tethers)
    ud = rng.normal(0.0, 0.05, plant.n_tethers)
    ws = plant.workspace(x)
    st, h, sc = ws.structure, ws.held, ws.scratch
    xd_rec = np.zeros_like(x)
    n_rec = kn.rhs(0.3, x, u, ud, st, h, sc, xd_rec)
    xd_pos = np.zeros_like(x)
    n_pos = kn._rhs(0.3, x, u, ud, st.EI, st.E, st.C, h.wind_el, h.wind_p, h.wind_cm, h.wt,
                    h.wv, st.P_aero, xd_pos, sc.pos.copy(), sc.vel.copy(), sc.force.copy(),
                    sc.mass.copy(), sc.tension.copy(), sc.w_force.copy())
    assert n_rec == n_pos
    assert np.any(xd_rec != 0.0)
    np.testing.assert_array_equal(xd_rec, xd_pos)
