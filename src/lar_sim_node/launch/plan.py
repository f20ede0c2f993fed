"""A graph run before any process starts: options, validation, node parameters.

:func:`prepare` loads and validates the scenario, the controller name and its parameters
(a typo is a :class:`~lar_sim_node.errors.LarConfigError`, exit 2) and writes the run
folder's ``params.yaml`` (one ``ros__parameters`` block per node); :func:`node_command`
is the command line that starts a node on it.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np
import yaml

from lar_controller.errors import ControllerConfigError
from lar_controller.registry import make_controller
from lar_msgs.handshake import new_graph_id
from lar_msgs.inbox import ClockMode
from lar_sim_node.config.loader import load_scenario, scenario_to_dict
from lar_sim_node.devices.gps import fix_lag
from lar_sim_node.errors import LarConfigError
from lar_sim_node.io.jsonable import to_jsonable
from lar_sim_node.io.run_folder import default_run_dir
from lar_sim_node.launch.hosts import check_graph_id, default_host, parse_nodes, scenario_hash
from lar_sim_node.model.scenario import Scenario
from lar_sim_node.seeds import STREAMS
from lar_sim_node.sim.loop import controller_context, controller_params, loop_timing
from lar_sim_node.sim.realtime import DEFAULT_PRIORITY

__all__ = ["EXTERNAL", "ROLES", "ROLE_MODULES", "LaunchOptions", "Plan", "node_command",
           "prepare"]

ROLE_MODULES: dict[str, str] = {
    "plant": "lar_sim_node.nodes.plant_node",
    "gps": "lar_sim_node.nodes.gps_node",
    "winch": "lar_sim_node.nodes.winch_node",
    "controller": "lar_controller.nodes.controller_node",
}

ROLES = tuple(ROLE_MODULES)

#: The optional live-view bridge (``lar run --foxglove``), started like a role.
BRIDGE_MODULE = "lar_sim_node.nodes.foxglove_node"
"""The rig's roles, in start order."""

EXTERNAL = "external"
"""``--controller external``: the graph without our controller node; a node of the user's
takes the ``controller`` role (docs/controller_contract.md)."""


