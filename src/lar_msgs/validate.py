"""Validation at the door: every message a node takes from the wire is checked before
anything converts or files it; a malformed one is dropped, counted and reported.

Why: one NaN, a command of the wrong length or a stamp a billion seconds ahead used to
raise deep inside a callback (the drive bank's shape check, numpy's reshape) or silently
derail a lockstep inbox (a load cell stamped in the future makes the controller skip
ahead). A node of the graph must survive any message another process on the domain
sends. The rules per topic (:func:`check`):

- **finite**: every float a consumer uses is finite (the truth batch's attitudes are
  not checked: the GPS reads positions only). The wire contract's "NaN without
  aerostat" values (the aerostat fix, the aerostat truth, the leash force) may be NaN as
  a whole vector — a partly NaN vector or an infinity is malformed.
- **lengths**: commands, load cells and drive batches carry one value per winch/tether;
  the count ``n`` comes from the node's own parameters (:attr:`Expect.n_winches`; None
  accepts any ``n`` ≥ 1 that is consistent within the message). Names follow the table
  (``winch_1..winch_n`` repeated per sample, ``tether_1..tether_n, leash``).
- **ranges**: magnitudes beyond :data:`LIMITS` (far outside anything the rig produces)
  are malformed; values inside them pass — clipping a command to the drive's speed limit
  is the drive's job, refusing a foreign publisher is command authority's.
- **stamps**: ``sec`` ≥ 0, ``0 ≤ nanosec < 1e9``, and at most :attr:`Expect.ahead_s` of
  sim time ahead of the node's time (the newest accepted ``/clock`` or the node's ROS
  clock, whichever is later). ``/clock`` itself never goes back and jumps at most
  ``ahead_s`` past the last accepted value (its first value is free: a node started
  late joins a running graph). Both horizons are extended by the sim time the graph can
  have run on while the node's ``/clock`` was stale, :attr:`Expect.pace` × the wall
  time since the newest ``/clock`` came in, and after a pause in the node's input (no
  message for a while: the process was stopped or starved) by pace × the pause:
  a controller stopped for 3 s finds the graph up to 3 s of sim time further on (the
  drives run on without it at real time), and its ``/clock`` may come after the other
  topics' newer samples (each writer repairs the samples the node lost on its own), so
  a valid stamp can lead the stale clock by more than ``ahead_s`` — it is not
  malformed. A stamp beyond what the pause explains still is. A jump of ``/clock``
  beyond even that is accepted when it is confirmed: :data:`CLOCK_RESYNC`
  values in a row, each beyond that horizon and each at
  most ``ahead_s`` past the previous one, are the graph's clock that moved on while this
  node missed it (the node, or its publisher, was starved for seconds and the reader's
  queue kept only the newest): the last of them is accepted and the node follows the
  clock again. A lone value far ahead (or one interleaved with the real clock) stays
  dropped. Without this a single stall longer than ``ahead_s`` froze the node's time for
  the rest of the run, and with it every stamped input it accepts.
- **text**: strings (handshake, diagnostics) are at most :data:`MAX_TEXT` characters;
  diagnostic levels are 0–3.

What is an error of the *input* and what is a *bug*: the validators raise
:class:`MalformedMessageError` (a ``ValueError``) for input and nothing else; any other
exception out of a validator or a callback is a programming error and propagates (the
node reports it and dies with its traceback in its log, and the launcher names the dead
node), so a bug is never counted away as "malformed input". The converters of
:mod:`lar_msgs.convert` cannot fail on a message that passed its check.

Plain Python (no rclpy): the checks read the message objects' fields only, so they are
tested with the message classes alone; :class:`Door` wraps a callback for any
subscription API.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lar_msgs import topics as tp

__all__ = [
    "CLOCK_RESYNC",
    "LIMITS",
    "MAX_TEXT",
    "STALL_PACE",
    "STAMP_AHEAD_S",
    "Door",
    "DropCounter",
    "Expect",
    "MalformedMessageError",
    "check",
    "checked_topics",
]

#: Longest accepted string field (role names, run ids, diagnostic texts) [characters].
MAX_TEXT = 4096
#: Default of :attr:`Expect.ahead_s`: how far a stamp may lead the node's time [s].
STAMP_AHEAD_S = 2.0
#: Default of :attr:`Expect.pace`: sim seconds per wall second the graph can run on
#: while a node takes no input (the drives' real-time pace without a controller).
STALL_PACE = 1.0
#: ``/clock`` values in a row that confirm a jump of more than ``ahead_s`` (see above).
CLOCK_RESYNC = 3
#: Magnitudes taken as corrupt: far beyond the rig (0.23 m/s drives, ~1 km tethers,
#: kN tensions, 500 Hz batches of one control period).
LIMITS: dict[str, float] = {
    "command_mps": 1.0e3,     # payout-velocity command |u̇_c|
    "payout_m": 1.0e5,        # payout |u|
    "payout_rate_mps": 1.0e3,  # payout speed |u̇|
    "position_m": 1.0e6,      # positions in lar_world (GPS, truth)
    "force_N": 1.0e8,         # tensions, leash force
    "batch_samples": 1.0e5,   # samples in one drive or truth batch
    "diag_values": 1.0e3,     # key/value pairs of one diagnostic status
    "diag_statuses": 1.0e3,   # statuses of one DiagnosticArray
}


class MalformedMessageError(ValueError):
    """A message failed its check at the door (the reason names the field)."""


@dataclass
class Expect:
    """What a node knows about its inputs.

    Attributes
    ----------
    n_winches : int | None  Winches = support tethers of the rig (None: any).
    ahead_s : float  How far a stamp may lead the node's time [s of sim time].
    pace : float  Sim time the graph can run on per wall second while this node takes
        no input [s/s]; a pause of the node's input extends the horizon by ``pace`` ×
        its wall time (1: the drives' real-time pace while the controller is lost, and
        realtime runs).
    """

    n_winches: int | None = None
    ahead_s: float = STAMP_AHEAD_S
    pace: float = STALL_PACE


# ------------------------------------------------------------------ field checks
def _bad(what: str) -> MalformedMessageError:
    return MalformedMessageError(what)


def _floats(values: Any, what: str) -> np.ndarray:
    """The values as a float64 array (one dimension)."""
    try:
        out = np.asarray(values, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise _bad(f"{what}: not numbers") from None
    if out.ndim != 1:
        raise _bad(f"{what}: not a flat array of numbers")
    return out


def _finite(values: np.ndarray, what: str, limit: float) -> None:
    """Every value finite and at most ``limit`` in magnitude."""
    if values.size <= 16:  # a plain loop beats numpy's call overhead on a few values
        for v in values.ravel().tolist():
            if not math.isfinite(v):
                raise _bad(f"{what}: {v!r} is not finite")
            if abs(v) > limit:
                raise _bad(f"{what}: |{v:g}| exceeds {limit:g}")
        return
    ok = np.isfinite(values)
    if not ok.all():
        raise _bad(f"{what}: {float(values[~ok].flat[0])!r} is not finite")
    if values.size and (big := float(np.max(np.abs(values)))) > limit:
        raise _bad(f"{what}: |{big:g}| exceeds {limit:g}")


def _finite_or_absent(values: np.ndarray, what: str, limit: float) -> None:
    """Finite, or NaN as a whole (the contract's "not modelled"); rows of a 2-D array
    each on their own."""
    rows = np.atleast_2d(values)
    absent = np.isnan(rows).all(axis=1)
    _finite(rows[~absent], what, limit)


def _xyz(v: Any) -> tuple[float, float, float]:
    return v.x, v.y, v.z


def _text(s: Any, what: str) -> None:
    if not isinstance(s, str):
        raise _bad(f"{what}: not text")
    if len(s) > MAX_TEXT:
        raise _bad(f"{what}: {len(s)} characters (at most {MAX_TEXT})")


def _length(values: np.ndarray, n: int | None, what: str) -> None:
    if n is not None and len(values) != n:
        raise _bad(f"{what}: {len(values)} values, expected {n}")
    if not values.size:
        raise _bad(f"{what}: empty")


class _Ctx:
    """What a check needs of its node: the expectations and a time reference."""

    def __init__(self, expect: Expect, now: Callable[[], float],
                 wall: Callable[[], float] = time.monotonic) -> None:
        self.expect, self.now, self.wall = expect, now, wall
        self.clock: float | None = None  # newest accepted /clock [s]
        self.clock_wall = 0.0  # wall time it was accepted [s]
        self.last_wall: float | None = None  # wall time of the last message in [s]
        # after a pause of the input: the latest the graph can have been at its end [s],
        # and that wall time [s]
        self.paused_at, self.paused_wall = -math.inf, 0.0
        self.jump: list[float] = []  # dropped /clock values in a row that jumped ahead

    def reference(self) -> float:
        ros = self.now()
        return ros if self.clock is None else max(self.clock, ros)

    def _run_on(self, t: float, since: float, wall: float) -> float:
        """``t`` [s] plus the sim time the graph can run on from wall time ``since``."""
        return t + self.expect.pace * max(wall - since, 0.0)

    def arrived(self) -> None:
        """A message came in: after a pause the graph can be further on than the node's
        (stale) time says."""
        w = self.wall()
        if self.last_wall is not None and self.clock is not None:
            at = self._run_on(self.reference(), self.last_wall, w)
            if at > self._run_on(self.paused_at, self.paused_wall, w):
                self.paused_at, self.paused_wall = at, w
        self.last_wall = w

    def limit(self, ref: float) -> float:
        """The latest stamp accepted with the node's time ``ref`` [s]: ``ahead_s`` past
        the latest the graph can be (``ref``; the newest ``/clock`` run on at ``pace``
        since it came in; the end of a pause run on since then)."""
        if self.clock is None:
            return ref + self.expect.ahead_s
        w = self.wall()
        return max(ref, self._run_on(self.clock, self.clock_wall, w),
                   self._run_on(self.paused_at, self.paused_wall, w)) + self.expect.ahead_s


def _stamp_s(stamp: Any, what: str = "stamp") -> float:
    """A well-formed ``builtin_interfaces/Time`` [s]: ``sec`` ≥ 0, ``nanosec`` < 1e9."""
    sec, nsec = stamp.sec, stamp.nanosec
    if not (isinstance(sec, int) and isinstance(nsec, int)):
        raise _bad(f"{what}: not integers")
    if sec < 0:
        raise _bad(f"{what}: negative ({sec} s)")
    if not 0 <= nsec < 1_000_000_000:
        raise _bad(f"{what}: nanosec {nsec} outside [0, 1e9)")
    return sec + nsec * 1e-9


def _stamp(stamp: Any, ctx: _Ctx) -> float:
    """A data stamp [s]: well-formed and at most ``ahead_s`` past the node's time."""
    t = _stamp_s(stamp)
    ref = ctx.reference()
    if t > (limit := ctx.limit(ref)):
        raise _bad(f"stamp {t:.3f} s is more than {limit - ref:.3g} s ahead of the "
                   f"node's time {ref:.3f} s")
    return t


# ------------------------------------------------------------------ per topic
def _commands(msg: Any, ctx: _Ctx) -> None:
    c = _floats(msg.data, "commands")
    _length(c, ctx.expect.n_winches, "commands")
    _finite(c, "commands", LIMITS["command_mps"])


def _winch_state(msg: Any, ctx: _Ctx) -> None:
    names = list(msg.name)
    pos, vel = _floats(msg.position, "position"), _floats(msg.velocity, "velocity")
    if not names:
        raise _bad("winch state: empty")
    n = ctx.expect.n_winches or len(set(names))
    want = [f"winch_{i + 1}" for i in range(n)]
    k, rest = divmod(len(names), n)
    if rest or names != want * k:
        raise _bad(f"winch state: names are not winch_1..winch_{n} repeated "
                   f"({len(names)} names)")
    if k > LIMITS["batch_samples"]:
        raise _bad(f"winch state: {k} samples in one batch")
    if len(pos) != len(names) or len(vel) != len(names):
        raise _bad(f"winch state: {len(names)} names, {len(pos)} positions, "
                   f"{len(vel)} velocities")
    _finite(pos, "winch state position", LIMITS["payout_m"])
    _finite(vel, "winch state velocity", LIMITS["payout_rate_mps"])
    _stamp(msg.header.stamp, ctx)


def _load_cells(msg: Any, ctx: _Ctx) -> None:
    names = list(msg.name)
    effort = _floats(msg.effort, "load cells")
    n = len(names) - 1 if ctx.expect.n_winches is None else ctx.expect.n_winches
    want = [f"tether_{i + 1}" for i in range(n)] + ["leash"]
    if n < 1 or names != want:
        raise _bad(f"load cells: names are not tether_1..tether_{max(n, 1)}, leash "
                   f"({len(names)} names)")
    _length(effort, len(names), "load cells effort")
    _finite(effort, "load cells", LIMITS["force_N"])
    _stamp(msg.header.stamp, ctx)


def _point(absent_ok: bool) -> Callable[[Any, _Ctx], None]:
    def check_point(msg: Any, ctx: _Ctx) -> None:
        p = _floats(_xyz(msg.point), "point")
        (_finite_or_absent if absent_ok else _finite)(p, "point", LIMITS["position_m"])
        _stamp(msg.header.stamp, ctx)
    return check_point


def _leash_force(msg: Any, ctx: _Ctx) -> None:
    _finite_or_absent(_floats(_xyz(msg.vector), "leash force"), "leash force",
                      LIMITS["force_N"])
    _stamp(msg.header.stamp, ctx)


def _truth_batch(msg: Any, ctx: _Ctx) -> None:
    poses = list(msg.poses)
    if not poses or len(poses) % 2:
        raise _bad(f"truth batch: {len(poses)} poses are not platform/aerostat pairs")
    if len(poses) > 2 * LIMITS["batch_samples"]:
        raise _bad(f"truth batch: {len(poses)} poses")
    # positions only: the GPS, the one node that decodes the batch, reads no attitude
    a = np.array([(q.position.x, q.position.y, q.position.z) for q in poses], dtype=float)
    _finite(a[0::2].ravel(), "truth platform position", LIMITS["position_m"])
    _finite_or_absent(a[1::2], "truth aerostat position", LIMITS["position_m"])
    _stamp(msg.header.stamp, ctx)


def _clock(msg: Any, ctx: _Ctx) -> None:
    t = _stamp_s(msg.clock, "clock")
    last = ctx.clock
    if last is not None:
        if t < last:
            raise _bad(f"clock went back from {last:.3f} s to {t:.3f} s")
        if t > (limit := ctx.limit(last)):
            ahead = ctx.expect.ahead_s
            run = ctx.jump
            ctx.jump = [*run, t] if run and run[-1] < t <= run[-1] + ahead else [t]
            if len(ctx.jump) < CLOCK_RESYNC:
                raise _bad(f"clock jumped from {last:.3f} s to {t:.3f} s "
                           f"(more than {limit - last:.3g} s)")
    ctx.clock, ctx.clock_wall, ctx.jump = t, ctx.wall(), []


def _string(msg: Any, ctx: _Ctx) -> None:
    _text(msg.data, "text")
    if not msg.data:
        raise _bad("text: empty")


def _diagnostics(msg: Any, ctx: _Ctx) -> None:
    _stamp_s(msg.header.stamp)
    statuses = list(msg.status)
    if len(statuses) > LIMITS["diag_statuses"]:
        raise _bad(f"diagnostics: {len(statuses)} statuses")
    for s in statuses:
        level = s.level[0] if isinstance(s.level, bytes | bytearray) and s.level \
            else s.level
        if not isinstance(level, int) or not 0 <= level <= 3:
            raise _bad(f"diagnostics: level {s.level!r} is not 0-3")
        for what in ("name", "message", "hardware_id"):
            _text(getattr(s, what), f"diagnostics {what}")
        if len(s.values) > LIMITS["diag_values"]:
            raise _bad(f"diagnostics: {len(s.values)} values")
        for kv in s.values:
            _text(kv.key, "diagnostics key")
            _text(kv.value, "diagnostics value")


_CHECKS: dict[str, Callable[[Any, _Ctx], None]] = {
    tp.COMMANDS: _commands,
    tp.WINCH_STATE: _winch_state,
    tp.JOINT_STATES: _winch_state,
    tp.LOAD_CELLS: _load_cells,
    tp.GPS_PLATFORM: _point(absent_ok=False),
    tp.GPS_AEROSTAT: _point(absent_ok=True),
    tp.LEASH_FORCE: _leash_force,
    tp.TRUTH_BATCH: _truth_batch,
    tp.CLOCK: _clock,
    tp.GRAPH_READY: _string,
    tp.GRAPH_START: _string,
    tp.DIAGNOSTICS: _diagnostics,
}


def checked_topics() -> tuple[str, ...]:
    """Topics with a check (every topic a node of the graph decodes)."""
    return tuple(_CHECKS)


def check(topic: str, msg: Any, expect: Expect | None = None,
          now: Callable[[], float] = lambda: 0.0) -> None:
    """Check one message of ``topic`` (stateless: no ``/clock`` history).

    Raises
    ------
    MalformedMessageError
        With the reason; ``KeyError`` if ``topic`` has no check.
    """
    _CHECKS[topic](msg, _Ctx(expect or Expect(), now))


# ------------------------------------------------------------------ counting and reporting
@dataclass
class _TopicDrops:
    count: int = 0
    reason: str = ""
    reported: int = 0  # count at the last report
    reported_at: float = -math.inf  # monotonic s


@dataclass
class DropCounter:
    """Dropped messages per topic, and when to report them (rate-limited).

    The first drop on a topic is reported at once, later ones at most every
    ``period_s`` [s of wall time] (:meth:`due`) and the rest by :meth:`pending`
    (called from the node's heartbeat).
    """

    period_s: float = 1.0
    topics: dict[str, _TopicDrops] = field(default_factory=dict)

    def drop(self, topic: str, reason: str) -> None:
        """Count one dropped message of ``topic``."""
        d = self.topics.setdefault(topic, _TopicDrops())
        d.count += 1
        d.reason = reason

    @property
    def total(self) -> int:
        """Messages dropped over all topics."""
        return sum(d.count for d in self.topics.values())

    def counts(self) -> dict[str, int]:
        """``{topic: dropped}``."""
        return {t: d.count for t, d in self.topics.items()}

    def due(self, topic: str, now: float | None = None) -> bool:
        """True (and marked reported) when ``topic``'s drops should be reported now."""
        d = self.topics.get(topic)
        now = time.monotonic() if now is None else now
        if d is None or d.count == d.reported or now - d.reported_at < self.period_s:
            return False
        d.reported, d.reported_at = d.count, now
        return True

    def pending(self, now: float | None = None) -> list[str]:
        """Topics with drops not yet reported (marked reported)."""
        now = time.monotonic() if now is None else now
        out = [t for t, d in self.topics.items() if d.count != d.reported]
        for t in out:
            self.topics[t].reported, self.topics[t].reported_at = self.topics[t].count, now
        return out

    def line(self, topic: str) -> str:
        """``"dropped 3 malformed messages on /t: <last reason>"``."""
        d = self.topics[topic]
        return (f"dropped {d.count} malformed message{'s' if d.count != 1 else ''} on "
                f"{topic}: {d.reason}")


class Door:
    """The checks of one node: :meth:`admit` a message, or :meth:`wrap` a callback.

    Parameters
    ----------
    expect : Expect  The node's expectations (set ``expect.n_winches`` from its
        parameters before messages arrive).
    now : callable  The node's time [s] (its ROS clock: sim time with ``use_sim_time``).
    on_drop : callable, optional  ``on_drop(topic)`` after each drop (the node reports).
    wall : callable  Wall time [s] (monotonic: it runs on while the process is stopped),
        to measure pauses of the input.
    """

    def __init__(self, expect: Expect | None = None, now: Callable[[], float] = lambda: 0.0,
                 on_drop: Callable[[str], None] | None = None,
                 wall: Callable[[], float] = time.monotonic) -> None:
        self.expect = expect or Expect()
        self.counter = DropCounter()
        self.on_drop = on_drop
        self._ctx = _Ctx(self.expect, now, wall)

    def admit(self, topic: str, msg: Any) -> bool:
        """True if ``msg`` passes ``topic``'s check (topics without one pass); else
        count the drop, call ``on_drop`` and return False."""
        fn = _CHECKS.get(topic)
        if fn is None:
            return True
        self._ctx.arrived()
        try:
            fn(msg, self._ctx)
        except MalformedMessageError as exc:
            self.counter.drop(topic, str(exc))
            if self.on_drop is not None:
                self.on_drop(topic)
            return False
        return True

    def wrap(self, topic: str, callback: Callable[[Any], None]) -> Callable[[Any], None]:
        """``callback`` behind the check of ``topic``: malformed messages never reach it."""
        def guarded(msg: Any) -> None:
            if self.admit(topic, msg):
                callback(msg)
        return guarded
