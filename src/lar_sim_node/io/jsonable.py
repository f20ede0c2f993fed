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

__all__ = ["VERSION_KEY", "to_jsonable", "version_array", "with_version"]

VERSION_KEY = "lar_sim_version"
"""The key under which every JSON document and ``.npz`` the ``lar`` command writes records
the package version (:func:`lar_sim_node.version`)."""


def with_version(doc: Mapping[str, object]) -> dict[str, object]:
    """``doc`` with ``"lar_sim_version": <version>`` added (the last key)."""
    from lar_sim_node import version

    return {**doc, VERSION_KEY: version()}


def version_array() -> dict[str, np.ndarray]:
    """``{"lar_sim_version": array("<version>")}`` to pass to :func:`numpy.savez` (a 0-d
    string array: read back without pickle as ``str(npz["lar_sim_version"])``)."""
    from lar_sim_node import version

    return {VERSION_KEY: np.array(version())}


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
