"""``lar import-flight CSV OUT_BAG`` and ``lar export BAG OUT.csv``: flight data ⇄ bags.

The CSV schema is documented in :mod:`lar_sim_node.io.flight` and ``docs/recording.md``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["register"]


def _import(args: argparse.Namespace) -> int:
    from lar_sim_node.io.bag import StorageFormat
    from lar_sim_node.io.flight import import_flight_csv

    n = import_flight_csv(args.csv, args.out, storage=StorageFormat(args.storage))
    print(f"wrote {n} messages to {args.out}")
    return 0


def _export(args: argparse.Namespace) -> int:
    from lar_sim_node.io.flight import export_bag_csv

    if args.out.exists() and not args.force:
        from lar_sim_node.errors import LarConfigError

        raise LarConfigError(f"{args.out} exists already; pass --force to overwrite it")
    rows = export_bag_csv(args.bag, args.out)
    print(f"wrote {rows} rows to {args.out}")
    return 0


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``import-flight`` and ``export`` subcommands."""
    p = subparsers.add_parser(
        "import-flight",
        help="convert a flight CSV (documented schema) into a rosbag2 bag",
        description="Validate a flight CSV and write its samples as standard messages "
        "(GPS, load cells, wind, winch state, eq. 4.2 leash force) into a new bag.",
    )
    p.add_argument("csv", type=Path, help="flight CSV file")
    p.add_argument("out", type=Path, help="new bag folder")
    p.add_argument("--storage", choices=["mcap", "sqlite3"], default="mcap")
    p.set_defaults(func=_import)

    p = subparsers.add_parser(
        "export",
        help="write a bag's flight topics as a flight CSV",
        description="Rows at the /lar/gps/platform stamps; other topics by zero-order hold.",
    )
    p.add_argument("bag", type=Path, help="bag folder")
    p.add_argument("out", type=Path, help="CSV file to write")
    p.add_argument("--force", action="store_true", help="overwrite an existing CSV")
    p.set_defaults(func=_export)
