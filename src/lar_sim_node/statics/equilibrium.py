"""Static equilibrium of the tethered structure (section 3.7): the initial condition of
every run and the operating point of the linear model.

Problem: hold the platform at the commanded point of the workspace under the steady
leash force and the mean wind; find every node position and the tether unstretched
lengths. Method (documented in ``docs/static.md``):

1. **Leash** (TOP/BODY modes): the leash hangs from the platform with the top force
   ``w`` applied at its top; its shape follows by marching the tension vector down from
   the top (node balance of weight and drag, eqs. 3.1–3.3) and the positions up from
   the platform, iterated because the drag depends on the element directions.
2. **Tension distribution**: with the top-element direction ``d_i`` of each tether, the
   platform balance ``Σ t_i d_i + F_ext = 0`` gives the top tensions ``t_i``. For three
   tethers it is unique; for more, the **minimum-norm tensions above a floor** are used
   (active set: tensions below ``tension_floor`` are held at the floor and the rest
   re-solved). A tension that must fall below the floor is a slack tether and is
   reported as such (:class:`~lar_sim_node.errors.SlackTetherError`).
3. **Each tether**: the unstretched length ``L_i`` giving top tension ``t_i`` — first on
   the elastic catenary (:mod:`lar_sim_node.statics.catenary`), then refined (secant on ``L``)
   with the lumped-mass chain including the steady drag, solved by a damped Newton
   (MINPACK ``hybr``, Levenberg–Marquardt fallback) started from the catenary, never
   from straight elements (slack elements make that Jacobian singular).
4. Repeat 2–3 with the new directions until the platform residual is below ``tol``.

The result's ``max_residual_N`` is evaluated independently on the assembled model (net
force on every free node at rest, :mod:`lar_sim_node.statics.residual`, the NumPy element
laws of :mod:`lar_sim_node.model` that the compiled kernel is tested against), so that a
static solve loads no numba.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, root

from lar_sim_node.errors import SlackTetherError, StaticSolveError, UnreachableGeometryError
from lar_sim_node.model.assembly import Mode, TetherSystem
from lar_sim_node.model.forcing import load_force_series
from lar_sim_node.model.leash_force import steady_leash_force
from lar_sim_node.model.platform import sphere_drag
from lar_sim_node.model.scenario import AerostatModel, LineParams, Scenario
from lar_sim_node.model.tether import chain_forces, element_tension
from lar_sim_node.statics.aerostat import AerostatEquilibrium, trim_with_leash
from lar_sim_node.statics.catenary import elastic_catenary
from lar_sim_node.statics.leash import solve_leash
from lar_sim_node.statics.residual import static_residual

__all__ = ["StaticSolution", "plant_mode", "solve_static", "solve_static_for_lengths"]

WindFn = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class StaticSolution:
    """Static equilibrium of one scenario (SI units, world frame).

    Attributes
    ----------
    mode : Mode  TOP, PLATFORM or BODY.
    winch_positions : (n, 3) [m]
    platform_position : (3,) [m]
    tether_lengths : (n,) [m]  Total unstretched length of each tether.
    tether_nodes : (n, N+1, 3) [m]  Node positions, winch (0) to platform (N).
    tether_tensions : (n, N) [N]  Element tensions, winch end first.
    leash_nodes : (N_L+1, 3) [m] or None  Platform (0) to top.
    leash_tensions : (N_L,) [N] or None
    top_force : (3,) [N]  Prescribed/trim force at the top of the leash (or platform).
    leash_force_platform : (3,) [N]  Force of the leash (or w) on the platform.
    aerostat : AerostatEquilibrium | None  Trim of the aerostat (BODY mode).
    max_residual_N : float  Largest net force on any free node at rest (model check).
    iterations : int  Outer iterations used.
    system : TetherSystem  Assembled model at equilibrium (element lengths set).
    state : (n_state,)  Equilibrium state vector (velocities zero).
    """

    mode: Mode
    winch_positions: np.ndarray
    platform_position: np.ndarray
    tether_lengths: np.ndarray
    tether_nodes: np.ndarray
    tether_tensions: np.ndarray
    leash_nodes: np.ndarray | None
    leash_tensions: np.ndarray | None
    top_force: np.ndarray
    leash_force_platform: np.ndarray
    aerostat: AerostatEquilibrium | None
    max_residual_N: float
    iterations: int
    system: TetherSystem
    state: np.ndarray

    @property
    def tether_tension_top(self) -> np.ndarray:
        """Tension of each tether's top element (platform end, load cell) [N]."""
        return self.tether_tensions[:, -1]

    @property
    def tether_tension_bottom(self) -> np.ndarray:
        """Tension of each tether's bottom element (at the winch) [N]."""
        return self.tether_tensions[:, 0]

    @property
    def leash_tension(self) -> float:
        """Leash tension at its top (aerostat load cell) [N]; |w| without a leash."""
        if self.leash_tensions is None:
            return float(np.linalg.norm(self.top_force))
        return float(self.leash_tensions[-1])


