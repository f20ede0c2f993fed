"""Argument types of the ``lar`` subcommands: values are checked while the command line is
parsed, so a bad one ends the command in one line with exit status 2 before anything runs.

Each function is an ``argparse`` ``type=``: it takes the option's text and returns the
value, or raises :class:`argparse.ArgumentTypeError` whose message continues the option's
name (``"must be >= 0, got -1"``); the parser of :mod:`lar_sim_node.cli` prints it as
``lar simulate: configuration error: --seed must be >= 0, got -1``.
"""

from __future__ import annotations

import argparse
import math

__all__ = [
    "REPLAY_CHOICES",
    "controller_name",
    "domain_id",
    "nonnegative_float",
    "nonnegative_int",
    "positive_float",
    "positive_seconds",
    "replay_controller",
    "run_seed",
]

#: ``--controller`` words of ``lar replay`` besides the controller names
REPLAY_CHOICES = ("as-flown", "opposite")


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None


def _int(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None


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


def nonnegative_int(text: str) -> int:
    """A whole number >= 0 (a count, a priority)."""
    value = _int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def run_seed(text: str) -> int:
    """A run seed: a whole number >= 0 (``numpy.random.SeedSequence`` entropy)."""
    return nonnegative_int(text)


def domain_id(text: str) -> int:
    """A ROS_DOMAIN_ID: a whole number in 0..232 (the DDS range for UDP ports)."""
    value = nonnegative_int(text)
    if value > 232:
        raise argparse.ArgumentTypeError(f"must be in 0..232, got {value}")
    return value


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
            f"names an unknown controller {text!r}; available: {', '.join(names)}")
    return text


def controller_name(text: str) -> str:
    """A registered controller name (:func:`lar_controller.registry.available_controllers`)."""
    from lar_controller.registry import available_controllers

    return _known(text, available_controllers())


def replay_controller(text: str) -> str:
    """``as-flown``, ``opposite`` or a registered controller name (``lar replay``)."""
    from lar_controller.registry import available_controllers

    return _known(text, (*REPLAY_CHOICES, *available_controllers()))
