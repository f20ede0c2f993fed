"""Named records of arrays the compiled tether kernel takes instead of ~30 positionals.

numba types a ``typing.NamedTuple`` of arrays and scalars by its fields and passes it into
compiled code as one value (field access costs nothing), the way
:class:`lar_wind.kernel.WindArrays` already carries the wind field. The kernel
(:mod:`lar_sim_node.kernels.tethers`) takes

* :class:`Structure` — what does not change over a run: topology, element table,
  constants, anchors, aerostat parameters and the elements the outputs report;
* :class:`Held` — the inputs held over a step: the wind at the samples and the prescribed
  leash-force series;
* :class:`Scratch` — the per-node and per-element work arrays an evaluation fills;
* :class:`Window`, :class:`Forcing`, :class:`Outputs` — a call of
  :func:`~lar_sim_node.kernels.tethers.advance`: the steps to take, the wind field and
  force series, and the arrays the step outputs are written into.

The entry points unpack the records once per call into the positional implementations
(reading fields inside the hot loop cost 11–16 %, see the note in ``tethers.py``). This
file is part of the kernel's numba cache key (field order is compiled in).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from lar_wind.kernel import WindArrays

__all__ = ["Forcing", "Held", "Outputs", "Scratch", "Structure", "Window"]


class Structure(NamedTuple):
    """The tethered structure as the kernel reads it (layouts in
    :mod:`lar_sim_node.model.layout`).

    Attributes
    ----------
    EI : (ne, 3) int64  Element end nodes and winch index (−1: none).
    E : (ne, 6)  Element table: l_u0 [m], EA [N], b·l [N·s], d [m], C_d [-], μ [kg/m].
    C : (11,)  Constants: g [m/s²], ρ [kg/m³], counts and node ids, platform mass [kg]
        and drag area [m²].
    anchors : (n_tethers, 3) [m]  Winch positions.
    P_aero : (90,) or (1,)  Packed aerostat parameters (BODY mode) or a placeholder.
    top_el, bot_el : (n_tethers,) int64  Top (platform-end) and bottom element per tether.
    leash_top_el, leash_bot_el : int  Leash elements at the aerostat and platform ends
        (−1: no leash).
    """

    EI: np.ndarray
    E: np.ndarray
    C: np.ndarray
    anchors: np.ndarray
    P_aero: np.ndarray
    top_el: np.ndarray
    bot_el: np.ndarray
    leash_top_el: int
    leash_bot_el: int


class Held(NamedTuple):
    """Inputs held constant over one output step (and its RK4 sub-steps).

    Attributes
    ----------
    wind_el : (ne, 3) [m/s]  Wind at the element midpoints.
    wind_p, wind_cm : (3,) [m/s]  Wind at the platform and the aerostat's cm.
    wt, wv : (k,) [s], (k, 3) [N]  Prescribed leash-force series (one row: constant).
    """

    wind_el: np.ndarray
    wind_p: np.ndarray
    wind_cm: np.ndarray
    wt: np.ndarray
    wv: np.ndarray


class Scratch(NamedTuple):
    """Work arrays of one right-hand-side evaluation (contents on return: its results).

    Attributes
    ----------
    pos, vel : (nn, 3) [m], [m/s]  Node kinematics (free nodes, anchors, attachment
        point; the anchor rows must hold the anchors).
    force : (nn, 3) [N]  Net nodal forces.
    mass : (nn,) [kg]  Lumped nodal masses.
    tension : (ne,) [N]  Element tensions.
    w_force : (3,) [N]  Prescribed leash force at the evaluation time.
    """

    pos: np.ndarray
    vel: np.ndarray
    force: np.ndarray
    mass: np.ndarray
    tension: np.ndarray
    w_force: np.ndarray


class Window(NamedTuple):
    """The output steps one :func:`~lar_sim_node.kernels.tethers.advance` call takes.

    Attributes
    ----------
    t0 : float [s]  Time at the start of the window.
    dt : float [s]  Output step.
    n_sub_min : int  Minimum RK4 sub-steps per output step.
    h_lambda : float  Sub-step criterion h·|λ|max ≤ h_lambda.
    payout : (n_steps, n_tethers) [m]  Winch payout at the start of each step (eq. 3.25).
    prate : (n_steps, n_tethers) [m/s]  Payout speed held over each step.
    """

    t0: float
    dt: float
    n_sub_min: int
    h_lambda: float
    payout: np.ndarray
    prate: np.ndarray


class Forcing(NamedTuple):
    """The external inputs of a window: the wind field and the leash-force series.

    Attributes
    ----------
    W : WindArrays  Wind field, sampled at the start of each step and held.
    wt, wv : (k,) [s], (k, 3) [N]  Prescribed leash-force series.
    """

    W: WindArrays
    wt: np.ndarray
    wv: np.ndarray


class Outputs(NamedTuple):
    """Arrays the step outputs are written into, one row per step (the fields of
    :class:`lar_sim_node.plant.PlantOutputs`, same names and meaning)."""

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