# ----------------------------------------------------------------------------------------
def _chain(P: np.ndarray, lu: np.ndarray, line: LineParams, rho: float, g: float,
           wind: WindFn) -> tuple[np.ndarray, np.ndarray]:
    """Nodal forces [N] and tensions [N] of a chain at rest in the mean wind
    (:func:`lar_sim_node.model.tether.chain_forces`, eqs. 3.1–3.5)."""
    return chain_forces(P, lu, line, rho, g, wind(0.5 * (P[1:] + P[:-1])))


def _solve_chain(A: np.ndarray, B: np.ndarray, L: float, N: int, line: LineParams,
                 rho: float, g: float, wind: WindFn,
                 guess: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Chain of N equal elements (total unstretched L [m]) with fixed ends A, B [m].

    Tries Newton from ``guess`` (warm start), then from the elastic catenary, then a
    homotopy on the drag (wind scaled by √s, s = ¼ … 1) from the catenary, which keeps
    every element taut on the way (low-tension, high-drag tethers, e.g. flight 2).
    """
    lu = np.full(N, L / N)
    if guess is not None:  # the catenary only when the warm start fails (it rarely does)
        P = _newton_chain(A, B, lu, N, line, rho, g, wind, guess)
        if P is not None:
            return P, _chain(P, lu, line, rho, g, wind)[1]
    cat = _catenary_nodes(A, B, L, N, line, g)
    P = _newton_chain(A, B, lu, N, line, rho, g, wind, cat)
    if P is not None:
        return P, _chain(P, lu, line, rho, g, wind)[1]
    P = cat
    for frac in (0.25, 0.5, 0.75, 1.0):
        scale = math.sqrt(frac)

        def scaled(pts: np.ndarray, k: float = scale) -> np.ndarray:
            return k * wind(pts)

        Pn = _newton_chain(A, B, lu, N, line, rho, g, scaled, P)
        if Pn is None:
            raise StaticSolveError(f"tether chain (L = {L:.2f} m between "
                                   f"{np.round(A, 1).tolist()} and {np.round(B, 1).tolist()}) "
                                   f"did not converge at {100 * frac:.0f} % of the drag")
        P = Pn
    return P, _chain(P, lu, line, rho, g, wind)[1]


def _newton_chain(A: np.ndarray, B: np.ndarray, lu: np.ndarray, N: int, line: LineParams,
                  rho: float, g: float, wind: WindFn, start: np.ndarray) -> np.ndarray | None:
    """Damped Newton (MINPACK hybr, then LM) on the internal nodes; None if it fails."""

    def res(X: np.ndarray) -> np.ndarray:
        P = np.vstack([A, X.reshape(N - 1, 3), B])
        F, _ = _chain(P, lu, line, rho, g, wind)
        return F[1:-1].ravel() / line.EA * N

    def jac(X: np.ndarray) -> np.ndarray:
        P = np.vstack([A, X.reshape(N - 1, 3), B])
        return _tension_jacobian(P, lu, line.EA)[3:-3, 3:-3] / line.EA * N

    X0 = start[1:-1].ravel()
    for method, opts in (("hybr", {"xtol": 1e-13}), ("lm", {"xtol": 1e-14, "ftol": 1e-14})):
        sol = root(res, X0, method=method, options=opts,
                   jac=jac if method == "hybr" else None)
        if np.max(np.abs(res(sol.x))) * line.EA / N < 1e-7:
            return np.vstack([A, sol.x.reshape(N - 1, 3), B])
    return None


def _tension_jacobian(P: np.ndarray, lu: np.ndarray, EA: float) -> np.ndarray:
    """∂F/∂r [N/m] of the elastic forces of a chain (block tridiagonal, 3(N+1) square).

    Per taut element, K = (EA/l_u) q qᵀ + (T/l)(I − q qᵀ); weight is constant and the
    drag's derivative is left out (the solver's Broyden updates correct for it)."""
    n = len(P)
    J = np.zeros((3 * n, 3 * n))
    d = P[1:] - P[:-1]
    l = np.linalg.norm(d, axis=1)
    q = d / l[:, None]
    T = element_tension(l, lu, EA)
    for e in range(n - 1):
        qq = np.outer(q[e], q[e])
        k_ax = EA / lu[e] if l[e] > lu[e] else 1e-6 * EA / lu[e]
        K = k_ax * qq + T[e] / l[e] * (np.eye(3) - qq)
        a, b = 3 * e, 3 * e + 3
        J[a:a + 3, a:a + 3] -= K
        J[a:a + 3, b:b + 3] += K
        J[b:b + 3, a:a + 3] += K
        J[b:b + 3, b:b + 3] -= K
    return J


def _catenary_nodes(A: np.ndarray, B: np.ndarray, L: float, N: int, line: LineParams,
                    g: float) -> np.ndarray:
    """Node positions of the elastic catenary through A (lower) and B, at s = jL/N."""
    h = B[:2] - A[:2]
    span = float(np.hypot(*h))
    e = h / span
    cat = elastic_catenary(span, float(B[2] - A[2]), L, line.linear_density * g, line.EA)
    xs, zs = cat.profile(np.arange(N + 1) * L / N)
    P = np.empty((N + 1, 3))
    P[:, :2] = A[:2] + np.outer(xs, e)
    P[:, 2] = A[2] + zs
    P[-1] = B
    return P


# ----------------------------------------------------------------------------------------
def _length_for_top_tension(A: np.ndarray, B: np.ndarray, t: float, line: LineParams,
                            g: float, tether: int) -> float:
    """Catenary estimate of the unstretched length whose top tension is ``t`` [N]."""
    span = float(np.hypot(*(B[:2] - A[:2])))
    rise = float(B[2] - A[2])
    chord = math.hypot(span, rise)
    w = line.linear_density * g

    def top(L: float) -> float:
        return elastic_catenary(span, rise, L, w, line.EA).top_tension - t

    lo = chord / (1.0 + 4.0 * t / line.EA + 4.0 * w * chord / line.EA)
    hi = chord
    while top(hi) > 0:
        if hi > 1.5 * chord:
            break
        hi = chord + (hi - chord) * 2 + 0.05 * chord * (hi == chord)
    if top(hi) > 0:
        raise SlackTetherError(f"tether {tether + 1}: a top tension of {t:.1f} N cannot "
                               f"hold it taut (its weight needs more); it would be slack")
    return float(brentq(top, lo, hi, xtol=1e-10))


def _split_tensions(D: np.ndarray, b: np.ndarray, floor: float) -> np.ndarray:
    """Minimum-norm tensions t (≥ floor) with D t = b (D: 3×n unit directions)."""
    n = D.shape[1]
    fixed = np.zeros(n, dtype=bool)
    t = np.full(n, floor)
    for _ in range(n):
        free = ~fixed
        rhs = b - D[:, fixed] @ t[fixed]
        Df = D[:, free]
        if Df.shape[1] < 3:
            break
        tf = Df.T @ np.linalg.solve(Df @ Df.T, rhs)
        t[free] = tf
        low = free & (t < floor - 1e-9)
        if not low.any():
            return t
        if n == 3:
            return t  # unique solution: the caller reports the slack tether
        fixed |= low
        t[low] = floor
    return t


def _platform_external(sc: Scenario, r_p: np.ndarray, f_leash: np.ndarray,
                       wind: WindFn) -> np.ndarray:
    """External force on the platform [N]: leash, weight, steady sphere drag (3.22)."""
    g, rho = sc.environment.g, sc.environment.rho_air
    U = wind(r_p[None, :])[0]  # the platform is at rest: its velocity relative to the air is −U
    drag = sphere_drag(-U, sc.platform.area, sc.platform.drag_coefficient, rho)
    return f_leash + np.array([0.0, 0.0, -sc.platform.mass * g]) + drag


# ----------------------------------------------------------------------------------------
def plant_mode(sc: Scenario) -> Mode:
    """Which :class:`Mode` a scenario runs in.

    A prescribed aerostat uses its ``leash_force.mode``; a named aerostat (streamlined
    or sphere) runs as a rigid body on the leash.
    """
    if sc.aerostat.model is AerostatModel.PRESCRIBED:
        return Mode.PLATFORM if sc.leash_force.mode.value == "platform" else Mode.TOP
    return Mode.BODY


def solve_static(sc: Scenario, *, wind: WindFn, top_force: np.ndarray | None = None,
                 tension_floor: float = 50.0, tol: float = 1e-6, max_iter: int = 60,
                 platform_position: np.ndarray | None = None) -> StaticSolution:
    """Static equilibrium holding the platform at ``sc.geometry.platform_target()``.

    Parameters
    ----------
    sc : Scenario
    wind : callable  Mean wind velocity [m/s] at points (n, 3) → (n, 3).
    top_force : (3,) [N] or None  Prescribed top (or platform) force w; None = from the
        scenario (``leash_force.steady``, else
        :func:`lar_sim_node.model.leash_force.steady_leash_force`).
    tension_floor : float  Minimum top tension of any tether [N]; below it a tether is
        reported slack (and, for more than 3 tethers, the floor of the min-norm rule).
    tol : float  Platform force residual [N] at convergence.
    platform_position : (3,) [m] or None  Hold the platform here instead of the
        scenario's commanded point.

    Raises
    ------
    UnreachableGeometryError, SlackTetherError, StaticSolveError
    """
    wind = _height_table(wind)
    geo = sc.geometry
    g, rho = sc.environment.g, sc.environment.rho_air
    anchors = geo.winch_positions()
    r_p = geo.platform_target() if platform_position is None else np.asarray(
        platform_position, dtype=float)
    _check_reachable(r_p, anchors, geo.base_radius)
    mode = plant_mode(sc)
    N, NL = sc.discretization.tether_elements, sc.discretization.leash_elements
    aero = None
    if mode is Mode.BODY:
        leash, aero = trim_with_leash(sc, r_p, wind)
        w = aero.force.copy()
        leash_P, leash_T, f_leash, f_lump = leash
    else:
        w = _resolve_top_force(sc, r_p, wind, top_force, mode)
        if mode is Mode.TOP:
            leash_P, leash_T, f_leash, f_lump = solve_leash(
                r_p, w, sc.leash, NL, sc.leash_length, rho, g, wind)
        else:
            leash_P, leash_T, f_leash, f_lump = None, None, w.copy(), np.zeros(3)
    F_ext = _platform_external(sc, r_p, f_leash + f_lump, wind)
    lengths, nodes, tens, it = _solve_tethers(sc, anchors, r_p, F_ext, wind, tension_floor,
                                              tol, max_iter)
    system = TetherSystem.build(
        n_tethers=geo.n_tethers, n_el=N, n_leash_el=NL, mode=mode, anchors=anchors,
        tether_lengths=lengths, tether=sc.tether, leash=sc.leash,
        leash_length=sc.leash_length, platform=sc.platform, g=g, rho=rho)
    state = _assemble_state(system, nodes, leash_P, aero)
    resid = static_residual(sc, system, state, np.zeros(3) if mode is Mode.BODY else w, wind,
                            None if aero is None else aero.params)
    return StaticSolution(mode, anchors, r_p, lengths, nodes, tens, leash_P, leash_T,
                          np.asarray(w, dtype=float), f_leash, aero, resid, it, system, state)


def _height_table(wind: WindFn, z_max: float = 2000.0, dz: float = 0.25) -> WindFn:
    """Tabulate a mean wind that depends on height only (the power-law profile, eq. 3.26)
    and return a fast linear interpolant of it; the static solver evaluates the wind
    thousands of times. Checked against the original at a few points."""
    z = np.arange(0.0, z_max + dz, dz)
    table = wind(np.column_stack([np.zeros_like(z), np.zeros_like(z), z]))
    probe = np.array([[37.0, -81.0, 123.4], [-250.0, 160.0, 333.3]])
    direct = wind(probe)

    def interp(pts: np.ndarray) -> np.ndarray:
        h = np.clip(pts[:, 2], 0.0, z_max)
        return np.column_stack([np.interp(h, z, table[:, k]) for k in range(3)])

    if np.max(np.abs(interp(probe) - direct)) > 1e-6 * (1.0 + np.max(np.abs(direct))):
        return wind  # not a pure height profile: use it as it is
    return interp


def solve_static_for_lengths(sc: Scenario, lengths: np.ndarray, *, wind: WindFn,
                             top_force: np.ndarray | None = None,
                             guess: np.ndarray | None = None, tol: float = 1e-7,
                             max_iter: int = 20) -> StaticSolution:
    """The forward static problem: where the platform settles for given tether unstretched
    lengths [m] (Newton on the platform position around :func:`solve_static`, with a
    finite-difference Jacobian of the lengths; for 3 tethers)."""
    target = np.asarray(lengths, dtype=float)
    if len(target) != 3 or sc.geometry.n_tethers != 3:
        raise StaticSolveError("solve_static_for_lengths: implemented for 3 tethers")
    r = sc.geometry.platform_target() if guess is None else np.asarray(guess, dtype=float)
    for _ in range(max_iter):
        sol = solve_static(sc, wind=wind, top_force=top_force, platform_position=r)
        err = sol.tether_lengths - target
        if np.max(np.abs(err)) < tol:
            return sol
        J = np.empty((3, 3))
        for k in range(3):
            dr = np.zeros(3)
            dr[k] = 1e-3
            Lk = solve_static(sc, wind=wind, top_force=top_force,
                              platform_position=r + dr).tether_lengths
            J[:, k] = (Lk - sol.tether_lengths) / 1e-3
        r = r - np.linalg.solve(J, err)
    raise StaticSolveError(f"forward static solve did not converge (length error "
                           f"{np.max(np.abs(err)):.3g} m)")


def _check_reachable(r_p: np.ndarray, anchors: np.ndarray, R_B: float) -> None:
    if r_p[2] <= 0:
        raise UnreachableGeometryError(f"platform target z = {r_p[2]:.1f} m is not above "
                                       f"the ground")
    if np.hypot(r_p[0], r_p[1]) >= R_B:
        raise UnreachableGeometryError(
            f"platform target is {np.hypot(r_p[0], r_p[1]):.1f} m from the centre, outside "
            f"the winch circle (R_B = {R_B:.1f} m)")


def _resolve_top_force(sc: Scenario, r_p: np.ndarray, wind: WindFn,
                       top_force: np.ndarray | None, mode: Mode) -> np.ndarray:
    if top_force is not None:
        return np.asarray(top_force, dtype=float)
    if sc.leash_force.series_file:
        _, wv = load_force_series(sc)
        return wv.mean(axis=0)
    if sc.leash_force.steady is not None:
        return np.asarray(sc.leash_force.steady, dtype=float)
    h = sc.leash_length if mode is Mode.TOP else 0.0
    top = r_p + np.array([0.0, 0.0, h])
    return steady_leash_force(sc, wind(top[None, :])[0])


def _solve_tethers(sc: Scenario, anchors: np.ndarray, r_p: np.ndarray, F_ext: np.ndarray,
                   wind: WindFn, floor: float, tol: float,
                   max_iter: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Outer iteration of the tension split and the per-tether length solves."""
    n, N = len(anchors), sc.discretization.tether_elements
    g, rho, line = sc.environment.g, sc.environment.rho_air, sc.tether
    D = ((anchors - r_p).T / np.linalg.norm(anchors - r_p, axis=1))
    L = np.zeros(n)
    nodes = np.zeros((n, N + 1, 3))
    tens = np.zeros((n, N))
    guesses: list[np.ndarray | None] = [None] * n
    lumps = np.zeros((n, 3))
    for it in range(1, max_iter + 1):
        t = _split_tensions(D, -(F_ext + lumps.sum(axis=0)), floor)
        for i in range(n):
            if t[i] < floor:
                raise SlackTetherError(
                    f"tether {i + 1} would be slack: holding the platform at "
                    f"{np.round(r_p, 1).tolist()} m needs {t[i]:.1f} N in it "
                    f"(floor {floor:.0f} N)")
            L[i], nodes[i], tens[i] = _tether_for_tension(
                anchors[i], r_p, t[i], N, line, rho, g, wind, guesses[i], L[i], i)
            guesses[i] = nodes[i]
            top = nodes[i, -2] - nodes[i, -1]
            D[:, i] = top / np.linalg.norm(top)
            Fc, _ = _chain(nodes[i], np.full(N, L[i] / N), line, rho, g, wind)
            lumps[i] = Fc[-1] - tens[i, -1] * D[:, i]  # top element's weight/drag share
        resid = D @ tens[:, -1] + lumps.sum(axis=0) + F_ext
        if np.max(np.abs(resid)) < tol:
            return L, nodes, tens, it
    raise StaticSolveError(f"static equilibrium did not converge in {max_iter} iterations "
                           f"(platform residual {np.max(np.abs(resid)):.3g} N)")


