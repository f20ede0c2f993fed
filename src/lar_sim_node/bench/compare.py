"""``lar bench --compare``: our plant against MoorDyn on the same three tethers, same run.

The peer is MoorDyn-C (PyPI ``moordyn``, a dev extra). Its input file is written from
our scenario (:func:`moordyn_input`, nothing copied): the three tethers of the
tether-only bench case (:data:`lar_sim_node.bench.core.REFERENCE`) with their
unstretched lengths from our static equilibrium, ``N`` segments each, ``EA``, mass per
length, diameter, normal drag coefficient and internal damping ``b·l`` (MoorDyn's
``BA`` in N·s is the same coefficient of the strain rate, eq. 3.4), from fixed points at
the winches to one *coupled* point, the platform. The coupled point is driven with the
platform motion of our own run, 1 ms samples, so both codes see the same end motions.

What differs, on purpose or not, is said here so that the ratio stays honest:

* our run integrates the platform, the leash and the top force as well (MoorDyn only the
  lines); our drag is Driscoll–Nahon's loading functions in the turbulent wind (eq. 3.1),
  MoorDyn's is Morison-type normal drag in still air (no turbulence in MoorDyn's lines);
* MoorDyn's world has a water surface: the model is shifted down so that every node is
  "submerged" in a fluid of air density, and the mass per length is raised by the air it
  displaces (``ρ_air·πd²/4``) so that the net weight is ours (we have no buoyancy on the
  tethers); the sea bed lies 100 m below the winches, out of reach.

The figures are real-time factors of each code at its own stable step: ours the 1 ms
output step with the automatic RK4 sub-steps (:func:`lar_sim_node.bench.core.rtf_of`),
MoorDyn the largest ``1 ms / k`` that stays stable (:func:`stable_step`); reported as
the ratio ours/theirs, measured alternately in the same minutes (a noisy machine moves
both).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from lar_msgs.errors import UserError
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.model.scenario import Scenario
from lar_sim_node.statics.equilibrium import StaticSolution

__all__ = ["MOORDYN_VERSION", "MoorDynModel", "compare", "moordyn_input", "quiet_stdout",
           "require_moordyn", "stable_step"]

MOORDYN_VERSION = "2.7.2"
"""The pinned peer (setup.cfg ``dev`` extra)."""

_SEABED_BELOW_WINCHES = 100.0  # [m]
_SURFACE_ABOVE_TOP = 50.0  # [m] water surface above the highest node


def require_moordyn() -> object:
    """The ``moordyn`` module, or a :class:`UserError` saying how to get it."""
    try:
        import moordyn
    except ImportError:
        raise UserError(f"lar bench --compare needs MoorDyn (pip install "
                        f"moordyn=={MOORDYN_VERSION}, in the dev extra: pip install -e "
                        "'.[dev]')") from None
    return moordyn


class MoorDynModel:
    """A MoorDyn model of a static solution's tethers, written to a temporary folder.

    Attributes
    ----------
    text : str  The input file.
    z_shift : float  [m] MoorDyn z = our z − ``z_shift`` (everything below the surface).
    platform : (3,) [m]  The coupled point in MoorDyn's frame.
    """

    def __init__(self, sc: Scenario, sol: StaticSolution, *, dt: float) -> None:
        self.z_shift = float(np.max(sol.tether_nodes[..., 2])) + _SURFACE_ABOVE_TOP
        self.text = moordyn_input(sc, sol, dt=dt, z_shift=self.z_shift)
        self.platform = np.asarray(sol.platform_position, float) - [0.0, 0.0, self.z_shift]
        self.n_lines = int(sol.winch_positions.shape[0])
        self._dir = tempfile.TemporaryDirectory(prefix="lar-moordyn-")
        self.path = Path(self._dir.name) / "lar_tethers.dat"
        self.path.write_text(self.text)

    def create(self) -> object:
        """A MoorDyn system of the file (``moordyn.Create``), not yet initialised."""
        md = require_moordyn()
        with quiet_stdout():
            system = md.Create(str(self.path))  # type: ignore[attr-defined]
            md.SetVerbosity(system, md.LEVEL_NONE)  # type: ignore[attr-defined]
        return system

    def init(self, system: object, position: np.ndarray | None = None,
             velocity: np.ndarray | None = None) -> None:
        """``moordyn.Init`` with the coupled point at ``position`` (MoorDyn's frame;
        default the static platform position): MoorDyn's own initial condition, a
        catenary then ``TmaxIC`` = 5 s of dynamic relaxation."""
        md = require_moordyn()
        x = self.platform if position is None else position
        v = np.zeros(3) if velocity is None else velocity
        with quiet_stdout():
            md.Init(system, x, v)  # type: ignore[attr-defined]

    def fairlead_tensions(self, system: object) -> np.ndarray:
        """Tension of each line's top segment [N] (``GetLineFairTen``)."""
        md = require_moordyn()
        return np.array([md.GetLineFairTen(md.GetLine(system, i + 1))  # type: ignore[attr-defined]
                         for i in range(self.n_lines)])

    def close(self) -> None:
        self._dir.cleanup()


