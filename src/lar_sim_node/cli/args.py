"""Argument types of the ``lar`` subcommands: values are checked while the command line is
parsed, so a bad one ends the command in one line with exit status 2 before anything runs.

Each function is an ``argparse`` ``type=``: it takes the option's text and returns the
value, or raises :class:`argparse.ArgumentTypeError` whose message continues the option's
name (``"must be >= 0, got -1"``); the parser of :mod:`lar_sim_node.cli` prints it as
``lar simulate: configuration error: --seed must be >= 0, got -1``.

Values that can only be judged against the scenario (a duration shorter than one
control period, ``--skip`` past the end of the run, a control rate the multi-rate loop
cannot run) are checked by the ``check_*`` functions, which each command calls right
after loading the scenario and before anything is computed or started; they raise
:class:`~lar_sim_node.errors.LarConfigError` (exit status 2).

This module imports only the standard library (and the stdlib-only
:mod:`lar_msgs.errors`) at module level (the controller registry
and the loop inside the functions that need them): the parser of every subcommand is
built from it on each ``lar`` call, ``lar --help`` included.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

from lar_msgs.errors import shown

if TYPE_CHECKING:
    from lar_sim_node.model.scenario import Scenario

_T = TypeVar("_T")

__all__ = [
    "DESIGN_CHOICES",
    "LOCALHOST_DOMAINS",
    "MAX_COUNT",
    "MAX_DURATION_S",
    "MAX_SEED",
    "MAX_WAIT_S",
    "RECORD_IN_RUN_DIR",
    "REPLAY_CHOICES",
    "add_output_arguments",
    "add_scenario_arguments",
    "check_control_rate",
    "check_domain",
    "check_peers",
    "check_run_window",
    "controller_name",
    "domain_id",
    "float_in",
    "int_in",
    "nonnegative_float",
    "nonnegative_int",
    "peer_hosts",
    "positive_float",
    "positive_int",
    "positive_seconds",
    "replay_controller",
    "run_controller",
    "run_seed",
    "seconds_in",
]

#: ``--controller`` words of ``lar replay`` besides the controller names
REPLAY_CHOICES = ("as-flown", "opposite")

#: ``lar design --controller`` choices: the values of ``lar_controller.gains.DesignKind``
#: (spelled here so the parser needs no NumPy; a test keeps the two equal)
DESIGN_CHOICES = ("lqr", "lqg", "ff_lqg", "ff_pid")

#: Domain ids whose DDS ports (7400 + 250·id + offsets, RTPS port mapping) stay below
#: the operating system's ephemeral port range (Linux: 32768–60999, so 0–101; macOS and
#: Windows: from 49152, so 0–166; the "About Domain ID" page of the ROS 2 documentation).
#: An id above shares its ports with the ones the kernel hands out to any program, so a
#: graph on it may fail to start at random; ``--domain-id`` refuses it when parsed.
LOCALHOST_DOMAINS = ((0, 101),) if sys.platform.startswith("linux") else ((0, 166),)


#: Longest simulated time [s] a command accepts (``simulation.duration_s`` of a scenario
#: has the same bound; a test keeps the two equal): about 116 days
MAX_DURATION_S = 1e7

#: Longest wall-clock wait, timeout or hold [s] a command accepts: one day
MAX_WAIT_S = 86400.0

#: Largest count (points, runs, messages, seeds) a command accepts
MAX_COUNT = 1_000_000

#: Largest run seed: a signed 64-bit integer, what a ROS 2 integer parameter holds
MAX_SEED = 2**63 - 1


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {shown(text)}") from None


def _int(text: str) -> int:
    try:
        return int(text)
    except ValueError:  # also past Python's 4300 digits
        raise argparse.ArgumentTypeError(f"must be a whole number, got {shown(text)}") from None


def positive_float(text: str) -> float:
    """A finite number > 0 (a rate [Hz], a frequency [Hz])."""
    value = _float(text)
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f"must be finite and > 0, got {value}")
    return value


def positive_seconds(text: str) -> float:
    """A finite duration > 0 [s] (a simulated time, a sample interval)."""
    value = _float(text)
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f"must be > 0 s, got {value}")
    return value


def nonnegative_float(text: str) -> float:
    """A finite number >= 0 (a time to skip [s], a latency [s], a grace period [s])."""
    value = _float(text)
    if not (math.isfinite(value) and value >= 0.0):
        raise argparse.ArgumentTypeError(f"must be finite and >= 0, got {value}")
    return value


def positive_int(text: str) -> int:
    """A whole number >= 1 (a count of points, workers, messages)."""
    value = _int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def nonnegative_int(text: str) -> int:
    """A whole number >= 0 (a count, a priority)."""
    value = _int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def run_seed(text: str) -> int:
    """A run seed: a whole number in 0..:data:`MAX_SEED` (``numpy.random.SeedSequence``
    entropy, passed to the nodes as a 64-bit ROS 2 parameter)."""
    value = nonnegative_int(text)
    if value > MAX_SEED:
        raise argparse.ArgumentTypeError(f"must be <= 2**63-1, got {shown(value)}")
    return value


def _named(check: Callable[[str], _T], name: str, doc: str) -> Callable[[str], _T]:
    check.__name__ = check.__qualname__ = name
    check.__doc__ = doc
    return check


def float_in(low: float, high: float, *, low_open: bool = True,
             unit: str = "") -> Callable[[str], float]:
    """A type for a finite number in ``(low, high]`` (``[low, high]`` if not ``low_open``).

    Below ``low``, ``nan`` or ``inf``: ``"must be finite and > 0 Hz, got nan"`` (the words
    of :func:`positive_float`, :func:`positive_seconds` and :func:`nonnegative_float`);
    above ``high``: ``"must be <= 1000 Hz, got 2000"``. ``unit`` is named in the messages.
    """
    u = f" {unit}" if unit else ""

    def check(text: str) -> float:
        value = _float(text)
        if not (math.isfinite(value) and (value > low or (value == low and not low_open))):
            op = ">" if low_open else ">="
            finite = "" if (low_open and unit == "s") else "finite and "  # positive_seconds'
            raise argparse.ArgumentTypeError(f"must be {finite}{op} {low:g}{u}, got {value}")
        if value > high:
            raise argparse.ArgumentTypeError(f"must be <= {high:g}{u}, got {value:g}")
        return value

    return _named(check, f"float_in_{low:g}_{high:g}",
                  f"A finite number in {'(' if low_open else '['}{low:g}, {high:g}]{u}.")


def seconds_in(high: float, *, zero: bool = False) -> Callable[[str], float]:
    """A type for a finite time in (0, ``high``] s (``[0, high]`` with ``zero``)."""
    return float_in(0.0, high, low_open=not zero, unit="s")


def int_in(low: int, high: int) -> Callable[[str], int]:
    """A type for a whole number in ``low..high``."""

    def check(text: str) -> int:
        value = _int(text)
        if value < low:
            raise argparse.ArgumentTypeError(f"must be >= {low}, got {shown(value)}")
        if value > high:
            raise argparse.ArgumentTypeError(f"must be in {low}..{high}, got {shown(value)}")
        return value

    return _named(check, f"int_in_{low}_{high}", f"A whole number in {low}..{high}.")


def domain_id(text: str) -> int:
    """A ROS_DOMAIN_ID: a whole number in :data:`LOCALHOST_DOMAINS` (0..101 on Linux)."""
    value = nonnegative_int(text)
    lo, hi = LOCALHOST_DOMAINS[0]
    if not lo <= value <= hi:
        raise argparse.ArgumentTypeError(
            f"must be in {lo}..{hi} (the ROS domain ids whose DDS ports stay clear of the "
            f"system's ephemeral ports), got {value}")
    return value


def peer_hosts(text: str) -> tuple[str, ...]:
    """``--peers HOST[,HOST...]``: IPv4 addresses or hostnames, comma-separated (a
    semicolon, as in ``ROS_STATIC_PEERS``, also separates)."""
    from lar_sim_node.ros.env import parse_peers

    try:
        return parse_peers(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"must be IPv4 addresses or hostnames separated "
                                         f"by commas: {exc}") from None


def check_peers(peers: tuple[str, ...] | None, network: bool) -> None:
    """Refuse ``--peers`` without ``--network``.

    Raises
    ------
    LarConfigError
        ``"--peers needs --network ..."``.
    """
    if peers and not network:
        from lar_sim_node.errors import LarConfigError

        raise LarConfigError("--peers needs --network: static peers are for a graph on the "
                             "network (without --network every process stays on loopback); "
                             "add --network")


def check_domain(value: int | None, network: bool = False) -> None:
    """Refuse a ``--domain-id`` outside :data:`LOCALHOST_DOMAINS` unless ``--network``
    (for ids that did not come through :func:`domain_id`).

    Raises
    ------
    LarConfigError
        ``"--domain-id 150: its DDS ports overlap Linux' ephemeral ports ..."``.
    """
    if value is None or network or any(lo <= value <= hi for lo, hi in LOCALHOST_DOMAINS):
        return
    from lar_sim_node.errors import LarConfigError

    lo, hi = LOCALHOST_DOMAINS[0]
    raise LarConfigError(f"--domain-id {value}: its DDS ports ({7400 + 250 * value}..) overlap "
                         f"the ephemeral port range; use {lo}..{hi}")


def add_config_dir_argument(parser: argparse.ArgumentParser) -> None:
    """Add the repeatable ``--config-dir DIR`` option (``args.config_dirs``); the same
    option as :func:`lar_sim_node.config.loader.add_config_dir_argument`."""
    parser.add_argument("--config-dir", dest="config_dirs", metavar="DIR", action="append",
                        default=[], help="a directory of your own scenarios (its scenarios/ "
                        "folder, or the YAML files in it), searched before $LAR_CONFIG_PATH "
                        "and the shipped ones (repeatable)")


def add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the positional ``SCENARIO``, the repeatable ``--set KEY=VALUE`` and
    ``--config-dir DIR`` options.

    The same options as :func:`lar_sim_node.config.loader.add_scenario_arguments`, without
    importing the loader (NumPy, numba) to list the scenario names in the help.
    """
    parser.add_argument("scenario", metavar="SCENARIO",
                        help="scenario YAML file, or a scenario name "
                             "(see 'lar config --list')")
    parser.add_argument("--set", dest="overrides", metavar="KEY=VALUE", action="append",
                        default=[], help="override a scenario key, e.g. --set wind.speed_mps=3.2 "
                                         "or --set leash_force.steady_N=[0,0,2000] (repeatable)")
    add_config_dir_argument(parser)


