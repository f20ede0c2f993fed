"""The configuration's defences: a bounded YAML loader, cut error values, checked series.

The corpus test (``test_fuzz_scenarios.py``) runs whole bad files through ``lar``; these
tests pin the pieces: what the loader refuses and accepts, how long a value may be in a
message, and what a leash-force series file must be.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from lar_msgs.errors import SHOWN_CHARS, shown
from lar_sim_node.cli import args as cli_args
from lar_sim_node.config.loader import load_scenario, parse_override
from lar_sim_node.config.parts import MAX_YAML_BYTES, MAX_YAML_DEPTH, read_yaml, yaml_load
from lar_sim_node.config.schema import SIMULATION
from lar_sim_node.errors import LarConfigError
from lar_sim_node.model.forcing import read_force_series

SERIES = (Path(__file__).resolve().parents[3] / "src" / "lar_sim_node" / "resources" / "data"
          / "chapter6_may27_synthetic.csv")


# ---------------------------------------------------------------- shown()
def test_shown_cuts_long_values_and_costs_nothing_for_huge_ones() -> None:
    assert shown("abc") == "'abc'" and shown(3.2) == "3.2" and shown([1, 2]) == "[1, 2]"
    long = shown("x" * 10**7)
    assert len(long) == SHOWN_CHARS and long.endswith("...") and long.startswith("'xxx")
    nested: object = ["lol"] * 9
    for _ in range(9):  # 9**10 strings if walked: reprlib stops 3 levels down
        nested = [nested] * 9
    t0 = time.perf_counter()
    text = shown(nested)
    assert time.perf_counter() - t0 < 0.1 and len(text) <= SHOWN_CHARS
    assert shown("a\nb\x1b[2J") == "'a\\nb\\x1b[2J'"  # one line, escapes visible
    assert shown(10**5000).startswith("<int")  # past Python's 4300-digit repr limit


# ---------------------------------------------------------------- the YAML loader
@pytest.mark.parametrize(("text", "problem"), [
    ("a: &x 1\nb: *x\n", "anchors and aliases"),
    ("a: &x [1]\n", "anchors and aliases"),
    ("base: {k: 1}\nb:\n  <<: *base\n", "anchors and aliases"),
    ("a: " + "[" * (MAX_YAML_DEPTH + 1) + "]" * (MAX_YAML_DEPTH + 1), "nested deeper than 16"),
    ("a: " + "9" * 31, "an integer of 31 digits"),
    ("a: 1\na: 2\n", "duplicate key 'a'"),
    ("a: !!python/object/apply:os.system [true]\n", "could not determine a constructor"),
])
def test_loader_refuses(text: str, problem: str) -> None:
    with pytest.raises(yaml.YAMLError, match=problem):
        yaml_load(text)


def test_loader_still_reads_what_configuration_uses() -> None:
    n = MAX_YAML_DEPTH - 2  # the mapping, n lists and the scalar: 16 nodes deep, the limit
    deep = "[" * n + "1" + "]" * n
    assert yaml_load(f"a: {deep}\n")["a"] is not None  # type: ignore[index]
    assert yaml_load("e: 38e9\nn: " + "9" * 30 + "\nl: [1, 2.5, x]\n") == {
        "e": 38e9, "n": int("9" * 30), "l": [1, 2.5, "x"]}
    assert yaml_load("s: 'a & b * c'\n") == {"s": "a & b * c"}  # & and * inside text


def test_alias_bomb_in_a_value_is_refused_at_once(tmp_path: Path) -> None:
    lines = ['a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    lines += [f"a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 10)]
    path = tmp_path / "bomb.yaml"
    path.write_text("\n".join(lines) + "\n")
    t0 = time.perf_counter()
    with pytest.raises(LarConfigError, match=r"bomb.yaml:1: invalid YAML: anchors and aliases"):
        read_yaml(path)
    assert time.perf_counter() - t0 < 0.5
    with pytest.raises(LarConfigError, match=r"not valid YAML \(anchors and aliases"):
        parse_override("wind.speed_mps=[&a0 [lol, lol, lol], [*a0, *a0, *a0]]")


def test_file_guards(tmp_path: Path) -> None:
    big = tmp_path / "big.yaml"
    big.write_bytes(b"# x\n" * (MAX_YAML_BYTES // 4 + 1))
    with pytest.raises(LarConfigError,
                       match=rf"big.yaml: \d+ bytes, more than .*\({MAX_YAML_BYTES}"):
        read_yaml(big)
    (tmp_path / "nul.yaml").write_bytes(b"a: 1\n\x00")
    with pytest.raises(LarConfigError, match=r"nul.yaml: a binary file, not YAML text$"):
        read_yaml(tmp_path / "nul.yaml")
    (tmp_path / "latin.yaml").write_bytes("a: stärke\n".encode("latin-1"))
    with pytest.raises(LarConfigError, match=r"latin.yaml: not UTF-8 text \(byte 5\)$"):
        read_yaml(tmp_path / "latin.yaml")
    with pytest.raises(LarConfigError, match=r": cannot read \(Is a directory\)$"):
        read_yaml(tmp_path)


def test_long_values_are_cut_in_scenario_errors() -> None:
    with pytest.raises(LarConfigError) as err:
        load_scenario("calm", ["wind.speed_mps=" + "y" * 100_000])
    message = str(err.value)
    assert "wind.speed_mps: expected a number, got 'yyy" in message
    assert message.endswith("...") and len(message) < 300


# ---------------------------------------------------------------- series files
def _series(tmp_path: Path, name: str, text: str | bytes) -> Path:
    p = tmp_path / name
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text)
    return p


def test_series_reads_the_documented_formats(tmp_path: Path) -> None:
    t, w = read_force_series(SERIES)
    assert w.shape == (len(t), 3) and len(t) == 36001 and t[1] == pytest.approx(0.1)
    short = _series(tmp_path, "short.csv", "t,wx,wy,wz\n0,0,0,2000\n0.5,1,2,3\n")
    t, w = read_force_series(short)
    np.testing.assert_array_equal(w, [[0, 0, 2000], [1, 2, 3]])
    commented = _series(tmp_path, "c.csv", "\ufeff# a\n\nt_s, wx_N, wy_N, wz_N\n# b\n0,1,2,3\n")
    np.testing.assert_array_equal(read_force_series(commented)[1], [[1, 2, 3]])
    npz = tmp_path / "s.npz"
    np.savez(npz, t=np.array([0.0, 1.0]), w=np.ones((2, 3)))
    np.testing.assert_array_equal(read_force_series(npz)[1], np.ones((2, 3)))
    t1, _ = read_force_series(npz)
    t1[0] = 99.0  # a caller's edit does not reach the next reader
    assert read_force_series(npz)[0][0] == 0.0


@pytest.mark.parametrize(("name", "text", "match"), [
    ("passwd", "root:x:0:0:root:/root:/bin/bash\n", r"passwd: expected a leash-force series, "
                                                     r"a \.csv file"),
    ("p.csv", "root:x:0:0:root:/root:/bin/bash\n", r"p.csv: line 1: not the header"),
    ("b.csv", b"t_s,wx_N,wy_N,wz_N\n\x00\x01\x02", r"b.csv: a binary file, not a CSV text file$"),
    ("l.csv", "t_s,wx_N,wy_N,wz_N\n0,0,0,\xe9\n".encode("latin-1"), r"l.csv: not UTF-8 text"),
    ("e.csv", "", r"e.csv: empty, expected the header"),
    ("h.csv", "t_s,wx_N,wy_N,wz_N\n", r"h.csv: no data rows after the header$"),
    ("c.csv", "t_s,wx_N\n0,1\n", r"c.csv: line 1: not the header t_s,wx_N"),
    ("r.csv", "t_s,wx_N,wy_N,wz_N\n0,0,0,1\n1,0,0,1,5\n", r"r.csv: line 3: expected 4 numbers"),
    ("n.csv", "t_s,wx_N,wy_N,wz_N\n0,0,0,1\n1,0,NaN,1\n", r"n.csv: line 3, column wy_N: not"),
    ("i.csv", "t_s,wx_N,wy_N,wz_N\n0,0,0,-inf\n", r"i.csv: line 2, column wz_N: not finite"),
    ("x.csv", "t_s,wx_N,wy_N,wz_N\n0,0,0,secret\n", r"x.csv: line 2, column wz_N: not a number$"),
    ("m.csv", "t_s,wx_N,wy_N,wz_N\n0,0,0,1\n0,0,0,1\n", r"m.csv: time must increase strictly "
                                                      r"\(sample 2: t = 0 s after 0 s\)"),
    ("z.npz", b"PK\x03\x04 not a zip", r"z.npz: not a readable .npz archive \(BadZipFile\)$"),
])
def test_series_errors_name_the_file_and_never_its_content(tmp_path: Path, name: str,
                                                           text: str | bytes, match: str) -> None:
    path = _series(tmp_path, name, text)
    with pytest.raises(LarConfigError, match=match) as err:
        read_force_series(path)
    message = str(err.value)
    assert "\n" not in message
    for secret in ("root:", "/bin/bash", "secret", "\\x"):
        assert secret not in message, message


def test_npz_series_without_its_arrays_or_with_pickles(tmp_path: Path) -> None:
    np.savez(tmp_path / "k.npz", t=np.zeros(2))
    with pytest.raises(LarConfigError, match=r"k.npz: an .npz series needs arrays t .* missing w$"):
        read_force_series(tmp_path / "k.npz")
    np.savez(tmp_path / "o.npz", t=np.zeros(2), w=np.array([{"evil": 1}] * 2, dtype=object))
    with pytest.raises(LarConfigError, match=r"o.npz: not a readable .npz archive"):
        read_force_series(tmp_path / "o.npz")
    np.savez(tmp_path / "s.npz", t=np.zeros(2), w=np.zeros((2, 2)))
    with pytest.raises(LarConfigError, match=r"expected t of shape \(n,\) and w of shape \(n, 3\)"):
        read_force_series(tmp_path / "s.npz")


def test_scenario_loading_checks_the_series(tmp_path: Path) -> None:
    bad = _series(tmp_path, "bad.csv", "t_s,wx_N,wy_N,wz_N\n0,0,0,nan\n")
    with pytest.raises(LarConfigError, match=r"calm.yaml: leash_force.series_file: .*bad.csv: "
                                             r"line 2, column wz_N: not finite"):
        load_scenario("calm", [f"leash_force.series_file={bad}"])
    with pytest.raises(LarConfigError, match=r"leash_force.series_file: not a regular file"):
        load_scenario("calm", [f"leash_force.series_file={tmp_path}"])
    good = _series(tmp_path, "good.csv", "t_s,wx_N,wy_N,wz_N\n0,0,0,2178.2\n")
    assert load_scenario("calm", [f"leash_force.series_file={good}"]).leash_force.series_file


# ---------------------------------------------------------------- CLI range types and the schema
def test_cli_bounds_match_the_scenario_schema() -> None:
    assert SIMULATION["duration_s"].le == cli_args.MAX_DURATION_S
    assert cli_args.MAX_SEED == SIMULATION["seed"].le == 2**63 - 1


@pytest.mark.parametrize(("make", "good", "bad"), [
    (lambda: cli_args.float_in(0.0, 1000.0, unit="Hz"), ["1e-300", "1000", "7"],
     {"0": "must be finite and > 0 Hz, got 0", "nan": "got nan", "inf": "got inf",
      "-1": "> 0 Hz, got -1", "1000.5": "must be <= 1000 Hz, got 1000.5",
      "ten": "must be a number, got 'ten'"}),
    (lambda: cli_args.seconds_in(5.0, zero=True), ["0", "5"],
     {"-0.1": "must be finite and >= 0 s", "5.01": "must be <= 5 s"}),
    (lambda: cli_args.int_in(1, 99), ["1", "99"],
     {"0": "must be >= 1, got 0", "100": "must be in 1..99, got 100", "2.0": "whole number",
      "9" * 5000: "must be a whole number, got '999"}),
])
def test_range_types(make: object, good: list[str], bad: dict[str, str]) -> None:
    import argparse

    check = make()  # type: ignore[operator]
    for text in good:
        check(text)
    for text, message in bad.items():
        with pytest.raises(argparse.ArgumentTypeError, match=message.replace("(", r"\(")) as err:
            check(text)
        assert len(str(err.value)) < 150


@pytest.mark.parametrize("argv", [
    ["simulate", "x" * 10_000],
    ["config", "/tmp/" + "x" * 10_000 + ".yaml"],
    ["simulate", "calm", "--config-dir", "x" * 10_000],
    ["simulate", "calm", "--set", "leash_force.series_file=" + "x" * 10_000],
    ["run", "calm", "--clock", "x" * 10_000],
    ["simulate", "calm", "--set", "wind.speed_mps=" + "x" * 10_000],
])
def test_huge_arguments_give_a_short_line(argv: list[str],
                                          capsys: pytest.CaptureFixture[str]) -> None:
    """A 10 kB name (longer than the file system takes) is a user error in one short line."""
    from lar_sim_node.cli import MAX_MESSAGE, main

    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "internal error" not in err, err[:300]
    assert len(err) < MAX_MESSAGE + 100


def test_a_rewritten_series_is_read_anew(tmp_path: Path) -> None:
    """Same name, same size, written twice at once (as ``lar replay`` does): new values."""
    path = _series(tmp_path, "w.csv", "t_s,wx_N,wy_N,wz_N\n0,0,0,1\n")
    assert read_force_series(path)[1][0, 2] == 1.0
    path.write_text("t_s,wx_N,wy_N,wz_N\n0,0,0,2\n")
    assert read_force_series(path)[1][0, 2] == 2.0
