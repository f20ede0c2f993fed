"""A corpus of bad scenario files: each one ends ``lar`` with exit status 2 and one line.

Every file of ``fuzz_scenarios/`` is a scenario a user (or a hostile file) might hand to
``lar``: typos, wrong types, negative or zero lengths, NaN and infinity, numbers past
the double or the 64-bit range, a target outside the workspace, a slack tether, YAML
anchors and an alias bomb, deep nesting, binary and non-UTF-8 bytes, Python tags,
terminal escapes, 20 kB values, and ``leash_force.series_file`` pointing at a system
file, a binary file, NaN, missing columns or a folder. A text file says why it is bad
in its first comment line and what the error must say in ``# expect: REGEX``; it runs
as ``lar static FILE`` (the loader and the static solver) unless ``# argv:`` gives
another command line. The command runs in-process (:func:`lar_sim_node.cli.main`), as
``test_every_command.py`` does.

Each case must: exit 2; print exactly one line on stderr, and nothing on stdout; no
traceback, no "internal error"; name the scenario file; match its ``expect``; stay
under :data:`MAX_LINE` characters (long values are cut); end within :data:`MAX_SECONDS`.
"""

from __future__ import annotations

import re
import shlex
import time
from pathlib import Path

import pytest

from lar_sim_node.cli import main

CORPUS = Path(__file__).parent / "fuzz_scenarios"

#: Files that cannot hold a comment (not UTF-8 text), and the cause their error names
NOT_TEXT = {
    "binary.yaml": r"binary.yaml: a binary file, not YAML text$",
    "latin1.yaml": r"latin1.yaml: not UTF-8 text \(byte \d+\)$",
    "utf16.yaml": r"utf16.yaml: a binary file, not YAML text$",
}

#: Longest error line a case may print [characters]
MAX_LINE = 600

#: Longest a case may take [s]: a guard against a hang (the static solves of the two
#: geometry cases and the first imports take seconds on a loaded machine)
MAX_SECONDS = 30.0

FILES = sorted(CORPUS.glob("*.yaml"))


def _header(path: Path) -> tuple[str, list[str]]:
    """(expect regex, argv) of a corpus file."""
    name = path.name
    if name in NOT_TEXT:
        return NOT_TEXT[name], ["static", str(path)]
    text = path.read_text(encoding="utf-8")
    expect = re.search(r"^# expect: (.+)$", text, re.M)
    assert expect, f"{name}: no '# expect: REGEX' line"
    argv = re.search(r"^# argv: (.+)$", text, re.M)
    words = shlex.split(argv.group(1)) if argv else ["static", "{file}"]
    return expect.group(1), [w.replace("{file}", str(path)) for w in words]


def test_the_corpus_is_large_and_every_file_is_described() -> None:
    assert len(FILES) >= 40
    for path in FILES:
        _header(path)
    assert set(NOT_TEXT) <= {p.name for p in FILES}


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_bad_scenario_is_one_line_exit_2(path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    expect, argv = _header(path)
    t0 = time.perf_counter()
    code = main(argv)
    elapsed = time.perf_counter() - t0
    out, err = capsys.readouterr()
    assert code == 2, (path.name, code, err)
    lines = err.splitlines()
    assert len(lines) == 1, (path.name, err[:2000])
    line = lines[0]
    assert "Traceback" not in err and "internal error" not in line, line
    assert re.match(rf"lar {argv[0]}: configuration error: ", line), line
    assert path.name in line, line  # the file at fault is named
    assert re.search(expect, line), (expect, line)
    assert len(line) <= MAX_LINE, (len(line), line[:300])
    assert out == ""
    assert elapsed < MAX_SECONDS, (path.name, elapsed)


def test_alias_bomb_fails_fast_and_small(capsys: pytest.CaptureFixture[str]) -> None:
    """9 levels of 9 aliases (9⁹ ≈ 3.9e8 strings if expanded): refused in well under 1 s."""
    path = CORPUS / "alias_bomb.yaml"
    assert path.stat().st_size >= 2000
    t0 = time.perf_counter()
    assert main(["config", str(path)]) == 2
    assert time.perf_counter() - t0 < 1.0
    err = capsys.readouterr().err
    assert len(err) < 300 and "anchors and aliases" in err, err


def test_series_content_is_never_echoed(capsys: pytest.CaptureFixture[str]) -> None:
    """A text file that is not a series: the error names it, shows none of its text."""
    for name in ("series_secret_text", "series_passwd", "series_binary"):
        main(["config", str(CORPUS / f"{name}.yaml")])
        err = capsys.readouterr().err
        for secret in ("hunter2", "password", "root:", "\\x00", "\\xff"):
            assert secret not in err, (name, err)
