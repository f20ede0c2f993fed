"""The in-process controller manager as the live view's parameter target.

The Foxglove server calls :class:`ManagerParameters` from its own thread while the loop
ticks the manager in the main thread; a set request is therefore queued and applied by
the loop between two control periods (:meth:`ManagerParameters.pump`), and the caller
waits for it. When no loop pumps (before the start, after the end) it is applied at once.
Exposed names: the running controller's schema rows (gains such as ``kp`` [1/s],
eq. 3.24), ``setpoint`` [m] and ``controller`` (a switch at the next tick).
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Mapping, Sequence
from typing import Any

__all__ = ["ManagerParameters"]


class ManagerParameters:
    """Get/set the parameters of a :class:`~lar_controller.manager.ControllerManager`."""

    def __init__(self, manager: Any, *, wait_s: float = 5.0) -> None:
        self.manager = manager
        self.wait_s = float(wait_s)
        self.pumping = False
        self._q: queue.Queue[tuple[dict[str, object], threading.Event, list[Any]]] = \
            queue.Queue()

    def _values(self) -> dict[str, object]:
        ctrl = self.manager.controller
        p = dict(getattr(ctrl, "params", {}))
        out: dict[str, object] = {"controller": self.manager.name}
        for s in getattr(ctrl, "schema", ()):
            if s.type is not object:
                out[s.name] = p.get(s.name, s.default)
        sp = getattr(ctrl, "_setpoint", None)
        if sp is None:
            sp = self.manager.context.setpoint
        out["setpoint"] = [float(x) for x in sp]
        return out

    def get(self, names: Sequence[str]) -> dict[str, object]:
        v = self._values()
        return v if not names else {n: v[n] for n in names if n in v}

    def _apply(self, values: Mapping[str, object]) -> dict[str, object]:
        now = self._values()
        typed = [(k, float(v) if isinstance(now.get(k), float) and isinstance(v, int)
                  and not isinstance(v, bool) else v) for k, v in values.items()]
        self.manager.apply_parameters(typed)  # a JSON 1 for a float gain is 1.0
        return self.get(list(values))

    def set(self, values: Mapping[str, object]) -> dict[str, object]:
        if not self.pumping:
            return self._apply(values)
        done, box = threading.Event(), []
        self._q.put((dict(values), done, box))
        if not done.wait(self.wait_s):
            raise TimeoutError("the simulation loop did not take the parameter change")
        if isinstance(box[0], BaseException):
            raise box[0]
        return box[0]

    def pump(self) -> None:
        """Apply queued changes (called by the loop between control periods)."""
        while True:
            try:
                values, done, box = self._q.get_nowait()
            except queue.Empty:
                return
            try:
                box.append(self._apply(values))
            except Exception as exc:  # handed back to the requesting thread
                box.append(exc)
            done.set()
