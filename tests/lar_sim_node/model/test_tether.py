"""model/tether.py: closed forms of the element law (eqs. 3.1–3.5, 3.25), symmetry, checks."""

from __future__ import annotations

import numpy as np
import pytest

from lar_sim_node.errors import NumericalInstabilityError
from lar_sim_node.model.environment import Environment
from lar_sim_node.model.scenario import LineParams
from lar_sim_node.model.tether import (
    Tether,
    chain_forces,
    element_drag,
    element_tension,
    loading_functions,
)

LINE = LineParams("test", diameter=0.005, core_diameter=0.005, youngs_modulus=38e9,
                  linear_density=0.01649, drag_coefficient=1.2, damping_bl=20000.0)
ENV = Environment()


@pytest.mark.parametrize(("eta", "fp", "fq"), [
    (0.0, 0.0, 0.02008),  # along the flow: 0.5 − 0.1 − 0.4
    (np.pi / 2, 1.0, 0.01 * (2.008 - 0.3858 * np.pi / 2 + 1.9159 * (np.pi / 2) ** 2
                             - 4.1615 * (np.pi / 2) ** 3 + 3.5064 * (np.pi / 2) ** 4
                             - 1.1873 * (np.pi / 2) ** 5)),  # normal: 0.5 + 0.1 + 0.4
])
def test_loading_functions_at_the_ends_of_their_range(eta, fp, fq) -> None:
    f_p, f_q = loading_functions(np.array([eta]))
    assert f_p[0] == pytest.approx(fp, abs=1e-15)
    assert f_q[0] == pytest.approx(fq, rel=1e-14)


def test_tension_is_EA_strain_plus_damping_and_never_compressive() -> None:
    lu = np.array([40.0, 40.0, 40.0, 40.0])
    l = np.array([40.04, 40.04, 39.9, 40.04])
    l_dot = np.array([0.0, 0.01, 0.0, -2.0])  # the last one shortens fast: T would be < 0
    T = element_tension(l, lu, LINE.EA, LINE.damping_bl, l_dot)
    eps = 0.04 / 40.0
    assert T[0] == pytest.approx(LINE.EA * eps, rel=1e-12)
    assert T[1] == pytest.approx(LINE.EA * eps + LINE.damping_bl * 0.01 / 40.0, rel=1e-12)
    assert T[2] == 0.0  # slack
    assert T[3] == 0.0  # taut but the damping would push: tension only
    # at rest the damping term is absent
    np.testing.assert_allclose(element_tension(l, lu, LINE.EA),
                               [LINE.EA * eps, LINE.EA * eps, 0.0, LINE.EA * eps], rtol=1e-12)


def test_payout_at_the_stretched_rate_leaves_the_strain_rate_zero() -> None:
    """Eq. 3.25: paying out at u̇ while the element lengthens at (1 + ε) u̇ keeps ε̇ = 0."""
    lu, eps, ud = np.array([20.0]), 2e-3, 0.3
    T = element_tension(lu * (1 + eps), lu, LINE.EA, LINE.damping_bl, (1 + eps) * ud * np.ones(1),
                        ud)
    assert T[0] == pytest.approx(LINE.EA * eps, rel=1e-9)


def test_vertical_chain_hanging_in_still_air_is_in_balance() -> None:
    """Closed form: element k from the free bottom end carries (k + ½) μ l_u g."""
    N, lu = 6, 10.0
    w = LINE.linear_density * lu * ENV.g
    T = (np.arange(N) + 0.5) * w
    z = np.concatenate([[0.0], np.cumsum(lu * (1.0 + T / LINE.EA))])
    P = np.column_stack([np.zeros(N + 1), np.zeros(N + 1), z])
    F, T_model = chain_forces(P, np.full(N, lu), LINE, ENV.rho_air, ENV.g, np.zeros((N, 3)))
    np.testing.assert_allclose(T_model, T, rtol=1e-9)
    np.testing.assert_allclose(F[:-1], 0.0, atol=1e-9 * w)
    # the top node holds the whole weight: −T_top − half the top element's weight
    np.testing.assert_allclose(F[-1], [0.0, 0.0, -N * w], rtol=1e-9)


def test_drag_normal_to_the_flow_is_the_cylinder_drag() -> None:
    """η = π/2: f_p = 1, no tangential part: D = −½ ρ C_d d l_u |v| v (eq. 3.1)."""
    q = np.array([[0.0, 0.0, 1.0]])
    v = np.array([[3.0, -4.0, 0.0]])
    D = element_drag(q, v, np.array([40.0]), LINE, ENV.rho_air)
    expect = -0.5 * ENV.rho_air * LINE.drag_coefficient * LINE.diameter * 40.0 * 5.0 * v[0]
    np.testing.assert_allclose(D[0], expect, rtol=1e-12)


def test_reversed_chain_gives_the_same_forces_on_the_same_nodes() -> None:
    """Symmetry (MoorPy test_system style): numbering the nodes from the other end
    swaps the end forces and leaves every tension unchanged."""
    rng = np.random.default_rng(7)
    N = 5
    P = np.cumsum(rng.normal([8.0, 2.0, 6.0], 0.5, size=(N + 1, 3)), axis=0)
    V = rng.normal(0.0, 0.01, size=(N + 1, 3))
    wind = rng.normal([6.0, 1.0, 0.0], 1.0, size=(N, 3))
    lu = np.linalg.norm(np.diff(P, axis=0), axis=1) / 1.001
    F, T = chain_forces(P, lu, LINE, ENV.rho_air, ENV.g, wind, V)
    Fr, Tr = chain_forces(P[::-1], lu[::-1], LINE, ENV.rho_air, ENV.g, wind[::-1], V[::-1])
    np.testing.assert_allclose(Fr[::-1], F, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(Tr[::-1], T, rtol=1e-12)
    assert np.all(T > 0)


def test_tether_state_layout_is_checked_and_a_nan_names_the_node() -> None:
    tether = Tether(LINE, np.full(4, 10.0), ENV)
    with pytest.raises(ValueError, match="expected 18 entries for 4 elements"):
        tether.set_state(np.zeros(17))
    with pytest.raises(ValueError, match="element lengths must be > 0 m"):
        Tether(LINE, np.array([10.0, -1.0]), ENV)
    tether.set_end_kinematics(np.zeros(3), np.zeros(3), np.array([0.0, 0.0, 40.04]), np.zeros(3))
    x = np.zeros(18)
    x[1::2] = np.column_stack([np.zeros(3), np.zeros(3), [10.01, 20.02, 30.03]]).ravel()
    tether.set_state(x)
    xd = tether.rhs(np.zeros((4, 3)))
    # uniformly stretched straight chain: the internal nodes feel only their weight
    np.testing.assert_allclose(xd[4::6], -ENV.g, rtol=1e-9)
    np.testing.assert_allclose(xd[0::6], 0.0, atol=1e-12)
    x[5] = np.nan
    tether.set_state(x)
    with pytest.raises(NumericalInstabilityError, match=r"node 1: r = "):
        tether.rhs(np.zeros((4, 3)))


def test_stable_step_shrinks_with_the_square_of_the_element() -> None:
    h40 = Tether(LINE, np.full(10, 40.0), ENV).stable_step()
    h20 = Tether(LINE, np.full(10, 20.0), ENV).stable_step()
    assert 0.9e-3 < h40 < 1.3e-3  # the docstring's ~1.1 ms
    assert h20 / h40 == pytest.approx(0.25, rel=0.02)
