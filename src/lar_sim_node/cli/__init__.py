"""The ``lar`` command: one entry point, subcommands discovered from ``cmd_*.py`` modules.

Each ``lar_sim_node/cli/cmd_<name>.py`` module defines ``register(subparsers)`` which adds
its subparser(s) and sets ``func`` (a callable taking the parsed ``argparse.Namespace`` and
returning an exit status). New subcommands need no edit here.

Every :class:`~lar_sim_node.errors.LarError` becomes one line on stderr: exit status 2
for configuration errors (bad YAML, unknown key, out-of-range value), 1 otherwise; any
other exception is a bug, reported in one line with exit status 3 (``LAR_DEBUG=1``
prints the traceback).
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
import traceback
from collections.abc import Sequence

from lar_sim_node.cli.common import configure_logging
from lar_sim_node.errors import LarConfigError, LarError

__all__ = ["build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with every discovered subcommand."""
    parser = argparse.ArgumentParser(
        prog="lar",
        description="Simulator of the LAR multi-tethered aerostat positioning system.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    package = importlib.import_module(__name__)
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda m: m.name):
        if info.name.startswith("cmd_"):
            module = importlib.import_module(f"{__name__}.{info.name}")
            module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``lar`` command line; returns the process exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    configure_logging()
    try:
        return int(args.func(args) or 0)
    except LarConfigError as exc:
        print(f"lar {args.command}: configuration error: {exc}", file=sys.stderr)
        return 2
    except LarError as exc:
        print(f"lar {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"lar {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: say so in one line, full traceback on request
        if os.environ.get("LAR_DEBUG"):
            traceback.print_exc()
        print(f"lar {args.command}: internal error: {type(exc).__name__}: {exc} "
              "(set LAR_DEBUG=1 for the traceback)", file=sys.stderr)
        return 3


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
