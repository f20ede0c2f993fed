"""The scenario's wind field (section 3.6): :func:`build_scenario_wind`.

Here rather than in :mod:`lar_sim_node.plant` so that the static solver's callers
(``lar static``) can build the steady field without importing the compiled plant: the
field's mean wind is NumPy (:meth:`lar_wind.field.WindField.mean_velocity`).
"""

from __future__ import annotations

from lar_sim_node.model.scenario import Scenario
from lar_sim_node.seeds import rng_for
from lar_wind.field import WindField, build_wind_field

__all__ = ["build_scenario_wind"]


def build_scenario_wind(sc: Scenario, *, duration: float | None = None,
                        seed: int | None = None, steady: bool = False) -> WindField:
    """The scenario's wind field (turbulent if ``turbulence_intensity > 0`` and not
    ``steady``), seeded from the run's ``wind`` random stream (:mod:`lar_sim_node.seeds`)."""
    spec = sc.wind.without_turbulence() if steady else sc.wind
    dur = sc.simulation.duration if duration is None else duration
    s = sc.simulation.seed if seed is None else seed
    return build_wind_field(spec, duration=max(dur, 1.0) + 10.0, rng=rng_for(s, "wind"))