@contextlib.contextmanager
def quiet_stdout() -> Iterator[None]:
    """Send what MoorDyn's C++ core prints on file descriptor 1 to /dev/null meanwhile."""
    sys.stdout.flush()
    saved = os.dup(1)
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(null)


def moordyn_input(sc: Scenario, sol: StaticSolution, *, dt: float, z_shift: float) -> str:
    """MoorDyn v2 input file of ``sol``'s tethers: fixed winches, a coupled platform.

    Parameters
    ----------
    sc : Scenario  Line properties (``sc.tether``), environment (g, ρ_air), segments.
    sol : StaticSolution  Winch and platform positions, unstretched lengths.
    dt : float  MoorDyn's integration step ``dtM`` [s].
    z_shift : float  [m] subtracted from every z (MoorDyn's water surface is z = 0).
    """
    line = sc.tether
    rho, g = sc.environment.rho_air, sc.environment.g
    N = sc.discretization.tether_elements
    mass = line.linear_density + rho * math.pi * line.diameter**2 / 4.0  # net weight = ours
    W = np.asarray(sol.winch_positions, float)
    P = np.asarray(sol.platform_position, float)
    depth = z_shift - float(np.min(W[:, 2])) + _SEABED_BELOW_WINCHES
    rows = ["--------------------- MoorDyn Input File ------------------------------------",
            f"LAR tethers of scenario {sc.name} (written by lar bench --compare)",
            "----------------------- LINE TYPES ------------------------------------------",
            "TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx",
            "(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)",
            f"tether {line.diameter:.9g} {mass:.9g} {line.EA:.9g} {line.damping_bl:.9g} 0 "
            f"{line.drag_coefficient:.9g} 0 0 0",
            "---------------------------- POINTS -----------------------------------------",
            "ID Attachment X Y Z Mass Volume CdA Ca",
            "(#) (-) (m) (m) (m) (kg) (m^3) (m^2) (-)"]
    n = W.shape[0]
    for i in range(n):
        x, y, z = W[i]
        rows.append(f"{i + 1} Fixed {x:.9g} {y:.9g} {z - z_shift:.9g} 0 0 0 0")
    rows.append(f"{n + 1} Coupled {P[0]:.9g} {P[1]:.9g} {P[2] - z_shift:.9g} 0 0 0 0")
    rows += ["-------------------------- LINES -------------------------------------------",
             "ID LineType AttachA AttachB UnstrLen NumSegs LineOutputs",
             "(#) (name) (#) (#) (m) (-) (-)"]
    for i in range(n):
        rows.append(f"{i + 1} tether {i + 1} {n + 1} {sol.tether_lengths[i]:.12g} {N} -")
    rows += ["-------------------------- OPTIONS -----------------------------------------",
             f"{dt:.9g} dtM", f"{g:.9g} g", f"{rho:.9g} WtrDnsty", f"{depth:.9g} WtrDpth",
             "0.001 ICthresh", "5 TmaxIC", "0 WriteLog",
             "------------------------- need this line -----------------------------------",
             ""]
    return "\n".join(rows)


def _run_moordyn(model: MoorDynModel, motion: np.ndarray, velocity: np.ndarray,
                 step: float) -> tuple[float, float, bool]:
    """Drive the coupled point through ``motion`` (k, 3) in our frame at ``step`` [s];
    return (wall s, CPU s, stable: finite and within 5 × the static tensions)."""
    md = require_moordyn()
    system = model.create()
    shift = np.array([0.0, 0.0, model.z_shift])
    try:
        model.init(system, motion[0] - shift, velocity[0])
        T0 = model.fairlead_tensions(system)
        t0, c0 = time.perf_counter(), time.process_time()
        ok = True
        with quiet_stdout():  # its core prints the time at every step, even at LEVEL_NONE
            for k in range(1, len(motion)):
                f = md.Step(system, motion[k] - shift, velocity[k],  # type: ignore[attr-defined]
                            (k - 1) * step, step)
                if k % 100 == 0 and not (np.all(np.isfinite(f))
                                         and np.all(model.fairlead_tensions(system) < 5 * T0)):
                    ok = False
                    break
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    except RuntimeError:  # MoorDyn throws on NaN states
        return float("nan"), float("nan"), False
    finally:
        md.Close(system)  # type: ignore[attr-defined]
    return wall, cpu, ok