@dataclass(frozen=True)
class LaunchOptions:
    """Everything ``lar run`` takes.

    Attributes
    ----------
    scenario : str  Scenario file or name.
    overrides : tuple[str, ...]  ``KEY=VALUE`` scenario overrides (``--set``).
    clock : ClockMode
    controller : str | None  Controller name (default: the scenario's); ``external``: start
        no controller node and wait for one that implements docs/controller_contract.md.
    controller_params : Mapping[str, object]  Extra controller parameters.
    duration : float | None  Simulated time [s] (default: the scenario's).
    seed : int | None  Run seed (default: the scenario's).
    run_dir : Path | None  Run folder (default: a new ``runs/<scenario>-<time>[-k]``).
    record : Path | None  Bag folder: also start the recorder node.
    domain_id : int | None  ``ROS_DOMAIN_ID`` (default: fresh).
    network : bool  Leave discovery to the user's environment (no LOCALHOST).
    peers : tuple[str, ...]  With ``network``: static peers (``ROS_STATIC_PEERS``, IPv4
        addresses or hostnames, which must resolve here) of every process; discovery
        range SUBNET unless the environment sets one.
    ready_timeout_s : float  Wall time allowed for the handshake [s].
    controller_timeout_s : float  With ``external``: wall time allowed for the handshake
        (the user's node included) [s].
    grace_s : float  Wall time the graph keeps running after a node died [s].
    command_timeout_s : float  Lockstep: wall time the drives wait for a command [s].
    rt_priority : int | None  Realtime: SCHED_FIFO priority (1–99) of the plant and drives
        (None: :data:`~lar_sim_node.sim.realtime.DEFAULT_PRIORITY`, applied where
        permitted; 0 = the default scheduler).
    respawn : int  Restart a dead node other than the plant up to this many times (like
        launch's ``respawn``); 0 = a dead node ends the run.
    gps_latency : float  GPS latency [s] (a multiple of the 10 ms truth period).
    by_hand : bool  Prepare parameters for nodes started by hand (no launcher role: the
        nodes start by themselves once all are ready).
    stall_timeout_s : float  Wall time after the start without any advance of the sim
        time (``/clock``) after which the run ends as stalled [s].
    probe_s : float  Wall time the launcher listens for foreign ROS nodes on the domain
        before it starts any node [s]; it keeps watching through the handshake (0: no
        probe and no watch for foreign publishers; the lock and the check for a second
        node of one of the graph's names stay).
    progress : Callable | None  ``progress(t, T)`` on every ``/clock``.
    foxglove : tuple[str, int] | None  ``(host, port)``: also start the Foxglove bridge
        node (:mod:`lar_sim_node.nodes.foxglove_node`; docs/foxglove.md).
    foxglove_max_rate_hz : float  The bridge forwards at most this many messages per
        channel and wall second (100; 0: every message).
    nodes : tuple[str, ...] | None  One graph over several hosts: the roles this host
        starts (None: every role, one host); needs ``graph_id``
        (:mod:`lar_sim_node.launch.hosts`).
    graph_id : str | None  The graph id (default: a fresh one); the same on every host.
    lead : bool  With ``nodes``: this host leads the handshake (one host of the graph).
    host : str | None  This host's label in the handshake (default
        :func:`~lar_sim_node.launch.hosts.default_host`).
    """

    scenario: str
    overrides: tuple[str, ...] = ()
    clock: ClockMode = ClockMode.LOCKSTEP
    controller: str | None = None
    controller_params: Mapping[str, object] = field(default_factory=dict)
    duration: float | None = None
    seed: int | None = None
    run_dir: Path | None = None
    record: Path | None = None
    domain_id: int | None = None
    network: bool = False
    peers: tuple[str, ...] = ()
    ready_timeout_s: float = 180.0
    controller_timeout_s: float = 120.0
    grace_s: float = 3.0
    command_timeout_s: float = 1.0
    rt_priority: int | None = None
    respawn: int = 0
    gps_latency: float = 0.0
    by_hand: bool = False
    stall_timeout_s: float = 60.0
    probe_s: float = 2.0
    progress: Callable[[float, float], None] | None = None
    foxglove: tuple[str, int] | None = None
    foxglove_max_rate_hz: float = 100.0
    nodes: tuple[str, ...] | None = None
    graph_id: str | None = None
    lead: bool = False
    host: str | None = None


@dataclass(frozen=True)
class Plan:
    """A validated run: scenario, roles, node parameters, folder."""

    options: LaunchOptions
    scenario: Scenario
    controller: str
    seed: int
    duration: float
    roles: tuple[str, ...]
    params: dict[str, dict[str, object]]
    run_dir: Path
    external: tuple[str, ...] = ()
    """Roles of the handshake that the launcher does not start (``("controller",)``)."""
    graph_id: str = ""
    """This run's graph id (parameter ``graph_id`` of every node; :mod:`lar_msgs.handshake`)."""
    remote: tuple[str, ...] = ()
    """Roles of the graph that other hosts start (``--nodes``)."""
    scenario_hash: str = ""
    """Hash of what this host resolved (:func:`~lar_sim_node.launch.hosts.scenario_hash`)."""
    host: str = ""
    """This host's label in the handshake (``--nodes``; "" on a single host)."""
    lead: bool = True
    """False on a follower host (``--nodes`` without ``--lead``): it waits for the lead's go."""

    @property
    def split(self) -> bool:
        """True when the graph runs over several hosts (``--nodes``)."""
        return bool(self.host)


def _float_list(a: np.ndarray) -> list[float]:
    return [float(x) for x in np.asarray(a, dtype=float).ravel()]


