"""Replay of a flight record through the tether-only model (sections 4.2.1, 5.2.3):
:mod:`~lar_sim_node.studies.replay.run` (the simulation and its statistics),
:mod:`~lar_sim_node.studies.replay.report` (table and report folder),
:mod:`~lar_sim_node.studies.replay.plots` (figures)."""

from lar_sim_node.studies.replay.report import report_markdown, write_report
from lar_sim_node.studies.replay.run import (
    ControllerChoice,
    LeashDirection,
    ReplayResult,
    Statistic,
    applied_leash_force,
    load_flight,
    replay_flight,
    replay_overrides,
    resolve_controller,
)

__all__ = [
    "ControllerChoice",
    "LeashDirection",
    "ReplayResult",
    "Statistic",
    "applied_leash_force",
    "load_flight",
    "replay_flight",
    "replay_overrides",
    "report_markdown",
    "resolve_controller",
    "write_report",
]