def stable_step(sc: Scenario, sol: StaticSolution, motion: np.ndarray, velocity: np.ndarray,
                output_dt: float, trial_s: float = 2.0, k_max: int = 8) -> float:
    """The largest MoorDyn step ``output_dt / k`` (k = 1 … ``k_max``) that stays stable
    for ``trial_s`` of the motion (NaN or any tension beyond 5 × static: unstable)."""
    n = min(len(motion), round(trial_s / output_dt) + 1)
    for k in range(1, k_max + 1):
        dt = output_dt / k
        model = MoorDynModel(sc, sol, dt=dt)
        try:
            _, _, ok = _run_moordyn(model, motion[:n], velocity[:n], output_dt)
        finally:
            model.close()
        if ok:
            return dt
    raise UserError(f"MoorDyn is unstable on this model even at {output_dt / k_max * 1e3:.3g} "
                    "ms steps")


def compare(seconds: float = 10.0, rounds: int = 2) -> dict[str, object]:
    """Real-time factors of our plant and of MoorDyn on the bench case, and their ratio.

    Our :class:`~lar_sim_node.plant.Plant` runs ``seconds`` of the tether-only bench case
    (recording the platform motion; then timed over the next ``seconds``); MoorDyn runs
    the same seconds of that motion at its stable step; the two are timed alternately
    ``rounds`` times and the best of each kept.
    """
    from lar_sim_node.bench.core import REFERENCE
    from lar_sim_node.plant import Plant

    md = require_moordyn()
    name, overrides = REFERENCE
    sc = load_scenario(name, overrides)
    plant = Plant(sc, duration=seconds + 5.0)
    sol = plant.equilibrium
    window = 100
    n_win = max(1, round(seconds / plant.dt / window))
    z = np.zeros((window, plant.n_tethers))
    pos, vel = [sol.platform_position[None, :]], [np.zeros((1, 3))]
    sub = 0
    for _ in range(n_win):  # record the motion (and compile) once
        o = plant.advance(z, z)
        pos.append(o.platform_position)
        vel.append(o.platform_velocity)
        sub = max(sub, int(o.substeps.max()))
    motion, velocity = np.vstack(pos), np.vstack(vel)
    dt_md = stable_step(sc, sol, motion, velocity, plant.dt)
    model = MoorDynModel(sc, sol, dt=dt_md)
    sim = n_win * window * plant.dt
    ours, theirs = [], []
    try:
        for _ in range(rounds):
            c0, t0 = time.process_time(), time.perf_counter()
            for _ in range(n_win):
                plant.advance(z, z)
            ours.append((sim / (time.perf_counter() - t0), sim / (time.process_time() - c0)))
            wall, cpu, ok = _run_moordyn(model, motion, velocity, plant.dt)
            if not ok:
                raise UserError(f"MoorDyn went unstable at {dt_md * 1e3:.3g} ms over "
                                f"{sim:g} s (stable over the 2 s trial)")
            theirs.append((sim / wall, sim / cpu))
        scheme = str(_time_scheme(model))
    finally:
        model.close()
    rtf, rtf_cpu = max(o[0] for o in ours), max(o[1] for o in ours)
    md_rtf, md_cpu = max(t[0] for t in theirs), max(t[1] for t in theirs)
    return {"case": f"{name} {' '.join(overrides)} (3 x {sc.discretization.tether_elements} "
                    "elements)",
            "simulated_s": sim, "ours_step_ms": plant.dt * 1e3, "ours_substeps": sub,
            "ours_rk4_step_ms": plant.dt / max(sub, 1) * 1e3, "ours_rtf": rtf,
            "ours_rtf_cpu": rtf_cpu, "moordyn_version": getattr(md, "__version__",
                                                                 MOORDYN_VERSION),
            "moordyn_time_scheme": scheme, "moordyn_step_ms": dt_md * 1e3,
            "moordyn_rtf": md_rtf, "moordyn_rtf_cpu": md_cpu,
            "ratio_rtf": rtf / md_rtf, "ratio_rtf_cpu": rtf_cpu / md_cpu}


def _time_scheme(model: MoorDynModel) -> object:
    md = require_moordyn()
    system = model.create()
    try:  # moordyn.GetTimeScheme of 2.7.2 drops the value: ask its C module
        import cmoordyn

        return cmoordyn.get_tscheme(system)
    except Exception:  # informative only
        return "default"
    finally:
        md.Close(system)  # type: ignore[attr-defined]
