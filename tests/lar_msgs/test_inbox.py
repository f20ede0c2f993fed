"""The lockstep inbox without DDS: windows complete, take, order, stamps."""

from __future__ import annotations

import pytest

from lar_msgs.convert import ns_to_time, time_to_ns
from lar_msgs.inbox import ClockMode, Inbox, IncompleteWindowError, key_time, stamp_key


def _plant_like() -> Inbox:
    # window m needs drive samples 2m, 2m+1 and the load cells stamped m
    return Inbox(lambda m: {"drive": range(2 * m, 2 * m + 2), "cells": m})


def test_window_ready_only_when_every_input_arrived() -> None:
    box = _plant_like()
    box.put("cells", 0, "T0")
    assert not box.ready() and box.missing() == {"drive": [0, 1]}
    box.extend("drive", 0, ["u0"])
    assert box.missing() == {"drive": [1]}
    box.extend("drive", 1, ["u1", "u2", "u3"])  # batches may reach into the next window
    assert box.ready()
    assert box.take() == {"drive": ["u0", "u1"], "cells": "T0"}
    assert box.window == 1 and not box.ready() and box.missing() == {"cells": [1]}
    assert box.keys("drive") == [2, 3]  # the next window's samples stay


def test_take_of_an_incomplete_window_names_what_is_missing() -> None:
    box = _plant_like()
    box.put("cells", 0, "T0")
    with pytest.raises(IncompleteWindowError, match=r"window 0: missing drive \[0, 1\]"):
        box.take()
    assert box.window == 0 and box.get("cells", 0) == "T0"  # nothing was taken


def test_take_discards_older_keys_and_skip_to() -> None:
    box = Inbox(lambda m: {"fix": 10 * m})
    for k in (0, 5, 10, 20):
        box.put("fix", k, k)
    box.skip_to(1)
    assert box.take() == {"fix": 10}
    assert box.keys("fix") == [20]  # 0 and 5 belonged to windows already past
    assert len(box) == 1 and box.latest("fix") == 20 and box.newest("none") is None


def test_append_orders_a_channel_and_restarts_at_the_window() -> None:
    box = Inbox(lambda m: {} if m == 0 else {"command": m})
    assert box.take() == {}  # window 0 needs nothing
    assert [box.append("command", c) for c in "ab"] == [1, 2]
    assert box.take() == {"command": "a"}
    box.clear("command")
    box.skip_to(7)  # the sender was lost for a while
    assert box.append("command", "z") == 7 and box.take() == {"command": "z"}


def test_stamp_keys_match_the_message_converters() -> None:
    for t in (0.0, 0.1, 0.3, 1e-3, 123.456789, 0.1 - 0.05):
        assert stamp_key(t) == time_to_ns(t)
        assert key_time(stamp_key(t)) == ns_to_time(time_to_ns(t))


def test_clock_modes_parse_from_the_parameter() -> None:
    assert ClockMode("lockstep") is ClockMode.LOCKSTEP
    assert [m.value for m in ClockMode] == ["lockstep", "realtime"]
    with pytest.raises(ValueError, match="'wallclock' is not a valid ClockMode"):
        ClockMode("wallclock")
