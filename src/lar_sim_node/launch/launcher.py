"""Launcher of the LAR graph: one OS process per node, handshake, run, clean stop.

What ``lar run`` does, in order:

1. :func:`prepare` loads and validates the scenario, the controller name and its
   parameters (a typo is a :class:`~lar_sim_node.errors.LarConfigError`, exit 2) —
   before any process starts — and writes the run folder's ``params.yaml``.
2. :func:`launch` starts every node as its own process (``python -m <module> --ros-args
   --params-file params.yaml``) with ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and a
   fresh ``ROS_DOMAIN_ID`` (unless a network setup is asked for), one log per node in
   the run folder; waits until every node has published its role on
   ``/lar/graph/ready`` (each does so once its own endpoints have matched, see
   :mod:`lar_msgs.ros.node`); publishes ``/lar/graph/start``; watches ``/diagnostics`` and
   the children.
3. The run ends when the plant exits (it stops at the duration), or when a node dies
   (after ``grace_s`` of wall time, so that the consequences, e.g. a tripped winch
   watchdog, are reported), or on Ctrl-C. Children are stopped like ``ros2 launch``
   does: SIGINT, wait, SIGTERM, wait, SIGKILL.
4. The plant's ``plant.npz`` and the controller's ``controller.npz`` become a
   :class:`~lar_sim_node.loop.RunResult`; the summary has the keys of ``lar simulate``
   (:func:`lar_sim_node.summary.summarize`) plus ``rtf``, ``late_steps_fraction``,
   ``step_lateness_p99_ms``, the warnings seen on ``/diagnostics`` and the nodes'
   exit status.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import IO, Any

import numpy as np
import yaml

from lar_controller.errors import ControllerConfigError
from lar_controller.registry import make_controller
from lar_sim_node.config.loader import load_scenario
from lar_sim_node.devices.gps import fix_lag
from lar_sim_node.errors import LarConfigError, LarError
from lar_sim_node.model.scenario import Scenario
from lar_sim_node.ros.env import graph_env
from lar_sim_node.seeds import STREAMS
from lar_sim_node.sim.loop import (
    RunResult,
    controller_context,
    controller_params,
    loop_timing,
)

__all__ = ["ROLE_MODULES", "ClockMode", "GraphRun", "LaunchOptions", "NodeDiedError",
           "Plan", "launch", "prepare", "run_graph", "stop_process"]

ROLE_MODULES: dict[str, str] = {
    "plant": "lar_sim_node.nodes.plant_node",
    "gps": "lar_sim_node.nodes.gps_node",
    "winch": "lar_sim_node.nodes.winch_node",
    "controller": "lar_controller.nodes.controller_node",
}


class ClockMode(Enum):
    """Time mode of a graph run (see :mod:`lar_sim_node.nodes.plant_node`)."""

    LOCKSTEP = "lockstep"
    REALTIME = "realtime"


class NodeDiedError(LarError, RuntimeError):
    """A node process ended before the run did."""


@dataclass(frozen=True)
class LaunchOptions:
    """Everything ``lar run`` takes.

    Attributes
    ----------
    scenario : str  Scenario file or name.
    overrides : tuple[str, ...]  ``KEY=VALUE`` scenario overrides (``--set``).
    clock : ClockMode
    controller : str | None  Controller name (default: the scenario's).
    controller_params : Mapping[str, object]  Extra controller parameters.
    duration : float | None  Simulated time [s] (default: the scenario's).
    seed : int | None  Run seed (default: the scenario's).
    run_dir : Path | None  Run folder (default: ``runs/<scenario>-<time>``).
    record : Path | None  Bag folder: also start the recorder node.
    domain_id : int | None  ``ROS_DOMAIN_ID`` (default: fresh).
    network : bool  Leave discovery to the user's environment (no LOCALHOST).
    ready_timeout_s : float  Wall time allowed for the handshake [s].
    grace_s : float  Wall time the graph keeps running after a node died [s].
    command_timeout_s : float  Lockstep: wall time the drives wait for a command [s].
    rt_priority : int  Realtime: SCHED_FIFO priority of the plant and drives (0 = off).
    respawn : int  Restart a dead node other than the plant up to this many times (like
        launch's ``respawn``); 0 = a dead node ends the run.
    gps_latency : float  GPS latency [s] (a multiple of the 10 ms truth period).
    by_hand : bool  Prepare parameters for nodes started by hand (no launcher role: the
        nodes start by themselves once all are ready).
    progress : Callable | None  ``progress(t, T)`` on every ``/clock``.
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
    ready_timeout_s: float = 180.0
    grace_s: float = 3.0
    command_timeout_s: float = 1.0
    rt_priority: int = 0
    respawn: int = 0
    gps_latency: float = 0.0
    by_hand: bool = False
    progress: Callable[[float, float], None] | None = None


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


@dataclass
class GraphRun:
    """Outcome of a graph run."""

    plan: Plan
    result: RunResult | None
    summary: dict[str, object]
    exit_codes: dict[str, int | None]
    dead: list[tuple[str, int | None]]
    diagnostics: list[dict[str, object]]
    message: str | None = None

    @property
    def ok(self) -> bool:
        """True when the run completed and no node died."""
        return self.message is None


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
    from lar_sim_node.design.gain_design import resolve_controller_params

    cparams = resolve_controller_params(sc, name,
                                        controller_params(sc, name, opts.controller_params))
    ctx = controller_context(sc)
    try:
        ctrl = make_controller(name)
        ctrl.configure(ctx, cparams)
    except ControllerConfigError as exc:
        raise LarConfigError(str(exc)) from None
    roles = ("plant", "gps", "winch", "controller")
    graph_roles = [*roles] + ([] if opts.by_hand else ["launcher"]) \
        + (["recorder"] if opts.record else [])
    run_dir = opts.run_dir or Path("runs") / f"{sc.name}-{time.strftime('%Y%m%d-%H%M%S')}"
    run_dir = run_dir.resolve()
    common: dict[str, object] = {
        "scenario": str(Path(sc.source_path).resolve()) if sc.source_path else opts.scenario,
        "overrides": list(opts.overrides) or [""], "seed": seed, "clock": opts.clock.value,
        "run_dir": str(run_dir), "graph_roles": graph_roles,
    }
    params: dict[str, dict[str, object]] = {
        "plant": {**common, "duration": float(T), "realtime_priority": int(opts.rt_priority)},
        "gps": {k: common[k] for k in ("scenario", "overrides", "seed", "graph_roles")}
        | {"latency_s": float(opts.gps_latency)},
        "winch": {k: common[k] for k in ("scenario", "overrides", "clock", "graph_roles")}
        | {"command_timeout_s": float(opts.command_timeout_s),
           "realtime_priority": int(opts.rt_priority)},
        "controller": {
            "graph_roles": graph_roles, "clock": opts.clock.value, "run_dir": str(run_dir),
            "controller": name, "rate_hz": float(tm.control_rate_hz),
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
    run_dir.mkdir(parents=True, exist_ok=True)
    doc = {f"lar_{role}": {"ros__parameters": p} for role, p in params.items()}
    (run_dir / "params.yaml").write_text(yaml.dump(doc, Dumper=_NoAliasDumper, sort_keys=True))
    return Plan(opts, sc, name, seed, T, roles, params, run_dir)


def node_command(role: str, params_file: Path) -> list[str]:
    """``argv`` that starts the node of ``role`` (no console script needed on PATH)."""
    return [sys.executable, "-m", ROLE_MODULES[role], "--ros-args", "-r",
            f"__node:=lar_{role}", "--params-file", str(params_file)]


def stop_process(proc: subprocess.Popen[bytes], *, sigint_s: float = 5.0,
                 sigterm_s: float = 3.0) -> int | None:
    """Stop a child like ``ros2 launch``: SIGINT, wait, SIGTERM, wait, SIGKILL."""
    for sig, wait in ((signal.SIGINT, sigint_s), (signal.SIGTERM, sigterm_s),
                      (signal.SIGKILL, 2.0)):
        if proc.poll() is not None:
            break
        try:
            proc.send_signal(sig)
        except ProcessLookupError:
            break
        try:
            proc.wait(timeout=wait)
        except subprocess.TimeoutExpired:
            continue
    return proc.poll()


class _Graph:
    """The launcher's own rclpy node and the children (only used inside :func:`launch`)."""

    def __init__(self, plan: Plan, env: dict[str, str]) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from rclpy.signals import SignalHandlerOptions

        from lar_msgs import convert as cv
        from lar_msgs import topics as tp
        from lar_msgs.ros.qos import to_rclpy

        self.cv, self.tp = cv, tp
        self.plan = plan
        self.ctx = rclpy.Context()
        rclpy.init(args=["lar_launcher"], context=self.ctx,
                   domain_id=int(env["ROS_DOMAIN_ID"]) if "ROS_DOMAIN_ID" in env else None,
                   signal_handler_options=SignalHandlerOptions.NO)  # Ctrl-C is ours
        self.node = Node("lar_launcher", context=self.ctx, start_parameter_services=False)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        row = tp.TOPIC_BY_NAME
        self.ready: set[str] = set()
        self.diagnostics: list[dict[str, object]] = []
        self.sim_t = 0.0
        n = self.node
        n.create_subscription(cv.msg_class(row[tp.GRAPH_READY].msg_type), tp.GRAPH_READY,
                              lambda m: self.ready.add(cv.string_from_msg(m)),
                              to_rclpy(row[tp.GRAPH_READY].qos))
        n.create_subscription(cv.msg_class(row[tp.DIAGNOSTICS].msg_type), tp.DIAGNOSTICS,
                              self._on_diag, to_rclpy(row[tp.DIAGNOSTICS].qos))
        n.create_subscription(cv.msg_class(row[tp.CLOCK].msg_type), tp.CLOCK, self._on_clock,
                              to_rclpy(row[tp.CLOCK].qos))
        self.start_pub = n.create_publisher(cv.msg_class(row[tp.GRAPH_START].msg_type),
                                            tp.GRAPH_START, to_rclpy(row[tp.GRAPH_START].qos))

    def _on_diag(self, msg: Any) -> None:
        t, statuses = self.cv.diagnostics_from_msg(msg)
        for s in statuses:
            self.diagnostics.append({"t": t, "level": s.level.name, "name": s.name,
                                     "message": s.message})

    def _on_clock(self, msg: Any) -> None:
        self.sim_t = self.cv.clock_from_msg(msg)
        if self.plan.options.progress is not None:
            self.plan.options.progress(self.sim_t, self.plan.duration)

    def spin(self, seconds: float) -> None:
        end = time.perf_counter() + seconds
        while (left := end - time.perf_counter()) > 0:
            self.executor.spin_once(timeout_sec=left)

    def start(self, run_id: str) -> None:
        self.start_pub.publish(self.cv.string_to_msg(run_id))

    def close(self) -> None:
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.ctx)


def _commands(plan: Plan) -> dict[str, list[str]]:
    params_file = plan.run_dir / "params.yaml"
    cmds = {role: node_command(role, params_file) for role in plan.roles}
    if plan.options.record is not None:
        from lar_sim_node.io.recorder import recorder_command

        cmds["recorder"] = recorder_command(plan.options.record,
                                            stats_file=plan.run_dir / "recorder_stats.json")
    return cmds


def _spawn(plan: Plan, role: str, cmd: list[str], env: dict[str, str],
           logs: list[IO[bytes]]) -> subprocess.Popen[bytes]:
    log = open(plan.run_dir / f"{role}.log", "ab")  # noqa: SIM115 (closed in launch)
    logs.append(log)
    return subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL, start_new_session=True)


def _dead(procs: Mapping[str, subprocess.Popen[bytes]]) -> list[tuple[str, int | None]]:
    return [(r, p.poll()) for r, p in procs.items() if p.poll() is not None]


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt(f"signal {signum}")


def launch(plan: Plan) -> GraphRun:
    """Start the graph of ``plan``, run it to the end and collect the result.

    SIGINT and SIGTERM end the run cleanly (children stopped, partial results kept).
    """
    previous = {sig: signal.signal(sig, _interrupt) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        return _launch(plan)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _launch(plan: Plan) -> GraphRun:
    opts = plan.options
    env = graph_env(opts.domain_id, network=opts.network)
    for key in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "RMW_IMPLEMENTATION"):
        if key in env:
            os.environ[key] = env[key]
    graph = _Graph(plan, env)
    cmds = _commands(plan)
    logs: list[IO[bytes]] = []
    procs = {role: _spawn(plan, role, cmd, env, logs) for role, cmd in cmds.items()}
    respawns: dict[str, int] = {}
    wanted = set(procs)
    dead: list[tuple[str, int | None]] = []
    message: str | None = None
    try:
        t_end = time.perf_counter() + opts.ready_timeout_s
        while not wanted <= graph.ready:
            graph.spin(0.05)
            if (gone := _dead(procs)):
                dead = gone
                role, rc = gone[0]
                raise NodeDiedError(f"node {role!r} exited with status {rc} before the graph "
                                    f"was ready (log: {plan.run_dir / (role + '.log')})")
            if time.perf_counter() > t_end:
                missing = ", ".join(sorted(wanted - graph.ready))
                raise NodeDiedError(f"graph not ready after {opts.ready_timeout_s} s: "
                                    f"waiting for {missing}")
        graph.start(plan.run_dir.name)
        died_at: float | None = None
        while True:
            graph.spin(0.05)
            plant = procs["plant"].poll()
            if plant is not None:
                if plant != 0 and not dead:
                    dead.append(("plant", plant))
                break
            gone = [(r, rc) for r, rc in _dead(procs) if (r, rc) not in dead]
            for role, rc in list(gone):
                if opts.respawn and role != "plant" and respawns.get(role, 0) < opts.respawn:
                    respawns[role] = respawns.get(role, 0) + 1
                    graph.diagnostics.append({
                        "t": graph.sim_t, "level": "WARN", "name": "launcher: respawn",
                        "message": f"node {role!r} died (exit {rc}): respawned "
                                   f"({respawns[role]}/{opts.respawn})"})
                    procs[role] = _spawn(plan, role, cmds[role], env, logs)
                    gone.remove((role, rc))
            if gone and died_at is None:
                died_at = time.perf_counter()
            dead += gone
            if died_at is not None and time.perf_counter() - died_at > opts.grace_s:
                break
        graph.spin(0.2)  # last diagnostics
    except KeyboardInterrupt:
        message = "interrupted"
    finally:
        codes: dict[str, int | None] = {}
        # the recorder goes last, after a moment to drain what is still in flight
        order = [r for r in procs if r not in ("plant", "recorder")] + ["plant"]
        for role in order:
            codes[role] = stop_process(procs[role])
        if "recorder" in procs:
            time.sleep(0.5)
            codes["recorder"] = stop_process(procs["recorder"])
        graph.close()
        for log in logs:
            log.close()
    if dead and message is None:
        names = ", ".join(f"{r!r} (exit {rc})" for r, rc in dead)
        message = f"node {names} died during the run (logs in {plan.run_dir})"
    result = _collect(plan, graph.diagnostics)
    summary = _summary(plan, result, graph.diagnostics, codes, dead, env)
    summary["respawns"] = respawns
    return GraphRun(plan, result, summary, codes, dead, graph.diagnostics, message)


def _collect(plan: Plan, diagnostics: list[dict[str, object]]) -> RunResult | None:
    f = plan.run_dir / "plant.npz"
    if not f.exists():
        return None
    with np.load(f) as z:
        hist = {k: z[k] for k in z.files}
    c = plan.run_dir / "controller.npz"
    if c.exists():
        with np.load(c) as z:
            for k in z.files:
                hist[k] = z[k]
    timing_file = plan.run_dir / "plant_timing.json"
    timing = json.loads(timing_file.read_text()) if timing_file.exists() else {}
    T = float(len(hist["t"]) * plan.scenario.simulation.dt)
    wall = float(timing.get("wall_time_s", math.nan))
    res = RunResult(plan.scenario, plan.controller, plan.seed, T, wall, hist,
                    [d for d in diagnostics if d["level"] != "OK"],
                    {k: float(v) for k, v in timing.items()})
    return res


def _summary(plan: Plan, result: RunResult | None, diagnostics: list[dict[str, object]],
             codes: Mapping[str, int | None], dead: Sequence[tuple[str, int | None]],
             env: Mapping[str, str]) -> dict[str, object]:
    from lar_sim_node.sim.summary import summarize

    out: dict[str, object] = {}
    if result is not None and len(result.histories["t"]):
        out.update(summarize(result.histories))
    out.update({"scenario": plan.scenario.name, "controller": plan.controller,
                "seed": plan.seed, "clock": plan.options.clock.value})
    timing = result.timing if result is not None else {}
    for key in ("rtf", "late_steps_fraction", "step_lateness_p99_ms"):
        out[key] = timing.get(key, math.nan)
    out["wall_s"] = timing.get("wall_time_s", math.nan)  # same key as lar simulate
    warnings = [d for d in diagnostics if d["level"] != "OK"]
    out["watchdog_tripped"] = any(d["name"] == "winch: watchdog" for d in warnings)
    out["warnings"] = [f"t={float(d['t']):.3f} s {d['name']}: {d['message']}"  # type: ignore[arg-type]
                       for d in warnings]
    out["exit_codes"] = dict(codes)
    out["dead_nodes"] = [r for r, _ in dead]
    out["run_dir"] = str(plan.run_dir)
    out["domain_id"] = env.get("ROS_DOMAIN_ID")
    return out


def run_graph(opts: LaunchOptions) -> GraphRun:
    """:func:`prepare` then :func:`launch`."""
    return launch(prepare(opts))
