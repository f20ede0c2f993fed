"""Summary statistics of a run, shared by ``lar simulate`` and ``lar run`` so both print
the same keys (means and standard deviations as in Tables 4.2, 4.4, 5.1–5.3), and the
run's event record."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

__all__ = ["Event", "EventLevel", "histories_of", "horizontal_sigma", "summarize"]


class EventLevel(IntEnum):
    """Severity of an :class:`Event`: the ``diagnostic_msgs/DiagnosticStatus`` levels.

    The same names and numbers as :class:`lar_msgs.convert.DiagLevel` (which this core
    module cannot import: ``lar_msgs.convert`` loads the ROS message packages), so a level
    crosses ``/diagnostics`` as ``DiagLevel(int(level))`` and back as
    ``EventLevel(int(level))``.
    """

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3


@dataclass(frozen=True)
class Event:
    """Something a run reports: a slack tether, a tripped watchdog, late steps, a respawn.

    The in-process loop records these; a graph run gets them from ``/diagnostics``.

    Attributes
    ----------
    t : float  Sim time [s].
    level : EventLevel  ``OK``, ``WARN``, ``ERROR`` or ``STALE`` (its name in JSON).
    name : str  ``"<role>: <check>"``, e.g. ``"winch: watchdog"`` (a node's own events
        name the check only; it prefixes its role when it publishes them).
    message : str  What happened.
    values : tuple[tuple[str, str], ...]  Key-value details (diagnostics ``values``).
    """

    t: float
    level: EventLevel
    name: str
    message: str
    values: tuple[tuple[str, str], ...] = ()

    @property
    def is_warning(self) -> bool:
        """True unless the level is ``OK``."""
        return self.level is not EventLevel.OK

    def as_dict(self) -> dict[str, object]:
        """``{"t", "level", "name", "message"}`` (the JSON form; ``level`` is its name)."""
        return {"t": self.t, "level": self.level.name, "name": self.name,
                "message": self.message}

    def line(self) -> str:
        """One line for a summary: ``"t=1.234 s winch: watchdog: no command ..."``."""
        return f"t={self.t:.3f} s {self.name}: {self.message}"


def horizontal_sigma(sx: float, sy: float) -> float:
    r"""Horizontal σ, the project's one definition (``docs/definitions.md``).

    .. math:: \sigma_h = \sqrt{(\sigma_x^2 + \sigma_y^2) / 2}

    the per-axis RMS of the x and y standard deviations ("Horiz. position" of Tables 4.2
    and 4.3), not the magnitude √(σx² + σy²), which is √2 larger.

    Parameters
    ----------
    sx, sy : float
        Standard deviations of x and y, each about its own mean [any length unit, m in
        this project].

    Returns
    -------
    float
        σ_h, in the unit of ``sx`` and ``sy``.
    """
    return math.hypot(float(sx), float(sy)) / math.sqrt(2.0)


def histories_of(obj: object) -> dict[str, np.ndarray]:
    """Time histories as a dict of arrays, from a mapping or a record with attributes
    (e.g. :class:`~lar_sim_node.plant.PlantOutputs`)."""
    if isinstance(obj, Mapping):
        return {str(k): np.asarray(v) for k, v in obj.items()}
    fields = getattr(obj, "__dataclass_fields__", None) or vars(obj)
    return {k: np.asarray(getattr(obj, k)) for k in fields}


def _stats(a: np.ndarray) -> tuple[list[float], list[float]]:
    return np.mean(a, axis=0).tolist(), np.std(a, axis=0).tolist()


def summarize(histories: Mapping[str, np.ndarray] | object, *,
              skip_s: float = 0.0) -> dict[str, object]:
    """Statistics of the histories after the first ``skip_s`` seconds.

    Keys: ``platform_mean_m``, ``platform_std_m`` (3 each), ``tether_tension_mean_N``,
    ``tether_tension_std_N`` (one per tether, top element = load cell),
    ``leash_tension_mean_N``, ``leash_tension_std_N`` and, when an aerostat (or a free
    leash top) is modelled, ``aerostat_mean_m``, ``aerostat_std_m`` and (rigid body)
    ``aerostat_euler_std_deg``. Also ``duration_s``, ``samples`` and
    ``slack_samples`` (samples with at least one slack element).
    """
    h = histories_of(histories)
    t = h["t"]
    keep = t >= (t[0] + skip_s if len(t) else 0.0)
    if not np.any(keep):
        raise ValueError(f"summary: nothing left after skipping {skip_s} s of a "
                         f"{float(t[-1] - t[0]) if len(t) else 0.0:.3f} s run")
    out: dict[str, object] = {}
    out["platform_mean_m"], out["platform_std_m"] = _stats(h["platform_position"][keep])
    out["tether_tension_mean_N"], out["tether_tension_std_N"] = _stats(
        h["tether_tension_top"][keep])
    lt = h["leash_tension"][keep]
    out["leash_tension_mean_N"] = float(np.mean(lt))
    out["leash_tension_std_N"] = float(np.std(lt))
    ap = h.get("aerostat_position")
    if ap is not None and np.all(np.isfinite(ap[keep])):
        out["aerostat_mean_m"], out["aerostat_std_m"] = _stats(ap[keep])
    eu = h.get("aerostat_euler")
    if eu is not None and np.all(np.isfinite(eu[keep])):
        out["aerostat_euler_mean_deg"], out["aerostat_euler_std_deg"] = (
            np.degrees(v).tolist() for v in (np.mean(eu[keep], 0), np.std(eu[keep], 0)))
    out["duration_s"] = float(t[-1] - t[0] + (t[1] - t[0] if len(t) > 1 else 0.0))
    out["samples"] = int(np.count_nonzero(keep))
    if "slack" in h:
        out["slack_samples"] = int(np.count_nonzero(h["slack"][keep]))
    return out
