"""The thesis' numbers, transcribed once: ``config/thesis/values.yaml`` (shipped in the package,
``lar_sim_node/resources/config/thesis/values.yaml``).

Every thesis number a study, test or document compares against is read from that file
through :func:`thesis_value`; none is typed anywhere else. The file is keyed by table or
figure (``table_3_2``, ``figure_4_6``) and then by a row key (dotted for tables with
columns: ``flight_1.platform_sigma_z.measured``); each entry holds ``value`` and
``unit`` (and may hold ``note``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import yaml

from lar_sim_node.errors import LarConfigError

__all__ = ["ThesisValue", "thesis_table", "thesis_value", "values_path"]


@dataclass(frozen=True)
class ThesisValue:
    """One thesis number: ``value`` [``unit``] from ``source`` (table/figure and row);
    ``printed`` is the string as the seed text prints it (empty when not given)."""

    value: float
    unit: str
    source: str
    note: str = ""
    printed: str = ""


def values_path() -> Path:
    """The values file: ``thesis/values.yaml`` of the shipped ``config/`` (importlib.resources)."""
    from lar_sim_node.config.search import shipped_config_dir

    return shipped_config_dir() / "thesis" / "values.yaml"


@cache
def _load() -> dict[str, Any]:
    path = values_path()
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise LarConfigError(f"thesis values: cannot read {path}: {exc.strerror}") from None
    if not isinstance(data, dict):
        raise LarConfigError(f"thesis values: {path} is not a mapping of tables")
    return data


def thesis_table(table: str) -> dict[str, ThesisValue]:
    """Every value of one table or figure, by row key."""
    data = _load()
    if table not in data:
        known = ", ".join(sorted(data))
        raise LarConfigError(f"thesis values: no table {table!r}; known: {known}")
    entry = data[table]
    caption = str(entry.get("caption", table))
    out: dict[str, ThesisValue] = {}

    def walk(prefix: str, node: Any) -> None:
        if isinstance(node, dict) and "value" in node:
            out[prefix] = ThesisValue(float(node["value"]), str(node.get("unit", "-")),
                                      f"{caption}: {prefix}", str(node.get("note", "")),
                                      str(node.get("printed", "")))
        elif isinstance(node, dict):
            for k, v in node.items():
                walk(f"{prefix}.{k}" if prefix else str(k), v)
        else:
            raise LarConfigError(f"thesis values: {table}.{prefix} has no value/unit entry")

    walk("", entry.get("values", {}))
    return out


def thesis_value(table: str, key: str) -> ThesisValue:
    """One thesis number, e.g. ``thesis_value("table_3_2", "m_ax")``."""
    rows = thesis_table(table)
    if key not in rows:
        raise LarConfigError(f"thesis values: {table} has no row {key!r}; "
                             f"known: {', '.join(sorted(rows))}")
    return rows[key]
