"""Speed of the plant core: ``lar bench`` (core) figures.

* ``rhs_us`` — CPU µs per right-hand-side evaluation of the reference system (3 tethers ×
  10 elements, 2-element leash, prescribed force at the top, wind blowing), timed in a
  compiled loop so no Python overhead is counted;
* ``rtf`` (``rtf_cpu``) — simulated seconds per wall (CPU) second of
  :meth:`Plant.advance` on the same system with turbulent wind, 1 kHz output, the
  automatic (stable) sub-step count;
* ``rtf_full`` — the same for the complete model (aerostat rigid body, turbulent wind);
* ``rtf_full_ros2`` — the complete model with the batch integrator
  (``simulation.integrator=ros2``, 10 ms Rosenbrock-W steps, docs/integrator.md),
  timed in alternating slices with the RK4 plant so that ``ros2_speedup`` (the ratio of
  the two, paired) is insensitive to other load on the machine;
* ``static_s`` — seconds to solve the static equilibrium; ``wind_us`` — µs per wind
  lookup of 40 points.

Figures are wall-clock on whatever else the machine is doing: run on a quiet machine
and compare ratios measured in one run.
"""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from lar_sim_node.config.loader import load_scenario
from lar_sim_node.kernels import tethers as kn
from lar_sim_node.kernels.jitcache import pop_cache_dir, push_cache_dir
from lar_sim_node.plant import Plant

__all__ = ["REFERENCE", "bench_core"]

#: The reference system: the chapter 6 symmetric case, tether-only (force at the top).
REFERENCE = ("symmetric", ["aerostat.model=prescribed"])


push_cache_dir((__file__, *kn.KERNEL_SOURCES))


@njit(cache=True)
def _rhs_loop(n, x, st, held, sc):
    """``n`` right-hand sides through the positional implementation the step loop calls
    (:func:`lar_sim_node.kernels.tethers.advance` unpacks its records once per window, so
    the per-call unpacking of :func:`~lar_sim_node.kernels.tethers.rhs` is not timed)."""
    xdot = np.zeros_like(x)
    u = np.zeros(3)
    EI, E, C, P = st.EI, st.E, st.C, st.P_aero
    wind_el, wind_p, wind_cm, wt, wv = held
    pos, vel, force, mass, tension, w_force = sc
    acc = 0
    for i in range(n):
        x[0] += 1e-12 * i  # keep the compiler from hoisting the call
        acc += kn._rhs(0.0, x, u, u, EI, E, C, wind_el, wind_p, wind_cm, wt, wv, P, xdot, pos,
                       vel, force, mass, tension, w_force)
    return acc


pop_cache_dir()


def rhs_us(plant: Plant, n: int = 200_000) -> float:
    """µs per right-hand side of ``plant``'s system at its equilibrium, in its mean wind."""
    ws = plant.workspace()
    args = (plant.state, ws.structure, ws.held, ws.scratch)
    _rhs_loop(10, *args)
    best = np.inf
    for _ in range(3):  # CPU time of this process: other load on the machine does not count
        t0 = time.process_time()
        _rhs_loop(n, *args)
        best = min(best, (time.process_time() - t0) / n * 1e6)
    return float(best)


def rtf_paired(a: Plant, b: Plant, seconds: float = 20.0, window: int = 100,
               slices: int = 10) -> tuple[float, float]:
    """Wall-clock real-time factors of ``a`` and ``b`` advanced in alternating slices of
    ``seconds / slices`` (the same load on both), windows of ``window`` steps."""
    nt = a.n_tethers
    z = np.zeros((window, nt))
    a.advance(z[:2], z[:2])
    b.advance(z[:2], z[:2])
    n_win = max(1, round(seconds / a.dt / window / slices))
    wall = [0.0, 0.0]
    for _ in range(slices):
        for i, p in enumerate((a, b)):
            t0 = time.perf_counter()
            for _ in range(n_win):
                p.advance(z, z)
            wall[i] += time.perf_counter() - t0
    sim = slices * n_win * window * a.dt
    return sim / wall[0], sim / wall[1]


def rtf_of(plant: Plant, seconds: float = 20.0,
           window: int = 100) -> tuple[float, float, int]:
    """Real-time factor of ``plant.advance`` in windows of ``window`` steps — by the wall
    clock and by this process's CPU time (insensitive to other load on the machine) —
    and the largest sub-step count used."""
    nt = plant.n_tethers
    z = np.zeros((window, nt))
    plant.advance(z[:2], z[:2])  # compile / load the cache outside the timing
    n_win = round(seconds / plant.dt / window)
    t0 = time.perf_counter()
    c0 = time.process_time()
    sub = 0
    for _ in range(n_win):
        sub = max(sub, int(plant.advance(z, z).substeps.max()))
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    sim = n_win * window * plant.dt
    return sim / wall, sim / cpu, sub


def bench_core(seconds: float = 20.0) -> dict[str, float]:
    """All core figures (see the module docstring)."""
    name, overrides = REFERENCE
    sc = load_scenario(name, overrides)
    t0 = time.perf_counter()
    plant = Plant(sc, duration=seconds + 5.0)
    static_s = time.perf_counter() - t0
    out: dict[str, float] = {"rhs_us": rhs_us(plant)}
    out["rtf"], out["rtf_cpu"], out["substeps"] = rtf_of(plant, seconds)
    out["static_s"] = static_s
    full = Plant(load_scenario("symmetric"), duration=seconds + 5.0)
    out["rtf_full"], out["rtf_full_cpu"], out["substeps_full"] = rtf_of(full, seconds)
    out["full_mode"] = full.mode.value  # type: ignore[assignment]
    fast = Plant(load_scenario("symmetric", ["simulation.integrator=ros2"]),
                 duration=2 * seconds + 5.0, wind=full.wind, static=full.equilibrium)
    full = Plant(full.scenario, duration=2 * seconds + 5.0, wind=full.wind,
                 static=full.equilibrium)
    rk4_paired, out["rtf_full_ros2"] = rtf_paired(full, fast, seconds)
    out["ros2_speedup"] = out["rtf_full_ros2"] / rk4_paired
    from lar_wind.bench import kernel_cost_us

    out["wind_us"] = kernel_cost_us(40)
    return out