def _control_rate(scenario: Scenario) -> float:
    return float(scenario.controller.get("rate_hz", 10.0))  # type: ignore[arg-type]


def check_control_rate(scenario: Scenario, rate_hz: float, option: str = "--rate") -> None:
    """Refuse a control rate the multi-rate loop cannot run (before a design for it).

    The loop (:func:`lar_sim_node.sim.loop.loop_timing`) needs the drive rate to be a
    whole multiple of the control rate (500 Hz: 10, 20, 25, 50, ... Hz).

    Raises
    ------
    LarConfigError
        ``"--rate 7 Hz: the loop cannot run it: drive rate / control rate must be ..."``.
    """
    import dataclasses

    from lar_sim_node.errors import LarConfigError
    from lar_sim_node.sim.loop import loop_timing

    try:
        loop_timing(dataclasses.replace(scenario, controller={**scenario.controller,
                                                              "rate_hz": float(rate_hz)}))
    except LarConfigError as exc:
        raise LarConfigError(f"{option} {rate_hz:g} Hz: the loop cannot run it: {exc}") from None


def check_run_window(scenario: Scenario, duration: float, skip: float = 0.0) -> None:
    """Refuse a run shorter than one control period or a ``--skip`` that leaves nothing.

    Parameters
    ----------
    scenario : Scenario
        The loaded scenario (its control rate and loop rates).
    duration : float
        Simulated time [s] (``--duration`` or the scenario's).
    skip : float
        Seconds left out of the statistics [s].

    Raises
    ------
    LarConfigError
        The loop's rates do not divide, ``duration`` < 1/rate, or ``skip`` >= ``duration``.
    """
    from lar_sim_node.errors import LarConfigError
    from lar_sim_node.sim.loop import loop_timing

    loop_timing(scenario, duration)
    rate = _control_rate(scenario)
    if duration < 1.0 / rate - 1e-12:
        raise LarConfigError(f"--duration must be at least one control period "
                             f"({1.0 / rate:g} s at {rate:g} Hz), got {duration:g}")
    if skip >= duration:
        raise LarConfigError(f"--skip {skip:g} s leaves nothing of the {duration:g} s run "
                             "for the statistics")
