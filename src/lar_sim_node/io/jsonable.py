"""Plain JSON values from NumPy results: the one converter used by reports and the CLI.

Studies write ``report.json`` files and the ``lar`` command prints ``--json``; both hold
NumPy arrays and scalars, enums and NaN. :func:`to_jsonable` turns them into lists,
floats, ints and ``None`` so :func:`json.dumps` accepts them and the JSON is strict (no
``NaN`` literal). It lives in ``io`` (below studies and the CLI) so that a study never
imports the CLI.
"""

from __future__ import annotations

from collections.abc import Mapping
from enum import Enum

import numpy as np

__all__ = ["to_jsonable"]


def to_jsonable(obj: object) -> object:
    """NumPy arrays/scalars → lists/floats, recursively; NaN and ±inf → None; Enum → value.

    Parameters
    ----------
    obj : object
        A mapping, sequence, array, scalar or anything else (returned unchanged).

    Returns
    -------
    object
        The same structure built from ``dict``, ``list``, ``float``, ``int``, ``str``,
        ``bool`` and ``None`` (tuples become lists, mapping keys strings).
    """
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return None if not np.isfinite(f) else f
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, Enum):
        return obj.value
    return obj
