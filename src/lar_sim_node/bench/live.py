"""``lar bench graph --foxglove``: what the live view's bridge costs the lockstep graph.

Paired lockstep runs of the reference system, alternating without and with the bridge
node (``lar run --foxglove``) and a WebSocket client subscribed to every channel, as
Foxglove would be (the ``websockets`` package, a dev dependency; without it the bridge
runs with no client and ``foxglove_client`` says so). Figures: the median ``rtf`` of
each, and ``foxglove_cost_fraction`` = 1 − median(rtf_with / rtf_without) of the pairs
(target ≤ 0.10), with the bridge's default thinning (``lar run --foxglove-max-rate``, 100
messages per channel and wall second); ``foxglove_cost_fraction_unthinned``: the same
with every message forwarded (``--foxglove-max-rate 0``, 2 pairs);
``graph_cpu_s_per_sim_s_*``: CPU seconds of all node processes per sim second (the
bridge's included), which a machine shared with other work distorts less than the
wall-clock rtf.
"""

from __future__ import annotations

import json
import resource
import socket
import statistics
import threading
import time
from pathlib import Path
from typing import Any

__all__ = ["bench_foxglove"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class _Subscriber(threading.Thread):
    """Connects (retrying), subscribes to every advertised channel, drains frames."""

    def __init__(self, port: int) -> None:
        super().__init__(daemon=True)
        self.port, self.frames, self.stop = port, 0, threading.Event()

    def run(self) -> None:
        from websockets.sync.client import connect

        while not self.stop.is_set():
            try:
                ws = connect(f"ws://127.0.0.1:{self.port}", subprotocols=["foxglove.sdk.v1"],
                             max_size=None, open_timeout=2, legacy=True)
                break
            except (OSError, TimeoutError):
                time.sleep(0.1)
        else:
            return
        sub = 0
        while not self.stop.is_set():
            try:
                frame = ws.recv(timeout=0.2)
            except TimeoutError:
                continue
            except Exception:  # the bridge stopped at the end of the run
                return
            self.frames += 1
            if isinstance(frame, str) and (msg := json.loads(frame)).get("op") == "advertise":
                subs = [{"id": (sub := sub + 1), "channelId": ch["id"]}
                        for ch in msg["channels"]]
                ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
        ws.close()


def _lockstep(name: str, overrides: tuple[str, ...], seconds: float, run_dir: Path,
              port: int | None, domain_id: int | None,
              max_rate_hz: float = 100.0) -> tuple[float, float]:
    """``(rtf, CPU seconds of all node processes per sim second)`` of one lockstep run."""
    from lar_sim_node.launch import LaunchOptions, run_graph

    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = run_graph(LaunchOptions(name, overrides=overrides, controller="pid",
                                  duration=seconds, run_dir=run_dir, domain_id=domain_id,
                                  foxglove=None if port is None else ("127.0.0.1", port),
                                  foxglove_max_rate_hz=max_rate_hz),
                    reraise_interrupt=True)
    if not out.ok:
        from lar_sim_node.bench.keep import failed

        raise failed("bench graph --foxglove: lockstep run", run_dir, out.message)
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (ru1.ru_utime + ru1.ru_stime) - (ru0.ru_utime + ru0.ru_stime)
    return float(out.summary["rtf"]), cpu / seconds  # type: ignore[arg-type]


def bench_foxglove(name: str, overrides: tuple[str, ...], seconds: float, tmp: Path,
                   pairs: int = 3, domain_id: int | None = None,
                   client: bool = True, unthinned_pairs: int = 2) -> dict[str, Any]:
    """Thinned (default) pairs, then ``unthinned_pairs`` with every message forwarded."""
    out = _pairs(name, overrides, seconds, tmp / "thinned", pairs, domain_id, client, 100.0)
    if unthinned_pairs:
        raw = _pairs(name, overrides, seconds, tmp / "unthinned", unthinned_pairs,
                     domain_id, client, 0.0)
        out["foxglove_cost_fraction_unthinned"] = raw["foxglove_cost_fraction"]
        out["foxglove_ratios_unthinned"] = raw["foxglove_ratios"]
        out["foxglove_client_frames_unthinned"] = raw["foxglove_client_frames"]
    return out


def _pairs(name: str, overrides: tuple[str, ...], seconds: float, tmp: Path, pairs: int,
           domain_id: int | None, client: bool, max_rate_hz: float) -> dict[str, Any]:
    """Alternate ``pairs`` lockstep runs without / with the bridge (and a client);
    ``domain_id``: ROS_DOMAIN_ID of the runs (default: a fresh one each); ``client``:
    False runs the bridge with nobody connected (what the bridge alone costs)."""
    try:
        import websockets  # noqa: F401
    except ImportError:
        client = False
    without, with_, frames, cpu0, cpu1 = [], [], [], [], []
    for k in range(pairs):
        rtf, cpu = _lockstep(name, overrides, seconds, tmp / f"plain-{k}", None, domain_id)
        without.append(rtf)
        cpu0.append(cpu)
        port = _free_port()
        sub = _Subscriber(port) if client else None
        if sub is not None:
            sub.start()
        try:
            rtf, cpu = _lockstep(name, overrides, seconds, tmp / f"foxglove-{k}", port,
                                 domain_id, max_rate_hz)
            with_.append(rtf)
            cpu1.append(cpu)
        finally:
            if sub is not None:
                sub.stop.set()
                sub.join(5.0)
                frames.append(sub.frames)
    ratios = [w / p for w, p in zip(with_, without, strict=True)]
    return {"rtf_lockstep_no_foxglove": statistics.median(without),
            "rtf_lockstep_foxglove": statistics.median(with_),
            "foxglove_cost_fraction": 1.0 - statistics.median(ratios),
            "foxglove_pairs": pairs, "foxglove_ratios": ratios,
            "foxglove_client": "subscribed to every channel" if client
            else "none",
            "foxglove_client_frames": frames,
            "graph_cpu_s_per_sim_s_no_foxglove": statistics.median(cpu0),
            "graph_cpu_s_per_sim_s_foxglove": statistics.median(cpu1)}
