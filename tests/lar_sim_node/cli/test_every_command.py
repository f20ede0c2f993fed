"""Every subcommand refuses bad input with exit status 2 and one line on stderr.

The subcommands are enumerated from the parser (:func:`lar_sim_node.cli.iter_commands`),
so a new command or option is covered without editing this file. Each gets, wherever it
has the option, a bad controller name, a bad seed, a bad duration, a bad scenario and a
bad ``--set``; every numeric option gets ``nan`` and ``-1``. Everything here fails while
the command line or the scenario is read, before a plant, a design or a process starts,
so the cases run in-process through :func:`lar_sim_node.cli.main` (the subprocess
variant, as a user runs it, is ``test_user_errors.py``).
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import pytest

from lar_sim_node.cli import args as cli_args
from lar_sim_node.cli import build_parser, cmd_run, iter_commands, main

REPO = Path(__file__).resolve().parents[3]
RECORD = str(REPO / "src" / "lar_sim_node" / "resources" / "data" / "flights"
             / "flight_2004_03_11_synthetic.csv")

COMMANDS = dict(iter_commands(build_parser()))

#: Valid values for the required arguments besides SCENARIO, per command (a command with
#: a scenario and other required arguments must be listed: see test_fillers_are_complete)
FILLERS: dict[tuple[str, ...], list[str]] = {
    ("design",): ["--controller", "lqg"],
    ("bode",): ["--winch", "1", "--out", "{tmp}/bode.png"],
    ("wind", "generate"): ["--duration", "5", "--out", "{tmp}/w.npz"],
    ("replay",): [RECORD, "--out", "{tmp}/replay"],
}

#: Scenario of the commands whose SCENARIO is an option (``lar replay --scenario``)
GOOD_SCENARIO = {("replay",): "flight_2004_03_11", ("study", "run"): "bounce"}


def _option(parser: argparse.ArgumentParser, name: str) -> argparse.Action | None:
    return next((a for a in parser._actions if name in a.option_strings), None)


def _has_scenario(parser: argparse.ArgumentParser) -> bool:
    return any(a.dest == "scenario" for a in parser._actions)


def _scenario_argv(path: tuple[str, ...], scenario: str, tmp: Path) -> list[str]:
    fill = [f.format(tmp=tmp) for f in FILLERS.get(path, [])]
    parser = COMMANDS[path]
    if _option(parser, "--scenario") is not None:
        return [*path, *fill, "--scenario", scenario]
    return [*path, scenario, *fill]


def _fails_in_one_line(argv: list[str], capsys: pytest.CaptureFixture[str],
                       cause: str = "") -> str:
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2, (argv, err)
    lines = err.splitlines()
    assert len(lines) == 1, (argv, err)
    assert "Traceback" not in err and "internal error" not in err, err
    assert re.match(rf"lar {argv[0]}( \S+)?: (usage|configuration) error: ", lines[0]), lines[0]
    assert re.search(cause, lines[0]), (cause, lines[0])
    assert out == "", out
    return lines[0]


def _cases(option: str) -> list[tuple[str, ...]]:
    return [p for p, parser in COMMANDS.items() if _option(parser, option) is not None]


def test_fillers_are_complete() -> None:
    """A command with a scenario and other required arguments has FILLERS (else the
    scenario cases below would fail for the missing argument, not for the scenario)."""
    for path, parser in COMMANDS.items():
        required = [a for a in parser._actions
                    if (a.required or (not a.option_strings and a.nargs not in ("?", "*")))
                    and a.dest not in ("scenario", "help")]
        if _has_scenario(parser) and required:
            assert path in FILLERS, f"lar {' '.join(path)}: add its required arguments to FILLERS"


@pytest.mark.parametrize("path", _cases("--controller"), ids=" ".join)
def test_bad_controller(path: tuple[str, ...], capsys: pytest.CaptureFixture[str]) -> None:
    _fails_in_one_line([*path, "--controller", "pidd"], capsys, r"'pidd'")


@pytest.mark.parametrize("path", _cases("--seed"), ids=" ".join)
def test_bad_seed(path: tuple[str, ...], capsys: pytest.CaptureFixture[str]) -> None:
    _fails_in_one_line([*path, "--seed", "-1"], capsys, r"--seed must be >= 0, got -1$")
    _fails_in_one_line([*path, "--seed", "1.5"], capsys, r"--seed must be a whole number")


@pytest.mark.parametrize("path", _cases("--duration"), ids=" ".join)
def test_bad_duration(path: tuple[str, ...], capsys: pytest.CaptureFixture[str]) -> None:
    for bad in ("nan", "-5", "0", "inf", "abc"):
        _fails_in_one_line([*path, "--duration", bad], capsys, r"--duration must be")


SCENARIO_COMMANDS = [p for p, parser in COMMANDS.items() if _has_scenario(parser)]


@pytest.mark.parametrize("path", SCENARIO_COMMANDS, ids=" ".join)
def test_bad_scenario(path: tuple[str, ...], tmp_path: Path,
                      capsys: pytest.CaptureFixture[str]) -> None:
    _fails_in_one_line(_scenario_argv(path, "nosuch", tmp_path), capsys,
                       r"nosuch: no such scenario file or name")
    assert list(tmp_path.iterdir()) == []  # nothing written


@pytest.mark.parametrize("path", _cases("--set"), ids=" ".join)
def test_bad_set(path: tuple[str, ...], tmp_path: Path,
                 capsys: pytest.CaptureFixture[str]) -> None:
    good = GOOD_SCENARIO.get(path, "calm")
    argv = _scenario_argv(path, good, tmp_path)
    _fails_in_one_line([*argv, "--set", "wind.sped_mps=3"], capsys,
                       r"wind.sped_mps: unknown key \(did you mean 'speed_mps'\?\)")
    _fails_in_one_line([*argv, "--set", "wind"], capsys, r"--set 'wind': expected KEY.PATH=VALUE")
    assert list(tmp_path.iterdir()) == []


#: typed options whose values are words, not numbers ("nan" is a fine graph id or host name)
WORDS = (cmd_run.graph_id_arg, cmd_run.host_label)

RANGED = [(p, a.option_strings[0]) for p, parser in COMMANDS.items() for a in parser._actions
          if a.option_strings and a.type not in (None, Path, cli_args.controller_name,
                                                 cli_args.replay_controller,
                                                 cli_args.run_controller,
                                                 cli_args.peer_hosts, *WORDS)]  # names


def test_no_numeric_option_is_unchecked() -> None:
    """Every numeric option is range-checked by a type of cli/args.py (no bare int/float)."""
    bare = [(" ".join(p), a.option_strings) for p, parser in COMMANDS.items()
            for a in parser._actions if a.type in (int, float)]
    assert bare == []
    assert len(RANGED) > 40


@pytest.mark.parametrize(("path", "option"), RANGED, ids=[f"{' '.join(p)} {o}" for p, o in RANGED])
def test_numeric_option_refuses_nan_and_minus_one(path: tuple[str, ...], option: str,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    for bad in ("nan", "-1"):
        _fails_in_one_line([*path, option, bad], capsys, rf"{re.escape(option)} must be ")


def _domain_cases() -> list[tuple[str, ...]]:
    return _cases("--domain-id")


@pytest.mark.parametrize("path", _domain_cases(), ids=" ".join)
def test_domain_id_outside_the_usable_ranges(path: tuple[str, ...],
                                             capsys: pytest.CaptureFixture[str]) -> None:
    _fails_in_one_line([*path, "--domain-id", "-1"], capsys, r"--domain-id must be >= 0, got -1$")
    for bad in ("102", "232", "233"):
        _fails_in_one_line([*path, "--domain-id", bad], capsys,
                           rf"--domain-id must be in 0..101 \(.*\), got {bad}$")


def test_check_domain_ranges() -> None:
    """0–101 pass on Linux (parsed by ``domain_id``; ``check_domain`` for ids from
    elsewhere, --network exempt). The ports: 7400 + 250·d (multicast) and 7410 + 250·d +
    2·participant."""
    from lar_sim_node.errors import LarConfigError

    for ok in ("0", "47", "101"):
        assert cli_args.domain_id(ok) == int(ok)
    for ok in (0, 47, 101, None):
        cli_args.check_domain(ok)
    for bad in (102, 150, 232):
        with pytest.raises(argparse.ArgumentTypeError, match=r"must be in 0..101"):
            cli_args.domain_id(str(bad))
        with pytest.raises(LarConfigError, match=rf"--domain-id {bad}: its DDS ports "
                                                 rf"\({7400 + 250 * bad}\.\.\) overlap"):
            cli_args.check_domain(bad)
        cli_args.check_domain(bad, network=True)
    # the range edge is where the port block enters the ephemeral range 32768-60999
    assert 7400 + 250 * 101 + 10 + 2 * 50 < 32768 <= 7400 + 250 * 102
    assert 7400 + 250 * 232 + 11 <= 65535 < 7400 + 250 * 233


def test_design_choices_match_the_design_kinds() -> None:
    from lar_sim_node.design.gain_design import DESIGN_KINDS

    assert cli_args.DESIGN_CHOICES == DESIGN_KINDS


#: Values that only the scenario can judge, and the cases users reported (a rate the
#: loop rejects, a skip longer than the run, an unwritable output, ...)
SPECIFIC = [
    (["simulate", "calm", "--duration", "1e-9"],
     r"--duration must be at least one control period \(0.1 s at 10 Hz\), got 1e-09$"),
    (["simulate", "calm", "--duration", "5", "--skip", "6"],
     r"--skip 6 s leaves nothing of the 5 s run"),
    (["simulate", "calm", "--skip", "-5"], r"--skip must be finite and >= 0, got -5.0$"),
    (["simulate", "calm", "--duration", "1", "--out", str(REPO / "README.md" / "h.npz")],
     r"--out .*README.md/h.npz: cannot create its folder"),
    (["simulate", "calm", "--duration", "1", "--out", "/proc/h.npz"],
     r"--out /proc/h.npz: folder /proc is not writable$"),
    (["simulate", "calm", "--set", "controller.rate_hz=7"],
     r"drive rate / control rate must be an integer multiple"),
    (["run", "calm", "--domain-id", "150"], r"--domain-id must be in 0..101 \(.*\), got 150$"),
    (["run", "calm", "--domain-id", "232"], r"--domain-id must be in 0..101 \(.*\), got 232$"),
    (["run", "calm", "--stall-timeout", "0.5"], r"--stall-timeout must be in 1..86400 s, got 0.5$"),
    (["run", "calm", "--stall-timeout", "nan"], r"--stall-timeout must be > 0 s, got nan$"),
    (["run", "calm", "--respawn", "-1"], r"--respawn must be >= 0, got -1$"),
    (["run", "calm", "--grace", "nan"], r"--grace must be finite and >= 0, got nan$"),
    (["run", "calm", "--duration", "1e-9"], r"--duration must be at least one control period"),
    (["run", "calm", "--run-dir", "/proc/run"], r"--run-dir /proc/run: folder /proc is not "),
    (["run", "calm", "--record", str(REPO)], r"--record .*: exists already"),
    (["design", "calm", "--controller", "lqg", "--rate", "7"],
     r"--rate 7 Hz: the loop cannot run it: drive rate / control rate must be an integer "
     r"multiple, got 500.0/7.0"),
    (["design", "calm", "--controller", "lqg", "--out", "/proc/g.npz"],
     r"--out /proc/g.npz: folder /proc is not writable$"),
    (["replay", RECORD, "--scenario", "flight_2004_03_11", "--controller", "pidd"],
     r"--controller names an unknown controller 'pidd'; available: as-flown, opposite, "),
    (["replay", RECORD, "--scenario", "flight_2004_03_11", "--out", "/proc/r"],
     r"--out /proc/r: folder /proc is not writable$"),
    (["record", str(REPO)], r"OUT .*: exists already"),
    (["param", "get", "controller", "kp", "--domain-id", "120"],
     r"--domain-id must be in 0..101 \(.*\), got 120$"),
    (["param", "set", "controller", "kp", "[0.3", "--domain-id", "47"],
     r"VALUE '\[0.3': not a YAML value"),
]


@pytest.mark.parametrize(("argv", "cause"), SPECIFIC, ids=[" ".join(a) for a, _ in SPECIFIC])
def test_specific_user_errors(argv: list[str], cause: str,
                              capsys: pytest.CaptureFixture[str]) -> None:
    _fails_in_one_line(argv, capsys, cause)


def test_the_loop_refuses_the_rate_the_cli_refuses() -> None:
    """``design --rate 7`` is refused because the loop itself cannot run 7 Hz."""
    from lar_sim_node.config.loader import load_scenario
    from lar_sim_node.errors import LarConfigError
    from lar_sim_node.sim.loop import loop_timing

    with pytest.raises(LarConfigError, match="drive rate / control rate"):
        loop_timing(load_scenario("calm", ["controller.rate_hz=7"]))
    cli_args.check_control_rate(load_scenario("calm"), 20.0)  # 500/20: runs
