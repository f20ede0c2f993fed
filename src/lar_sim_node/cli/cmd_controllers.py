"""``lar controllers [--json]``: the controllers a run can use, built-in and plugins.

One line per name of :func:`lar_controller.registry.available_controllers`: where it
comes from (``built-in`` or ``plugin <distribution> <version>``, an installed
``lar.controllers`` entry point, docs/controller_contract.md), whether it needs a gain
set, and its parameters. A plugin that does not load is listed with its one-line error
instead of its parameters (the others are unaffected); ``external`` (``lar run
--controller external``: a controller node of your own) is listed last.
"""

from __future__ import annotations

import argparse
import json

__all__ = ["register"]


def _rows() -> list[dict[str, object]]:
    from lar_controller.errors import ControllerPluginError
    from lar_controller.registry import all_controllers, make_controller

    rows: list[dict[str, object]] = []
    for name, info in sorted(all_controllers().items()):
        row: dict[str, object] = {"name": name, "origin": info.origin,
                                  "needs_gains": info.needs_gains}
        try:
            row["parameters"] = [s.name for s in getattr(make_controller(name), "schema", ())]
        except ControllerPluginError as exc:
            row["error"] = str(exc)
        rows.append(row)
    rows.append({"name": "external", "origin": "lar run only: a node of your own "
                 "(docs/controller_contract.md)", "needs_gains": False, "parameters": []})
    return rows


def run(args: argparse.Namespace) -> int:
    """Print the table (or JSON); exit 0 even when a plugin is broken (it is listed)."""
    rows = _rows()
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    width = max(len(str(r["name"])) for r in rows)
    for r in rows:
        params = r.get("parameters")
        names = ", ".join(str(p) for p in params) if isinstance(params, list) else ""
        what = f"error: {r['error']}" if "error" in r else (
            ("needs a gain set; " if r["needs_gains"] else "") + f"parameters: {names or 'none'}")
        print(f"{r['name']:<{width}}  {r['origin']}  {what}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add ``lar controllers``."""
    p = sub.add_parser("controllers", help="list the controllers (built-in and plugins)",
                       description="List every controller --controller accepts: the "
                                   "built-ins and those of installed 'lar.controllers' "
                                   "entry points, with their parameters.")
    p.add_argument("--json", action="store_true", help="print the list as JSON")
    p.set_defaults(func=run)
