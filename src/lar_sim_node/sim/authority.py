"""Command authority of the drives, without rclpy: whose commands the winches obey.

On the rig the PPC takes commands from one master only. In the graph that master is the
controller node (``/lar_controller``: our controller node, a respawned one, or an
external controller that follows docs/controller_contract.md); every command carries its
publisher's identity (the endpoint gid of the rclpy message info), and
:class:`CommandAuthority` decides per message:

* the **registered** publisher's commands are obeyed;
* a publisher of the controller node becomes the registered one when none is registered
  yet, after a controller announced its role on ``/lar/graph/ready`` (our controller at
  the start, a respawned one, an external one), or when the registered publisher left
  the graph; a run-time switch of the law inside our node keeps its publisher;
* any other publisher is **foreign**: its commands are dropped and counted, and the
  first one of each publisher is reported (:attr:`Verdict.first`) — a warning in
  ``realtime``, an error that ends a ``lockstep`` run (its determinism is gone as soon
  as a second source could be obeyed).

Identity is what the graph says (node name and endpoint gid), not a secret: a process
that takes the controller's node name while no controller is alive is obeyed. Protecting
the domain against hostile processes is the job of DDS security (SROS2).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

__all__ = ["AUTHORITY_CHECK", "CONTROLLER_NODE", "RELOOK_EVERY", "CommandAuthority", "Endpoint",
           "Verdict"]

#: Diagnostics check name of the drives' command authority (``"winch: authority"``).
AUTHORITY_CHECK = "authority"
#: A publisher the graph did not list is looked up again every this many commands.
RELOOK_EVERY = 20
#: Fully qualified name of the node whose publisher may become the registered one.
CONTROLLER_NODE = "/lar_controller"


@dataclass(frozen=True)
class Endpoint:
    """A publisher of the commands topic, as the graph lists it.

    Attributes
    ----------
    node : str  Fully qualified node name (``"/lar_controller"``).
    gid : bytes  Endpoint gid (the ``publisher_gid`` of the message info).
    """

    node: str
    gid: bytes


@dataclass(frozen=True)
class Verdict:
    """What to do with one command.

    Attributes
    ----------
    accepted : bool  Obey it.
    node : str  Publisher's node (``"?"`` when the graph does not list it).
    first : bool  Foreign: the first command of this publisher (report it).
    registered : bool  Accepted: this publisher just became the registered one.
    count : int  Dropped: commands of this publisher (or kind) dropped so far.
    fatal : bool  Dropped and from another node than the controller's: in lockstep an
        error of the run (a second instance of the controller node, or a publisher the
        graph does not list, is only a warning).
    """

    accepted: bool
    node: str
    first: bool = False
    registered: bool = False
    count: int = 0
    fatal: bool = False


@dataclass
class _Foreign:
    node: str
    count: int = 0


@dataclass
class CommandAuthority:
    """The drives' single master (see the module docstring).

    Parameters
    ----------
    master_node : str  Node whose publisher may register (default ``/lar_controller``).
    """

    master_node: str = CONTROLLER_NODE
    master: bytes | None = None
    registrations: int = 0
    unidentified: int = 0
    waiting: int = 0
    announced: bool = False
    _unnamed: dict[bytes, int] = field(default_factory=dict)
    foreign: dict[bytes, _Foreign] = field(default_factory=dict)

    @property
    def dropped(self) -> int:
        """Foreign commands dropped so far, over every publisher."""
        return self.unidentified + self.waiting + sum(f.count for f in self.foreign.values())

    def announce(self) -> None:
        """A controller announced its role on ``/lar/graph/ready`` (at the start, after a
        respawn, an external one): the next new publisher of the controller node registers."""
        self.announced = True

    def decide(self, gid: bytes | None, publishers: Callable[[], Sequence[Endpoint]]) -> Verdict:
        """The verdict on a command from endpoint ``gid`` (None: the middleware gave none).

        ``publishers()`` lists the topic's publishers in the graph; it is called only for
        a gid not decided before (the first command of each publisher; for one the graph
        did not list, every :data:`RELOOK_EVERY`-th).
        """
        if gid is not None and gid == self.master:
            return Verdict(True, self.master_node)
        known = self.foreign.get(gid) if gid is not None else None
        if known is not None:
            known.count += 1
            return Verdict(False, known.node, count=known.count, fatal=True)
        seen = self._unnamed.get(gid, 0) if gid is not None else 0
        if gid is not None and seen % RELOOK_EVERY:  # unlisted at its last lookup
            self._unnamed[gid] = seen + 1
            self.unidentified += 1
            return Verdict(False, "?", count=self.unidentified)
        graph = list(publishers()) if gid is not None else []
        node = next((e.node for e in graph if e.gid == gid), "?")
        if gid is not None and node == self.master_node:
            alive = self.master is not None and any(e.gid == self.master for e in graph)
            if self.master is None or self.announced or not alive:
                self.master, self.announced = gid, False
                self.registrations += 1
                return Verdict(True, node, registered=True)
            # a second instance of the controller node: held off until it announces
            self.waiting += 1
            return Verdict(False, node, first=self.waiting == 1, count=self.waiting)
        if gid is None or node == "?":  # not in the graph (yet): decided again later
            if gid is not None:
                self._unnamed[gid] = seen + 1
            self.unidentified += 1
            return Verdict(False, node, first=self.unidentified == 1, count=self.unidentified)
        self.foreign[gid] = _Foreign(node, 1)
        return Verdict(False, node, first=True, count=1, fatal=True)

    def message(self, v: Verdict) -> str:
        """One line about the first dropped command of a publisher."""
        if v.node == "?":
            return ("commands from a publisher the graph does not list ignored: the drives "
                    f"obey only the registered controller {self.master_node!r}")
        if v.node == self.master_node:
            return (f"commands from a second {v.node!r} ignored until it announces the "
                    "controller role (the registered one is alive)")
        return (f"commands from node {v.node!r} ignored: the drives obey only the registered "
                f"controller {self.master_node!r}")
