"""A corpus of bad ``lar`` command lines: each exits 2 with one line, before anything runs.

``fuzz_argv.txt`` lists the cases, one a line: the shell words of the command line and,
after ``" ## "``, a regex the error line must match. They cover every subcommand's
numeric and choice options with the classes of bad value a user types (nan, inf,
negative, zero, huge, a word for a number, a float for an integer, 5000 digits), the
cross-checks against the scenario (a duration shorter than a control tick, ``--skip``
past the run, a control rate the loop cannot run) and bad ``--set`` values (aliases,
deep nesting, NaN, a system file as a series). All of them fail while the command line
or the scenario is read, so they run in-process through :func:`lar_sim_node.cli.main`
(the subprocess variant, as a user runs it, is ``test_user_errors.py``).

Each case must: exit 2; print exactly one line on stderr and nothing on stdout; no
traceback or "internal error"; match its regex; leave ``{tmp}`` empty (nothing written);
end within :data:`MAX_SECONDS`.
"""

from __future__ import annotations

import re
import shlex
import time
from pathlib import Path

import pytest

from lar_sim_node.cli import main

HERE = Path(__file__).parent
REPO = HERE.parents[2]
CORPUS = HERE / "fuzz_argv.txt"
DATA = REPO / "src" / "lar_sim_node" / "resources" / "data"
PLACES = {"{record}": str(DATA / "flights" / "flight_2004_03_11_synthetic.csv"),
          "{series}": str(DATA / "chapter6_may27_synthetic.csv"), "{repo}": str(REPO)}

#: Longest a case may take [s]: a guard against a hang (the first case of a command imports
#: NumPy, SciPy or the loop, seconds on a loaded machine; most take milliseconds)
MAX_SECONDS = 30.0


def _cases() -> list[tuple[str, str]]:
    out = []
    for raw in CORPUS.read_text(encoding="utf-8").splitlines():
        if not raw.strip() or raw.startswith("#"):
            continue
        argv, sep, expect = raw.partition(" ## ")
        assert sep and expect, f"fuzz_argv.txt: no ' ## REGEX' in {raw!r}"
        out.append((argv, expect))
    return out


CASES = _cases()


def test_the_corpus_is_large_and_covers_every_command() -> None:
    from lar_sim_node.cli import build_parser, iter_commands

    assert len(CASES) >= 60
    firsts = {shlex.split(a)[0] for a, _ in CASES if a and not a.startswith("-")}
    tops = {path[0] for path, _ in iter_commands(build_parser())}
    missing = tops - firsts - {"controllers", "export"}  # no numeric or choice options
    assert not missing, f"no bad command line for: {sorted(missing)}"


@pytest.mark.parametrize(("argv", "expect"), CASES, ids=[a[:70] for a, _ in CASES])
def test_bad_command_line_is_one_line_exit_2(argv: str, expect: str, tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    words = shlex.split(argv)
    for key, value in {**PLACES, "{tmp}": str(tmp_path)}.items():
        words = [w.replace(key, value) for w in words]
    t0 = time.perf_counter()
    code = main(words)
    elapsed = time.perf_counter() - t0
    out, err = capsys.readouterr()
    assert code == 2, (argv, code, err)
    lines = err.splitlines()
    assert len(lines) == 1, (argv, err[:2000])
    assert "Traceback" not in err and "internal error" not in err, err
    assert re.match(r"lar( \S+)*: (usage|configuration) error: ", lines[0]), lines[0]
    assert re.search(expect, lines[0]), (expect, lines[0])
    assert out == "", out
    assert list(tmp_path.iterdir()) == [], "a refused command wrote something"
    assert elapsed < MAX_SECONDS, (argv, elapsed)


#: Options bounded above by a later check, not by their type: ``simulate --skip`` (by the
#: run's duration, before anything runs), ``run --rt-priority`` (1-99 by the launch plan,
#: before any node), ``run --grace`` (a wall-clock grace period)
LATER = {("simulate", "--skip"), ("run", "--rt-priority"), ("run", "--grace")}


#: option types whose values are words ("inf" is a fine graph id, host name or peer)
WORD_TYPES = ("graph_id_arg", "host_label", "peer_hosts")


def _numeric_options() -> list[tuple[tuple[str, ...], str]]:
    from lar_sim_node.cli import build_parser, iter_commands

    out = []
    for path, parser in iter_commands(build_parser()):
        for action in parser._actions:
            name = getattr(action.type, "__name__", "")
            if (action.option_strings and action.type not in (None, Path)
                    and "controller" not in name and name not in WORD_TYPES
                    and (path[0], action.option_strings[0])
                    not in LATER):
                out.append((path, action.option_strings[0]))
    return out


NUMERIC = _numeric_options()


@pytest.mark.parametrize(("path", "option"), NUMERIC,
                         ids=[f"{' '.join(p)} {o}" for p, o in NUMERIC])
def test_every_numeric_option_refuses_inf_and_huge(path: tuple[str, ...], option: str,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    """Beyond nan and -1 (``test_every_command.py``): infinity, 1e30 and a 31-digit whole
    number are refused by the option's own type, naming it."""
    assert len(NUMERIC) > 50
    for bad in ("inf", "1e30", str(10**30)):
        assert main([*path, option, bad]) == 2, (path, option, bad)
        err = capsys.readouterr().err
        assert len(err.splitlines()) == 1, err
        assert re.search(rf"configuration error: {re.escape(option)} must be ", err), err