def tcp_port(text: str) -> int:
    """A TCP port to listen on: 0 (any free one) .. 65535."""
    value = nonnegative_int(text)
    if value > 65535:
        raise argparse.ArgumentTypeError(f"must be in 0..65535, got {value}")
    return value


def add_foxglove_arguments(p: argparse.ArgumentParser) -> None:
    """``--foxglove [--foxglove-host H] [--foxglove-port P]``: the live view (docs/foxglove.md)."""
    p.add_argument("--foxglove", action="store_true",
                   help="serve a live view to Foxglove (ws://127.0.0.1:8765; docs/foxglove.md)")
    p.add_argument("--foxglove-host", default="127.0.0.1", metavar="HOST",
                   help="address the live view listens on (127.0.0.1)")
    p.add_argument("--foxglove-port", type=tcp_port, default=8765, metavar="PORT",
                   help="port of the live view (8765; 0 = any free port)")


def _known(text: str, names: tuple[str, ...]) -> str:
    if text not in names:
        raise argparse.ArgumentTypeError(
            f"names an unknown controller {shown(text)}; available: {', '.join(names)}")
    return text


def controller_name(text: str) -> str:
    """A registered controller name (:func:`lar_controller.registry.available_controllers`)."""
    from lar_controller.registry import RESERVED_NAMES, available_controllers

    if text in RESERVED_NAMES:
        raise argparse.ArgumentTypeError(f"{shown(text)} (a controller node of your own) is for "
                                         "'lar run' only (docs/controller_contract.md)")
    return _known(text, available_controllers())


