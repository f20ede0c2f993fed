"""The node processes of a graph run: spawn, watch, respawn, stop like ``ros2 launch``.

Every node is its own OS process (``python -m <module> --ros-args --params-file
params.yaml``) in a session of its own, with one log per node in the run folder. The
stop sequence is ``ros2 launch``'s: SIGINT, wait, SIGTERM, wait, SIGKILL. Every child
carries this process's pid (:data:`lar_msgs.lifetime.PARENT_ENV`) and ends with it, also
when the launcher is killed by SIGKILL and runs no stop sequence at all
(:func:`lar_msgs.lifetime.die_with_parent`: the parent-death signal).
"""

from __future__ import annotations

import contextlib
import signal
import subprocess
import time
from collections.abc import Mapping
from pathlib import Path
from typing import IO

from lar_sim_node.launch.plan import Plan, node_command

__all__ = ["Children", "node_commands", "stop_process", "write_provenance"]


def node_commands(plan: Plan) -> dict[str, list[str]]:
    """Command line of every process of ``plan`` (the recorder's too, if recording)."""
    params_file = plan.run_dir / "params.yaml"
    cmds = {role: node_command(role, params_file) for role in plan.roles}
    if plan.options.record is not None:
        from lar_sim_node.io.recorder import recorder_command

        # header stamps (sim time from the first message, never the wall clock) and the
        # run's provenance in the bag (docs/recording.md)
        cmds["recorder"] = recorder_command(plan.options.record,
                                            stats_file=plan.run_dir / "recorder_stats.json",
                                            stamp="header", graph_roles=plan.roles,
                                            metadata_file=write_provenance(plan),
                                            winch_positions=plan.params["controller"][
                                                "winch_positions"])  # type: ignore[arg-type]
        if "--ros-args" not in cmds["recorder"]:
            cmds["recorder"].append("--ros-args")
        cmds["recorder"] += ["-p", f"graph_id:={plan.graph_id}"]  # its handshake's graph
    if plan.options.foxglove is not None:
        cmds["foxglove"] = node_command("foxglove", params_file)
    return cmds


def write_provenance(plan: Plan) -> Path:
    """Write ``provenance.json`` (the bag's metadata records) into the run folder."""
    import json

    from lar_sim_node.io.provenance import PROVENANCE, provenance_of

    o = plan.options
    params = plan.run_dir / "params.yaml"
    prov = provenance_of(plan.scenario, producer="lar run", overrides=o.overrides,
                         seed=plan.seed, controller=plan.controller, duration_s=plan.duration,
                         clock=o.clock.value,
                         params_yaml=params.read_text() if params.is_file() else "")
    out = plan.run_dir / "provenance.json"
    out.write_text(json.dumps({PROVENANCE: prov.to_metadata()}, indent=1))
    return out


def stop_process(proc: subprocess.Popen[bytes], *, sigint_s: float = 5.0,
                 sigterm_s: float = 3.0) -> int | None:
    """Stop a child like ``ros2 launch``: SIGINT, wait, SIGTERM, wait, SIGKILL.

    A stopped child (SIGSTOP, a debugger) is continued first, so that it can end
    cleanly and write what it holds."""
    if proc.poll() is None:
        with contextlib.suppress(ProcessLookupError):
            proc.send_signal(signal.SIGCONT)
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


class Children:
    """The running processes of one graph, by role.

    Parameters
    ----------
    cmds : mapping  Role → command line.
    env : mapping  Environment of every child (:func:`lar_sim_node.ros.env.graph_env`).
    run_dir : Path  Folder of the ``<role>.log`` files.
    """

    def __init__(self, cmds: Mapping[str, list[str]], env: Mapping[str, str],
                 run_dir: Path) -> None:
        from lar_msgs.lifetime import parent_env

        self.cmds, self.run_dir = dict(cmds), run_dir
        self.env = {**env, **parent_env()}
        self._logs: list[IO[bytes]] = []
        self.log_start: dict[str, int] = {}  # byte offset of this run's part of each log
        self.procs: dict[str, subprocess.Popen[bytes]] = {}
        for role in self.cmds:
            self.spawn(role)

    def spawn(self, role: str) -> None:
        """Start (or restart) the process of ``role``, its output appended to its log."""
        log = open(self.run_dir / f"{role}.log", "ab")  # noqa: SIM115 (closed in stop_all)
        self._logs.append(log)
        self.log_start[role] = log.tell()
        self.procs[role] = subprocess.Popen(self.cmds[role], env=self.env, stdout=log,
                                            stderr=subprocess.STDOUT,
                                            stdin=subprocess.DEVNULL, start_new_session=True)

    def reason(self, role: str) -> str:
        """``": <the log line saying why>"`` for a node that ended ("" if its log is empty)."""
        from lar_sim_node.io.run_folder import log_reason

        line = log_reason(self.run_dir / f"{role}.log", self.log_start.get(role, 0))
        return f": {line}" if line else ""

    def dead(self) -> list[tuple[str, int | None]]:
        """``(role, exit status)`` of every process that has ended."""
        return [(r, p.poll()) for r, p in self.procs.items() if p.poll() is not None]

    def poll(self, role: str) -> int | None:
        """Exit status of ``role`` (None while it runs)."""
        return self.procs[role].poll()

    def stop_all(self) -> dict[str, int | None]:
        """Stop every process (the plant after the others, the recorder last, after a
        moment to drain what is still in flight); close the logs; the exit codes."""
        codes: dict[str, int | None] = {}
        order = [r for r in self.procs if r not in ("plant", "recorder")] \
            + (["plant"] if "plant" in self.procs else [])  # another host's, across hosts
        for role in order:
            codes[role] = stop_process(self.procs[role])
        if "recorder" in self.procs:
            time.sleep(0.5)
            codes["recorder"] = stop_process(self.procs["recorder"])
        for log in self._logs:
            log.close()
        return codes
