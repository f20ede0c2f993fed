"""The studies, one module each; adding a study is one module and one line here."""

from __future__ import annotations

from lar_sim_node.studies.base import Study
from lar_sim_node.studies.catalog import (
    added_mass,
    bounce,
    chapter6_core,
    linear_vs_nonlinear,
    passive_statics,
    wind,
)

__all__ = ["STUDIES", "get_study"]

STUDIES: tuple[Study, ...] = (
    added_mass.STUDY,
    passive_statics.STUDY,
    wind.STUDY,
    bounce.STUDY,
    linear_vs_nonlinear.STUDY,
    chapter6_core.STUDY,
)
"""Every study, in the order of the thesis."""


def get_study(study_id: str) -> Study:
    """The study with id ``study_id`` (a named error listing the known ones otherwise)."""
    from lar_sim_node.errors import LarConfigError

    for s in STUDIES:
        if s.id == study_id:
            return s
    known = ", ".join(s.id for s in STUDIES) or "none"
    raise LarConfigError(f"unknown study {study_id!r}; known: {known}")
