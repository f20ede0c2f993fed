"""The plant: the rig's physics as one object that advances in 1 ms output steps.

``Plant(scenario)`` builds the wind field, solves the static equilibrium (section 3.7)
and starts from it; :meth:`Plant.advance` integrates under the winch payouts it is given,
with the scenario's ``simulation.integrator``: RK4 sub-steps inside every output step
(compiled kernel :mod:`lar_sim_node.kernels.tethers`, the default) or ROS2 Rosenbrock-W
macro steps of ``simulation.integrator_step`` with the 1 ms rows interpolated
(:mod:`lar_sim_node.kernels.ros2`, for batch work; docs/integrator.md). The same object
serves ``lar simulate`` (in-process) and the plant node (``lar run``).

The plant's mathematics has one public entry: :meth:`Plant.rhs` (ẋ = F(x, u)) and
:meth:`Plant.jacobian` (∂F/∂x, ∂F/∂u), both over the workspace of :meth:`Plant.workspace`
(:func:`lar_sim_node.kernels.workspace.build_workspace`); analysis and benchmarks use
these, never the plant's private fields.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from lar_sim_node.errors import LarConfigError, NumericalInstabilityError
from lar_sim_node.kernels import ros2
from lar_sim_node.kernels import tethers as kn
from lar_sim_node.kernels.records import Forcing, Outputs, Window
from lar_sim_node.kernels.workspace import KernelWorkspace, build_workspace, structure_of
from lar_sim_node.model.assembly import Mode
from lar_sim_node.model.forcing import load_force_series
from lar_sim_node.model.leash_force import force_at
from lar_sim_node.model.scenario import Scenario
from lar_sim_node.model.wind import build_scenario_wind
from lar_sim_node.statics.equilibrium import StaticSolution, solve_static
from lar_wind.field import WindField

__all__ = ["H_LAMBDA", "Plant", "PlantOutputs", "build_scenario_wind"]

#: RK4 sub-step criterion h·|λ|max ≤ H_LAMBDA (the real-axis limit is 2.785; the bound
#: used for λ is a Gershgorin over-estimate, see docs/integrator.md).
H_LAMBDA = 2.6


@dataclass(frozen=True)
class PlantOutputs:
    """Outputs of ``n`` plant steps, sampled at the end of each step (world frame, SI).

    Attributes
    ----------
    t : (n,) [s]
    platform_position, platform_velocity : (n, 3) [m], [m/s]
    aerostat_position, aerostat_velocity : (n, 3)  Aerostat centre of mass (BODY mode),
        the free top leash node (TOP mode), NaN without a leash (PLATFORM mode).
    aerostat_euler : (n, 3) [rad]  Roll, pitch, yaw (NaN without an aerostat body).
    tether_tension_top, tether_tension_bottom : (n, n_tethers) [N]
    leash_tension : (n,) [N]  At the aerostat end (|w| in PLATFORM mode).
    leash_force_platform : (n, 3) [N]  Force of the leash (or w) on the platform.
    wind_platform : (n, 3) [m/s]  Wind at the platform.
    slack : (n,) int  Slack elements at the end of the step.
    substeps : (n,) int  RK4 sub-steps taken in the step (ROS2: the sub-steps of the
        macro step that ended in this row, 0 inside a macro step).
    """

    t: np.ndarray
    platform_position: np.ndarray
    platform_velocity: np.ndarray
    aerostat_position: np.ndarray
    aerostat_velocity: np.ndarray
    aerostat_euler: np.ndarray
    tether_tension_top: np.ndarray
    tether_tension_bottom: np.ndarray
    leash_tension: np.ndarray
    leash_force_platform: np.ndarray
    wind_platform: np.ndarray
    slack: np.ndarray
    substeps: np.ndarray

    @classmethod
    def empty(cls, n: int, n_tethers: int) -> PlantOutputs:
        v3 = [np.zeros((n, 3)) for _ in range(7)]
        return cls(np.zeros(n), v3[0], v3[1], v3[2], v3[3], v3[4], np.zeros((n, n_tethers)),
                   np.zeros((n, n_tethers)), np.zeros(n), v3[5], v3[6],
                   np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64))

    @classmethod
    def concatenate(cls, parts: list[PlantOutputs]) -> PlantOutputs:
        """Join consecutive outputs along time."""
        names = cls.__dataclass_fields__
        return cls(**{k: np.concatenate([getattr(p, k) for p in parts]) for k in names})


class Plant:
    """The tethered structure (and aerostat) from its static equilibrium onward.

    Parameters
    ----------
    scenario : Scenario
    seed : int, optional  Run seed (default: the scenario's); feeds the wind stream.
    duration : float, optional  Length of wind record to prepare [s] (default: the
        scenario's duration; the field repeats after that).
    wind : WindField, optional  Use this wind field instead of building one.
    n_sub_min : int  Minimum RK4 sub-steps per output step (tests use 2× the automatic
        count to check convergence).
    """

    def __init__(self, scenario: Scenario, *, seed: int | None = None,
                 duration: float | None = None, wind: WindField | None = None,
                 n_sub_min: int = 1, static: StaticSolution | None = None) -> None:
        self.scenario = scenario
        self.dt = scenario.simulation.dt
        self.wind = wind if wind is not None else build_scenario_wind(
            scenario, duration=duration, seed=seed)
        # the equilibrium in the mean wind of t = 0 (including a trend's factor at t = 0)
        self.equilibrium = static if static is not None else solve_static(
            scenario, wind=lambda pts: self.wind.mean_velocity(pts, t=0.0))
        self.system = self.equilibrium.system
        self.mode = self.system.mode
        self._x = self.equilibrium.state.copy()
        self.t = 0.0
        self.n_sub_min = int(n_sub_min)
        self._wt, self._wv = self._force_series()
        aero = self.equilibrium.aerostat
        self._P_aero = aero.params if aero is not None else np.zeros(1)
        self._structure = structure_of(self.system, self._P_aero)
        self.integrator = scenario.simulation.integrator
        self._macro = max(1, round(scenario.simulation.integrator_step / self.dt))
        self._tree: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._ros2_entry: Callable[..., int] | None = None
        if self.integrator == "ros2":
            try:
                self._tree = ros2.tree_order(self.system.EI, self.system.n_free)
            except ValueError as exc:
                raise LarConfigError(f"simulation.integrator: {exc}") from None

    @property
    def n_tethers(self) -> int:
        return self.system.n_tethers

    @property
    def state(self) -> np.ndarray:
        """Copy of the current state vector (layout: :mod:`lar_sim_node.kernels.tethers`)."""
        return self._x.copy()

    def set_state(self, x: np.ndarray, t: float | None = None) -> None:
        """Replace the state (and optionally the time), e.g. for perturbation tests."""
        x = np.asarray(x, dtype=float)
        if x.shape != self._x.shape:
            raise ValueError(f"state: expected shape {self._x.shape}, got {x.shape}")
        self._x = x.copy()
        if t is not None:
            self.t = float(t)

    def _force_series(self) -> tuple[np.ndarray, np.ndarray]:
        sc = self.scenario
        if self.mode is not Mode.BODY and sc.leash_force.series_file:
            return load_force_series(sc)
        return np.zeros(1), np.ascontiguousarray(self.equilibrium.top_force[None, :])

    def advance(self, payout: np.ndarray, payout_rate: np.ndarray) -> PlantOutputs:
        """Integrate ``len(payout)`` steps of ``dt``.

        Parameters
        ----------
        payout : (n_steps, n_tethers) [m]  Winch payout u at the start of each step
            (change of the bottom element's unstretched length, eq. 3.25; > 0 pays out).
        payout_rate : (n_steps, n_tethers) [m/s]  Payout speed held over each step.

        Raises
        ------
        NumericalInstabilityError
            If the state stops being finite (with a dump of the worst nodes).
        """
        u = np.ascontiguousarray(payout, dtype=float)
        ud = np.ascontiguousarray(payout_rate, dtype=float)
        nt = self.n_tethers
        if u.ndim != 2 or u.shape[1] != nt or ud.shape != u.shape:
            raise ValueError(f"payout/payout_rate: expected shape (n_steps, {nt}), got "
                             f"{u.shape} and {ud.shape}")
        n = u.shape[0]
        o = PlantOutputs.empty(n, nt)
        x = self._x.copy()
        win = Window(self.t, self.dt, self.n_sub_min, H_LAMBDA, u, ud)
        fo = Forcing(self.wind.arrays, self._wt, self._wv)
        outs = Outputs(*[getattr(o, name) for name in Outputs._fields])
        if self._tree is None:
            bad = kn.advance(x, win, self._structure, fo, outs)
        else:
            bad = self._ros2_advance(x, win, self._structure, fo, outs, self._macro, self._tree)
        if bad >= 0:
            t_bad = self.t + (bad + 1) * self.dt
            if self._tree is not None and np.all(np.isfinite(x)):
                raise NumericalInstabilityError(
                    f"ros2 integrator: the step ending by t = {t_bad:.3f} s failed its error "
                    f"check even split {2 ** ros2.MAX_SPLIT}-fold (the scenario is outside "
                    "what it handles; set simulation.integrator=rk4)")
            raise NumericalInstabilityError(self._dump(x, t_bad))
        self._x = x
        self.t = self.t + n * self.dt
        if self.mode is Mode.PLATFORM:
            w = force_at(o.t, self._wt, self._wv)
            o.leash_force_platform[:] = w
            o.leash_tension[:] = np.linalg.norm(w, axis=1)
        return o

    def _ros2_advance(self, *args: object) -> int:
        """:func:`lar_sim_node.kernels.ros2.advance` without numba's per-call dispatch.

        The first call goes through the dispatcher (compiling or loading the cache); the
        argument types of a plant never change after that (the same records of float64
        arrays), so later calls go straight to the compiled overload, which saves the
        typing of ~40 record fields per call (≈ 10 % of a 100-step window's cost).
        """
        if self._ros2_entry is not None:
            return self._ros2_entry(*args)
        bad = int(ros2.advance(*args))
        sigs = ros2.advance.signatures
        if len(sigs) == 1:  # unambiguous: these arguments compiled to this one overload
            self._ros2_entry = ros2.advance.overloads[sigs[0]].entry_point
        return bad

    def workspace(self, x: np.ndarray | None = None, *, still_air: bool = False,
                  force: np.ndarray | None = None) -> KernelWorkspace:
        """Kernel workspace for evaluations around state ``x`` (default: the current one).

        Parameters
        ----------
        x : (n_state,), optional  State whose geometry places the wind samples.
        still_air : bool  No wind; otherwise the mean wind (no gusts, no trend) at the
            element midpoints, the platform and the aerostat's cm of ``x``, held.
        force : (3,) [N], optional  A constant prescribed leash force instead of the
            plant's series (ignored in BODY mode, where the aerostat pulls).
        """
        xx = self._x if x is None else np.asarray(x, dtype=float)
        return build_workspace(self.system, xx,
                               wind=None if still_air else self.wind.mean_velocity,
                               P_aero=self._P_aero,
                               series=None if force is not None else (self._wt, self._wv),
                               force=force)

    def rhs(self, x: np.ndarray | None = None, u: np.ndarray | None = None, *,
            udot: np.ndarray | None = None, t: float = 0.0,
            workspace: KernelWorkspace | None = None) -> np.ndarray:
        """ẋ = F(x, u) of the compiled kernel (eqs. 3.1–3.25, 6.2 order).

        Parameters
        ----------
        x : (n_state,), optional  State (default: the current one).
        u : (n_tethers,) [m], optional  Payouts (default 0, the equilibrium lengths).
        udot : (n_tethers,) [m/s], optional  Payout speeds (default 0).
        t : float  Time [s] (for the prescribed force series).
        workspace : KernelWorkspace, optional  Default: :meth:`workspace` at ``x``.
        """
        xx = self._x if x is None else np.asarray(x, dtype=float)
        ws = self.workspace(xx) if workspace is None else workspace
        uu = np.zeros(self.n_tethers) if u is None else u
        return ws.rhs(xx, uu, udot, t)

    def jacobian(self, x: np.ndarray | None = None, u: np.ndarray | None = None, *,
                 delta: float = 1e-6,
                 workspace: KernelWorkspace | None = None) -> tuple[np.ndarray, np.ndarray]:
        """∂F/∂x and ∂F/∂u of :meth:`rhs` by central differences.

        Parameters
        ----------
        x, u, workspace : as in :meth:`rhs` (the wind stays at the workspace's samples).
        delta : float  Perturbation Δ [m, m/s, rad] of every state and input.

        Returns
        -------
        A : (n_state, n_state)  [1/s, 1/s²]
        B : (n_state, n_tethers)  Per metre of payout.

        Notes
        -----
        Eq. 3.33: column ``i`` is ``(F(x + Δ e_i) − F(x − Δ e_i)) / 2Δ``.
        """
        x0 = self._x.copy() if x is None else np.asarray(x, dtype=float)
        u0 = np.zeros(self.n_tethers) if u is None else np.asarray(u, dtype=float)
        ws = self.workspace(x0) if workspace is None else workspace
        n, m = len(x0), len(u0)
        A = np.empty((n, n))
        for i in range(n):
            e = np.zeros(n)
            e[i] = delta
            A[:, i] = (ws.rhs(x0 + e, u0) - ws.rhs(x0 - e, u0)) / (2 * delta)
        B = np.empty((n, m))
        for j in range(m):
            e = np.zeros(m)
            e[j] = delta
            B[:, j] = (ws.rhs(x0, u0 + e) - ws.rhs(x0, u0 - e)) / (2 * delta)
        return A, B

    def _dump(self, x: np.ndarray, t: float) -> str:
        pos, vel, _ = self.system.unpack(x)
        bad = np.where(~np.all(np.isfinite(pos) & np.isfinite(vel), axis=1))[0]
        rows = ", ".join(f"node {i}" for i in bad[:6])
        p = self.system.platform_node
        return (f"non-finite state at t = {t:.3f} s ({len(bad)} nodes: {rows}); the last "
                f"finite platform position was {np.round(self._x[6 * p + 1::2][:3], 3)}"
                if len(bad) else f"non-finite aerostat state at t = {t:.3f} s")

