"""The studies, one module each; adding a study is one module and one line here."""

from __future__ import annotations

from lar_sim_node.studies.base import Study

__all__ = ["STUDIES", "get_study"]

from lar_sim_node.studies.catalog import bounce as _bounce
from lar_sim_node.studies.catalog import chapter6_core as _chapter6_core
from lar_sim_node.studies.catalog import linear_vs_nonlinear as _linear_vs_nonlinear

STUDIES: tuple[Study, ...] = (
    _bounce.STUDY,
    _linear_vs_nonlinear.STUDY,
    _chapter6_core.STUDY,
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
