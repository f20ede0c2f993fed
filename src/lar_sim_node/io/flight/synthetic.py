"""A flight record from a simulated run: what the field rig would have logged.

The generator side of the synthetic reference flights (``scripts/make_reference_flights.py``):
the thesis' records are not available, so the replay study is checked on flights made by
this model and labelled ``synthetic``.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from lar_sim_node.io.flight.schema import FlightDataError, FlightRecord

__all__ = ["flight_from_histories"]


def flight_from_histories(
    histories: Mapping[str, np.ndarray],
    *,
    use_truth: bool = False,
    metadata: Mapping[str, str] | None = None,
) -> FlightRecord:
    """A flight record as the field rig would have logged a simulated run.

    Rows are the 10 Hz controller instants ``control_t`` of a run (``RunResult.histories``
    of :func:`lar_sim_node.sim.loop.run_in_process` or ``lar run``): GPS fixes
    ``gps_platform`` / ``gps_aerostat`` (or the true positions with ``use_truth``), the
    load cells ``tether_tension_top`` and ``leash_tension``, the anemometer
    ``wind_platform`` and the encoder payouts ``measured_payout``, the 1 kHz plant rows
    sampled by zero-order hold at each instant.

    Parameters
    ----------
    histories : mapping of str to numpy.ndarray
        Run histories (keys as documented on ``RunResult``).
    use_truth : bool
        Positions from the plant's truth instead of the noisy GPS fixes.
    metadata : mapping of str to str, optional
        ``# key: value`` lines for the CSV (say ``synthetic: true`` and the seed).

    Notes
    -----
    For the synthetic reference flights in data/flights/ (the thesis' records are not available);
    replaying them uses w(t) of eq. 4.2 built from these same columns.
    """
    h = histories
    t_plant = np.asarray(h["t"], dtype=float)
    t = np.asarray(h["control_t"], dtype=float)
    if t.size == 0:
        raise FlightDataError("run histories: no controller rows (control_t is empty)")
    idx = np.clip(np.searchsorted(t_plant, t + 1e-12, side="right") - 1, 0, t_plant.size - 1)
    if use_truth:
        p, a = h["platform_position"][idx], h["aerostat_position"][idx]
    else:
        p, a = h["gps_platform"], h["gps_aerostat"]
    wind = np.asarray(h["wind_platform"], dtype=float)[idx]
    return FlightRecord(
        t=t.copy(),
        platform_position=np.array(p, dtype=float),
        aerostat_position=np.array(a, dtype=float),
        tether_tension=np.array(h["tether_tension_top"], dtype=float)[idx],
        leash_tension=np.array(h["leash_tension"], dtype=float)[idx],
        wind_speed=np.hypot(wind[:, 0], wind[:, 1]),
        wind_direction=np.mod(np.arctan2(wind[:, 1], wind[:, 0]), 2.0 * np.pi),
        payout=np.array(h["measured_payout"], dtype=float),
        wind_up=wind[:, 2].copy(),
        metadata=dict(metadata or {}),
    )
