"""The lockstep inbox: what a node waits for before its next window, and the clock modes.

In ``lockstep`` (PX4-style, see :mod:`lar_sim_node.sim.loop`) every node of the graph
steps window by window: the plant advances control period ``m`` once the drive samples
of that period have arrived, the drives send batch ``m`` once the plant reached ``t_m``
and the command of tick ``m`` is in, the controller runs tick ``m`` once the fixes,
load cells, leash force and drive sample stamped for it are in. An :class:`Inbox` is
that bookkeeping, written once and free of rclpy: inputs are filed by *channel* and an
integer *key* (a stamp in ns, a drive tick, a sequence number); a node gives the inbox
a function ``expect(m)`` that names the keys window ``m`` needs, and asks
:meth:`Inbox.ready` / :meth:`Inbox.take`.

Examples
--------
>>> box = Inbox(lambda m: {"cells": m, "drive": range(2 * m, 2 * m + 2)})
>>> box.put("cells", 0, "T0"); box.extend("drive", 0, ["u0", "u1"])
>>> box.ready()
True
>>> box.take()
{'cells': 'T0', 'drive': ['u0', 'u1']}
>>> box.window, box.ready()
(1, False)
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from enum import Enum
from typing import Any

__all__ = ["ClockMode", "Inbox", "IncompleteWindowError", "Wants", "key_time", "stamp_key"]

Wants = Mapping[str, int | range]
"""Keys a window needs: one key, or a run of consecutive keys, per channel."""


class ClockMode(Enum):
    """Time mode of a graph run: the ``clock`` parameter of every node.

    ``LOCKSTEP``: deterministic windows, as fast as the graph goes (reproduces the
    in-process loop); ``REALTIME``: wall-clock paced, newest inputs.
    """

    LOCKSTEP = "lockstep"
    REALTIME = "realtime"


class IncompleteWindowError(LookupError):
    """:meth:`Inbox.take` was called before every input of the window had arrived."""


def stamp_key(t: float) -> int:
    """Sim time ``t`` [s] → the integer-ns key stamped inputs are filed under.

    The same rounding as :func:`lar_msgs.convert.time_to_ns` (stamps travel as integer
    ns), without importing the message packages.
    """
    return round(t * 1e9)


def key_time(key: int) -> float:
    """Integer-ns key → sim time [s] (:func:`lar_msgs.convert.ns_to_time`)."""
    return key * 1e-9


def _keys(want: int | range) -> range:
    return want if isinstance(want, range) else range(want, want + 1)


class Inbox:
    """Stamped inputs filed by channel and key, and the window they complete.

    Parameters
    ----------
    expect : callable
        ``expect(m) -> {channel: key | range}``: the inputs window ``m`` needs.
    first : int
        Index of the first window (0).
    """

    def __init__(self, expect: Callable[[int], Wants], *, first: int = 0) -> None:
        self._expect = expect
        self.window = int(first)
        self._store: dict[str, dict[int, Any]] = {}

    # ------------------------------------------------------------ filing
    def put(self, channel: str, key: int, value: Any) -> None:
        """File ``value`` under ``channel`` and ``key`` (a later value replaces it)."""
        self._store.setdefault(channel, {})[int(key)] = value

    def extend(self, channel: str, first_key: int, values: Iterable[Any]) -> None:
        """File ``values`` under consecutive keys from ``first_key`` (a batch)."""
        box = self._store.setdefault(channel, {})
        for i, v in enumerate(values):
            box[int(first_key) + i] = v

    def append(self, channel: str, value: Any) -> int:
        """File ``value`` under the next key of an ordered channel and return the key.

        The key is one past the newest held key, but never below the current window:
        after a gap (the sender was lost and its stale values cleared) the next value
        belongs to the window now waiting.
        """
        newest = self.newest(channel)
        key = self.window if newest is None else max(newest + 1, self.window)
        self.put(channel, key, value)
        return key

    # ------------------------------------------------------------ the window
    def wants(self) -> dict[str, range]:
        """The keys, per channel, the current window needs."""
        return {ch: _keys(w) for ch, w in self._expect(self.window).items()}

    def missing(self) -> dict[str, list[int]]:
        """Keys of the current window not yet arrived, per channel (empty: ready)."""
        out: dict[str, list[int]] = {}
        for ch, keys in self.wants().items():
            box = self._store.get(ch, {})
            gone = [k for k in keys if k not in box]
            if gone:
                out[ch] = gone
        return out

    def ready(self) -> bool:
        """True when every input of the current window has arrived."""
        for ch, keys in self.wants().items():
            box = self._store.get(ch, {})
            if any(k not in box for k in keys):
                return False
        return True

    def take(self) -> dict[str, Any]:
        """Remove and return the current window's inputs, then move to the next window.

        A channel wanted with one key gives its value, one wanted with a range the list
        of values in key order. Keys older than those taken are discarded in each
        channel taken from (they belong to windows already past).

        Raises
        ------
        IncompleteWindowError
            If an input is missing (naming the window, channel and keys).
        """
        wants = self._expect(self.window)
        gone = self.missing()
        if gone:
            what = "; ".join(f"{ch} {keys}" for ch, keys in gone.items())
            raise IncompleteWindowError(f"window {self.window}: missing {what}")
        out: dict[str, Any] = {}
        for ch, want in wants.items():
            keys = _keys(want)
            box = self._store[ch]
            values = [box.pop(k) for k in keys]
            if keys:
                self.discard_before(ch, keys[0])
            out[ch] = values if isinstance(want, range) else values[0]
        self.window += 1
        return out

    def skip_to(self, window: int) -> None:
        """Make ``window`` the current one (a node that joins late or falls behind)."""
        self.window = int(window)

    # ------------------------------------------------------------ looking in
    def has(self, channel: str, key: int) -> bool:
        """True when ``channel`` holds ``key``."""
        return key in self._store.get(channel, {})

    def get(self, channel: str, key: int, default: Any = None) -> Any:
        """The value under ``key`` of ``channel`` (``default`` if absent), left in place."""
        return self._store.get(channel, {}).get(key, default)

    def pop(self, channel: str, key: int, default: Any = None) -> Any:
        """Remove and return the value under ``key`` (``default`` if absent)."""
        return self._store.get(channel, {}).pop(key, default)

    def keys(self, channel: str) -> list[int]:
        """Held keys of ``channel``, ascending."""
        return sorted(self._store.get(channel, {}))

    def newest(self, channel: str) -> int | None:
        """Largest held key of ``channel`` (None if empty)."""
        box = self._store.get(channel)
        return max(box) if box else None

    def latest(self, channel: str, default: Any = None) -> Any:
        """Value under the newest key of ``channel`` (``default`` if empty)."""
        k = self.newest(channel)
        return default if k is None else self._store[channel][k]

    def discard_before(self, channel: str, key: int) -> None:
        """Drop every key of ``channel`` below ``key``."""
        box = self._store.get(channel, {})
        for k in [k for k in box if k < key]:
            del box[k]

    def clear(self, channel: str) -> None:
        """Drop everything held in ``channel``."""
        self._store.pop(channel, None)

    def __len__(self) -> int:
        """Number of values held over all channels."""
        return sum(len(b) for b in self._store.values())
