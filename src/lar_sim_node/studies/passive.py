"""The passive system of chapter 4: the plant alone with every winch held (u = 0).

``lar simulate`` without a controller and the chapter-6 data script
(``scripts/make_chapter6_data.py``, the complete model's leash force in the flight-1
wind) both run it; it lives here, below the CLI, so that scripts never import a CLI
module.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from lar_sim_node.model.scenario import Scenario
from lar_sim_node.plant import Plant, PlantOutputs

__all__ = ["run_passive"]


def run_passive(sc: Scenario, *, duration: float, seed: int,
                progress: Callable[[float], None] | None = None,
                window: int = 500) -> PlantOutputs:
    """Plant only, winches fixed (u = 0): the passive system of chapter 4.

    Parameters
    ----------
    sc : Scenario
        The scenario (its controller is ignored).
    duration : float, keyword-only
        Simulated time [s].
    seed : int, keyword-only
        Run seed (wind, sensors).
    progress : callable, optional, keyword-only
        Called with the simulated time done so far [s] after each window.
    window : int, keyword-only
        Plant steps per :meth:`Plant.advance` call [-].

    Returns
    -------
    PlantOutputs
        Every 1 kHz plant row of the run.
    """
    plant = Plant(sc, seed=seed, duration=duration)
    n = round(duration / sc.simulation.dt)
    parts = []
    zeros = np.zeros((window, plant.n_tethers))
    done = 0
    while done < n:
        k = min(window, n - done)
        parts.append(plant.advance(zeros[:k], zeros[:k]))
        done += k
        if progress is not None:
            progress(done * sc.simulation.dt)
    return PlantOutputs.concatenate(parts)