def _tether_for_tension(A: np.ndarray, B: np.ndarray, t: float, N: int, line: LineParams,
                        rho: float, g: float, wind: WindFn, guess: np.ndarray | None,
                        L_prev: float, i: int) -> tuple[float, np.ndarray, np.ndarray]:
    """Unstretched length whose chain top tension equals ``t`` [N]; a tether too lightly
    loaded to hold itself against its weight and drag is reported as slack."""
    try:
        return _tether_length_secant(A, B, t, N, line, rho, g, wind, guess, L_prev, i)
    except StaticSolveError as exc:
        if isinstance(exc, SlackTetherError):
            raise
        chord = float(np.linalg.norm(B - A))
        weight = line.linear_density * chord * g
        U = wind(0.5 * (A + B)[None, :])[0]
        drag = 0.5 * rho * line.drag_coefficient * line.diameter * chord * float(U @ U)
        if t < 2.0 * (weight + drag):
            raise SlackTetherError(
                f"tether {i + 1} would be slack: {t:.0f} N at the top is too little to hold "
                f"{chord:.0f} m of tether against its weight ({weight:.0f} N) and drag "
                f"(~{drag:.0f} N); no taut equilibrium exists") from exc
        raise


def _tether_length_secant(A: np.ndarray, B: np.ndarray, t: float, N: int, line: LineParams,
                          rho: float, g: float, wind: WindFn, guess: np.ndarray | None,
                          L_prev: float, i: int) -> tuple[float, np.ndarray, np.ndarray]:
    """Unstretched length (secant on L) whose chain top tension equals ``t`` [N]."""
    L0 = L_prev if L_prev > 0 else _length_for_top_tension(A, B, t, line, g, i)
    P, T = _solve_chain(A, B, L0, N, line, rho, g, wind, guess)
    f0 = T[-1] - t
    if abs(f0) < 1e-12 * max(t, 1.0):
        return L0, P, T
    L1 = L0 * (1.0 + 1e-5)
    for _ in range(30):
        P1, T1 = _solve_chain(A, B, L1, N, line, rho, g, wind, P)
        f1 = T1[-1] - t
        if abs(f1) < 1e-12 * max(t, 1.0) or f1 == f0:
            return L1, P1, T1
        L0, L1, f0 = L1, L1 - f1 * (L1 - L0) / (f1 - f0), f1
        P = P1
    raise StaticSolveError(f"tether {i + 1}: length for top tension {t:.1f} N not found")


def _assemble_state(system: TetherSystem, nodes: np.ndarray, leash_P: np.ndarray | None,
                    aero: AerostatEquilibrium | None) -> np.ndarray:
    pos = np.zeros((system.n_free, 3))
    for i in range(system.n_tethers):
        for j in range(1, system.n_el):
            pos[system.tether_node(i, j)] = nodes[i, j]
    pos[system.platform_node] = nodes[0, -1]
    if leash_P is not None:
        last = system.n_leash_el if system.mode is Mode.TOP else system.n_leash_el - 1
        for k in range(1, last + 1):
            pos[system.leash_node(k)] = leash_P[k]
    body = None if aero is None else aero.body_state
    return system.pack(pos, body=body)