def _controller_ros_params(ctrl: Any, params: Mapping[str, object]) -> dict[str, object]:
    """Controller parameters typed as their schema says (ROS is strict about types)."""
    out: dict[str, object] = {}
    for spec in getattr(ctrl, "schema", ()):
        if spec.name not in params:
            continue
        v = params[spec.name]
        if spec.type is object:  # e.g. the gain set: handed over as the path of its .npz
            if isinstance(v, str | Path):
                out[spec.name] = str(v)
            continue
        out[spec.name] = float(v) if spec.type is float else v  # type: ignore[arg-type]
    return out


class _NoAliasDumper(yaml.SafeDumper):
    """rcl's params-file parser rejects YAML aliases: write shared lists out in full."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


def prepare(opts: LaunchOptions) -> Plan:
    """Validate everything and write ``params.yaml``; start nothing.

    Raises
    ------
    LarConfigError
        Bad scenario, override, duration, controller name or controller parameter.
    """
    sc = load_scenario(opts.scenario, list(opts.overrides))
    name = opts.controller or str(sc.controller.get("name", "none"))
    seed = sc.simulation.seed if opts.seed is None else int(opts.seed)
    tm = loop_timing(sc, opts.duration)
    T = tm.n_periods / tm.control_rate_hz
    steps = opts.gps_latency / (tm.truth_every * tm.dt)
    if not (opts.gps_latency >= 0.0 and abs(steps - round(steps)) < 1e-9):
        raise LarConfigError(f"gps latency must be a multiple of "
                             f"{tm.truth_every * tm.dt:g} s and >= 0, got {opts.gps_latency!r}")
    if not (math.isfinite(opts.grace_s) and opts.grace_s >= 0.0):  # a NaN would never end
        raise LarConfigError(f"grace must be finite and >= 0 s, got {opts.grace_s!r}")
    if opts.peers:
        from lar_sim_node.ros.env import parse_peers, unresolved

        if not opts.network:
            raise LarConfigError("static peers (--peers) are for a graph on the network: "
                                 "add --network")
        try:
            parse_peers(opts.peers)
        except ValueError as exc:
            raise LarConfigError(f"--peers: {exc}") from None
        if bad := unresolved(opts.peers):  # else every node fails: 'Unable to resolve peer'
            raise LarConfigError(f"--peers: {', '.join(map(repr, bad))} does not resolve to "
                                 "an IPv4 address on this host (a typo? add it to /etc/hosts "
                                 "or give its address)")
    prio = DEFAULT_PRIORITY if opts.rt_priority is None else int(opts.rt_priority)
    if not 0 <= prio <= 99:
        raise LarConfigError(f"rt priority must be 0 (off) or 1-99, got {prio}")
    ctx = controller_context(sc)
    ctrl: Any = None
    cparams: dict[str, object] = {}
    if name != EXTERNAL:  # an external node brings its own law and parameters
        from lar_sim_node.design.gain_design import resolve_controller_params

        cparams = resolve_controller_params(
            sc, name, controller_params(sc, name, opts.controller_params))
        try:
            ctrl = make_controller(name)
            ctrl.configure(ctx, cparams)
        except ControllerConfigError as exc:
            raise LarConfigError(str(exc)) from None
    external = ("controller",) if name == EXTERNAL else ()
    roles = tuple(r for r in ROLES if r not in external)
    remote = _check_split(opts, name)
    roles = tuple(r for r in roles if r not in remote)
    graph_roles = [*ROLES] + ([] if opts.by_hand else ["launcher"]) \
        + (["recorder"] if opts.record else []) + (["foxglove"] if opts.foxglove else [])
    run_dir = (opts.run_dir or default_run_dir(sc.name)).resolve()  # a fresh one by default
    graph_id = check_graph_id(opts.graph_id) if opts.graph_id else new_graph_id()
    common: dict[str, object] = {
        "scenario": str(Path(sc.source_path).resolve()) if sc.source_path else opts.scenario,
        "overrides": list(opts.overrides) or [""], "seed": seed, "clock": opts.clock.value,
        "run_dir": str(run_dir), "graph_roles": graph_roles, "graph_id": graph_id,
    }
    params: dict[str, dict[str, object]] = {
        "plant": {**common, "duration": float(T), "realtime_priority": prio},
        "gps": {k: common[k] for k in ("scenario", "overrides", "seed", "graph_roles",
                                        "graph_id")}
        | {"latency_s": float(opts.gps_latency)},
        "winch": {k: common[k] for k in ("scenario", "overrides", "clock", "graph_roles",
                                          "graph_id")}
        | {"command_timeout_s": float(opts.command_timeout_s),
           "realtime_priority": prio},
        "controller": {
            "graph_roles": graph_roles, "graph_id": graph_id, "clock": opts.clock.value,
            "run_dir": str(run_dir),
            **({} if external else {"controller": name}),
            "rate_hz": float(tm.control_rate_hz),
            "drive_rate_hz": float(sc.winch.rate_hz),
            "winch_positions": _float_list(ctx.winch_positions),
            "setpoint": _float_list(ctx.setpoint), "max_speed": float(ctx.max_speed),
            "max_accel": float(ctx.max_accel),
            "payout_sigma_m": float(sc.simulation.payout_sigma), "noise_seed": seed,
            "noise_stream": STREAMS.index("payout"),
            "gps_lag_s": fix_lag(opts.gps_latency, tm.control_rate_hz),
            **_controller_ros_params(ctrl, cparams),
        },
    }
    if opts.foxglove is not None:
        params["foxglove"] = {"graph_roles": graph_roles, "graph_id": graph_id,
                              "host": opts.foxglove[0],
                              "port": int(opts.foxglove[1]),
                              "winch_positions": _float_list(ctx.winch_positions),
                              "truth_period_s": float(tm.truth_every * tm.dt),
                              "max_rate_hz": float(opts.foxglove_max_rate_hz)}
    for p in params.values():  # ROS time = /clock in every node (timers stay on wall time)
        p["use_sim_time"] = True
    run_dir.mkdir(parents=True, exist_ok=True)
    doc = {f"lar_{role}": {"ros__parameters": p} for role, p in params.items()}
    (run_dir / "params.yaml").write_text(yaml.dump(doc, Dumper=_NoAliasDumper, sort_keys=True))
    split = opts.nodes is not None
    resolved = cast(dict[str, object], to_jsonable(scenario_to_dict(sc)))
    digest = scenario_hash(resolved, overrides=list(opts.overrides), seed=seed,
                           duration_s=float(T), clock=opts.clock.value, controller=name,
                           controller_params=dict(sorted(opts.controller_params.items())),
                           gps_latency_s=float(opts.gps_latency))
    return Plan(opts, sc, name, seed, T, roles, params, run_dir, external, graph_id, remote,
                digest, (opts.host or default_host()) if split else "",
                opts.lead or not split)


def _check_split(opts: LaunchOptions, controller: str) -> tuple[str, ...]:
    """The roles other hosts start (``--nodes``; none on a single host); what does not go
    with a split is refused."""
    if opts.nodes is None:
        if opts.lead:
            raise LarConfigError("--lead is for a graph over several hosts (with --nodes)")
        return ()
    if not opts.graph_id:
        raise LarConfigError("--nodes needs --graph-id ID, the same on every host of the "
                             "graph")
    if opts.domain_id is None and not opts.network:
        raise LarConfigError("--nodes needs --domain-id N (or --network and ROS_DOMAIN_ID), "
                             "the same on every host of the graph")
    what = [w for w, on in (("--controller external", controller == EXTERNAL),
                            ("--record", opts.record is not None),
                            ("--foxglove", opts.foxglove is not None)) if on]
    if what:
        raise LarConfigError(f"--nodes does not go with {', '.join(what)} yet (one host "
                             "only)")
    local = parse_nodes(",".join(opts.nodes), ROLES)
    return tuple(r for r in ROLES if r not in local)


def node_command(role: str, params_file: Path) -> list[str]:
    """``argv`` that starts the node of ``role`` (no console script needed on PATH)."""
    module = BRIDGE_MODULE if role == "foxglove" else ROLE_MODULES[role]
    return [sys.executable, "-m", module, "--ros-args", "-r",
            f"__node:=lar_{role}", "--params-file", str(params_file)]