def run_controller(text: str) -> str:
    """``external`` (a controller node of your own, docs/controller_contract.md) or a
    registered controller name (``lar run``)."""
    from lar_controller.registry import RESERVED_NAMES, available_controllers

    return _known(text, (*RESERVED_NAMES, *available_controllers()))


def replay_controller(text: str) -> str:
    """``as-flown``, ``opposite`` or a registered controller name (``lar replay``)."""
    if text in REPLAY_CHOICES:  # argparse converts the default too: no registry for it
        return text
    from lar_controller.registry import available_controllers

    return _known(text, (*REPLAY_CHOICES, *available_controllers()))


#: ``--record`` given without a folder: the bag goes to ``RUN_DIR/bag``
#: (:data:`lar_sim_node.io.run_folder.DEFAULT_BAG_NAME`, a fresh run folder by default)
RECORD_IN_RUN_DIR = Path("\0run-dir-bag")


def add_output_arguments(p: argparse.ArgumentParser, *, what: str) -> None:
    """``--record [OUT]`` and ``--overwrite`` of ``lar run`` / ``lar simulate``.

    ``--record`` alone records into ``RUN_DIR/bag``; ``what`` is the help text's words
    for what is recorded. ``--overwrite`` lets an existing bag (or ``--out`` file) be
    replaced; without it an existing output is refused before anything starts (exit 2).
    """
    p.add_argument("--record", type=Path, nargs="?", const=RECORD_IN_RUN_DIR, default=None,
                   metavar="OUT",
                   help=f"also {what} into the bag folder OUT (alone: RUN_DIR/bag; an "
                        "existing OUT is refused unless --overwrite)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace an existing --record bag folder (only a bag folder) or "
                        "--out file instead of refusing it")
