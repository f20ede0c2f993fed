"""The verdict and ensemble rules every study row uses (studies/base.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lar_sim_node.studies.base import Row, RowKind, Verdict, ensemble, relative_verdict


@pytest.mark.parametrize(("ours", "ci", "expected"), [
    (10.9, None, Verdict.REPRODUCED),           # mean inside ±10 % of 10
    (12.5, (7.0, 18.0), Verdict.PARTIAL),       # mean outside, only the interval reaches
    (11.5, None, Verdict.PARTIAL),              # inside 2 × tol
    (13.0, (12.5, 13.5), Verdict.DIFFERS),      # interval and mean beyond 2 × tol
    (9.2, (2.0, 30.0), Verdict.REPRODUCED),     # the mean decides, however wide the interval
])
def test_relative_verdict_mean_decides_interval_only_lifts_to_partial(ours, ci, expected):
    assert relative_verdict(ours, 10.0, 0.10, ci95=ci) is expected


def test_relative_verdict_without_reference_or_value():
    assert relative_verdict(1.0, None, 0.1) is Verdict.MISSING_INPUT
    assert relative_verdict(math.nan, 1.0, 0.1) is Verdict.MISSING_INPUT


def test_ensemble_interval_is_student_t_of_the_mean():
    mean, ci = ensemble([1.0, 3.0])
    # n = 2: t(0.975, 1) = 12.706, s = sqrt(2), half-width = 12.706 * sqrt(2) / sqrt(2)
    assert mean == 2.0 and ci == pytest.approx((2.0 - 12.7062047, 2.0 + 12.7062047))
    assert ensemble([4.0]) == (4.0, None)
    assert ensemble([2.0, math.nan, 4.0])[0] == 3.0
    rng = np.random.default_rng(0)
    hits = sum(lo <= 0.0 <= hi for lo, hi in (ensemble(rng.normal(size=5))[1]
                                              for _ in range(2000)))
    assert 0.93 < hits / 2000 < 0.97  # a 95 % interval covers the true mean 95 % of the time


def test_self_consistency_row_has_no_delta():
    r = Row("x", "mm", 2.0, RowKind.SELF_CONSISTENCY, Verdict.REPRODUCED, reference=1.0)
    assert r.delta is None
    assert Row("x", "mm", 2.0, RowKind.VALIDATION, Verdict.DIFFERS, reference=1.0).delta == 1.0
