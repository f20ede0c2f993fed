"""The flight record and eq. 4.2."""

from __future__ import annotations

import numpy as np
import pytest

from lar_sim_node.io.flight import (
    FlightDataError,
    leash_force,
)


def test_leash_force_is_eq_4_2() -> None:
    w = leash_force(np.array([100.0]), np.array([[0.0, 0.0, 0.0]]), np.array([[3.0, 0.0, 4.0]]))
    np.testing.assert_allclose(w, [[60.0, 0.0, 80.0]])
    with pytest.raises(FlightDataError, match="sample 0: platform and aerostat GPS coincide"):
        leash_force(np.array([1.0]), np.zeros((1, 3)), np.zeros((1, 3)))
