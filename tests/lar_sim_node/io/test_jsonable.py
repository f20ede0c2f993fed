"""to_jsonable: NumPy results become strict JSON values."""

from __future__ import annotations

import json
from enum import Enum

import numpy as np

from lar_sim_node.io.jsonable import to_jsonable


class _Mode(Enum):
    LOCKSTEP = "lockstep"


def test_numpy_enums_and_non_finite_values_become_plain_json() -> None:
    doc = {1: np.array([[1.5, np.nan], [np.inf, -2.0]]), "n": np.int32(7),
           "x": (np.float32(0.25), float("-inf")), "mode": _Mode.LOCKSTEP, "s": "text"}
    out = to_jsonable(doc)
    assert out == {"1": [[1.5, None], [None, -2.0]], "n": 7, "x": [0.25, None],
                   "mode": "lockstep", "s": "text"}
    assert type(out["n"]) is int  # type: ignore[index]
    json.dumps(out, allow_nan=False)  # raises if a NaN slipped through
