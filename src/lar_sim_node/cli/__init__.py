"""The ``lar`` command: one entry point, subcommands discovered from ``cmd_*.py`` modules.

Each ``lar_sim_node/cli/cmd_<name>.py`` module defines ``register(subparsers)`` which adds
its subparser(s) and sets ``func`` (a callable taking the parsed ``argparse.Namespace`` and
returning an exit status). New subcommands need no edit here; option values are checked
while parsing by the types of :mod:`lar_sim_node.cli.args`.

Every error is one line on stderr. Exit status 2 for a user error: a bad command line
(``usage error``, from the parser) or any :class:`lar_msgs.errors.UserError` (a bad
scenario, part file, ``--set`` override, controller name or parameter, wind or topic
name: ``configuration error``); 1 for the other :class:`~lar_sim_node.errors.LarError` (the
physics or a node failed); any other exception is a bug, reported with exit status 3
(``LAR_DEBUG=1`` prints the traceback); Ctrl-C ends any command with exit status 130.

Top-level options: ``--version`` (from the installed package metadata), ``-q`` (warnings
and errors only, no progress bar) and ``-v`` (debug log lines), see
:func:`lar_sim_node.cli.common.verbosity_level`.

Start-up cost: building the parser imports every ``cmd_*`` module, so those modules and
:mod:`lar_sim_node.cli.args` import NumPy, SciPy, numba, python-control, rclpy,
matplotlib, Ray or rosbags only inside the function that runs the command (the test
``tests/lar_sim_node/cli/test_help_imports.py`` checks that ``--help`` imports none of them).
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
import traceback
from collections.abc import Iterator, Sequence
from typing import Any, NoReturn

from lar_msgs.errors import UserError
from lar_sim_node.cli.common import configure_logging, verbosity_level
from lar_sim_node.errors import LarError

__all__ = ["LarArgumentParser", "build_parser", "iter_commands", "main", "version"]

DISTRIBUTION = "lar-sim"
"""Name of the installed distribution whose metadata gives ``lar --version``."""


def version() -> str:
    """The installed version of ``lar-sim`` (:mod:`importlib.metadata`), else
    ``lar_sim_node.__version__`` (a source tree that was not installed)."""
    from importlib import metadata

    try:
        return metadata.version(DISTRIBUTION)
    except metadata.PackageNotFoundError:
        import lar_sim_node

        return str(lar_sim_node.__version__)


class _VersionAction(argparse.Action):
    """``--version``: print ``lar <version>`` and exit 0 (the metadata is read only then)."""

    def __init__(self, option_strings: Sequence[str], dest: str = argparse.SUPPRESS,
                 **kwargs: Any) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: object, option_string: str | None = None) -> None:
        print(f"{parser.prog} {version()}")
        parser.exit(0)


class LarArgumentParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are one line and exit status 2.

    A value refused by an argument type of :mod:`lar_sim_node.cli.args` is a
    ``configuration error`` naming the option (``--seed must be >= 0, got -1``); any
    other parse failure (unknown option, missing argument, bad choice) is a
    ``usage error`` pointing at ``--help`` instead of argparse's usage block.
    Subparsers inherit the class.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs["exit_on_error"] = False  # ArgumentError reaches parse_known_args below
        super().__init__(*args, **kwargs)

    def parse_known_args(  # type: ignore[override]
        self, args: Sequence[str] | None = None, namespace: argparse.Namespace | None = None,
    ) -> tuple[argparse.Namespace, list[str]]:
        """Parse as argparse does; report an :class:`argparse.ArgumentError` in one line."""
        try:
            return super().parse_known_args(args, namespace)
        except argparse.ArgumentError as err:
            if isinstance(err.__context__, argparse.ArgumentTypeError):  # an args.py type
                self.exit(2, f"{self.prog}: configuration error: {err.argument_name} "
                             f"{err.__context__}\n")
            self.error(str(err))

    def error(self, message: str) -> NoReturn:
        """Print ``"<prog>: usage error: <message> (see '<prog> --help')"``, exit 2."""
        self.exit(2, f"{self.prog}: usage error: {_cut(message)} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with every discovered subcommand."""
    parser = LarArgumentParser(
        prog="lar",
        description="Simulator of the LAR multi-tethered aerostat positioning system.",
    )
    parser.add_argument("--version", action=_VersionAction, help="print the version and exit")
    parser.add_argument("-q", "--quiet", action="count", default=0,
                        help="only warnings and errors on stderr, no progress bar (-qq: errors)")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="also debug log lines on stderr")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    package = importlib.import_module(__name__)
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda m: m.name):
        if info.name.startswith("cmd_"):
            module = importlib.import_module(f"{__name__}.{info.name}")
            module.register(sub)
    return parser


def iter_commands(parser: argparse.ArgumentParser, path: tuple[str, ...] = ()
                  ) -> Iterator[tuple[tuple[str, ...], argparse.ArgumentParser]]:
    """Every runnable subcommand of ``parser``: ``(("bag", "info"), its parser), ...``.

    Walks the subparsers recursively and yields the leaves (a parser without further
    subcommands), so tests and docs can cover each command without a list to keep.
    """
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield path, parser
        return
    for action in subs:
        for name, sub in action.choices.items():
            yield from iter_commands(sub, (*path, name))


#: Longest error message printed [characters]: each echoed value is cut to 80 already
#: (:func:`lar_msgs.errors.shown`); this bounds what is left, e.g. a 100 kB path
MAX_MESSAGE = 1000


def _cut(text: str) -> str:
    return text if len(text) <= MAX_MESSAGE else text[: MAX_MESSAGE - 3] + "..."


def _one_line(exc: BaseException) -> str:
    """The exception's message on one line (a multi-line message is joined with '; '),
    at most :data:`MAX_MESSAGE` characters."""
    return _cut("; ".join(line.strip() for line in str(exc).splitlines() if line.strip()))


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``lar`` command line; returns the process exit status."""
    try:
        return _main(argv)
    except KeyboardInterrupt:  # while the parser is built or before a command started
        print("lar: interrupted", file=sys.stderr)
        return 130


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help (0) or a parse error, already printed (2)
        return exc.code if isinstance(exc.code, int) else 2
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    configure_logging(verbosity_level(args.quiet, args.verbose))
    try:
        return int(args.func(args) or 0)
    except UserError as exc:
        print(f"lar {args.command}: configuration error: {_one_line(exc)}", file=sys.stderr)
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
        print(f"lar {args.command}: internal error: {type(exc).__name__}: {_cut(str(exc))} "
              "(set LAR_DEBUG=1 for the traceback)", file=sys.stderr)
        return 3


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
