"""A minimal Foxglove WebSocket protocol client for the live-view tests (``websockets``).

Speaks what Foxglove's app speaks to a foxglove-sdk server: subprotocol
``foxglove.sdk.v1``; JSON text frames ``serverInfo``, ``advertise``, ``subscribe``,
``getParameters``/``setParameters`` → ``parameterValues``; binary frames opcode 1
(message data: u32 subscription id, u64 log time [ns], payload) and opcode 2 (time).
"""

from __future__ import annotations

import json
import struct
import time
from collections import defaultdict
from dataclasses import dataclass, field
from typing import Any

from websockets.sync.client import connect

SUBPROTOCOL = "foxglove.sdk.v1"


def connect_retry(url: str, timeout_s: float = 60.0) -> Any:
    """Connect, retrying while the server is not up yet."""
    t_end = time.monotonic() + timeout_s
    while True:
        try:
            return connect(url, subprotocols=[SUBPROTOCOL], max_size=None, open_timeout=5,
                           legacy=True)
        except (OSError, TimeoutError):
            if time.monotonic() > t_end:
                raise
            time.sleep(0.2)


@dataclass
class Received:
    """Everything a session received."""

    server_info: dict[str, Any] = field(default_factory=dict)
    channels: dict[str, dict[str, Any]] = field(default_factory=dict)  # topic → advert
    messages: dict[str, list[tuple[int, bytes]]] = field(default_factory=lambda: defaultdict(list))
    times: list[int] = field(default_factory=list)
    parameters: dict[str, list[dict[str, Any]]] = field(default_factory=dict)  # id → params


class FoxgloveClient:
    """Subscribe to every advertised channel and collect what arrives."""

    def __init__(self, url: str, timeout_s: float = 60.0) -> None:
        self.ws = connect_retry(url, timeout_s)
        self.got = Received()
        self._subs: dict[int, str] = {}
        self._next = 1

    def close(self) -> None:
        self.ws.close()

    def _handle(self, frame: str | bytes) -> None:
        if isinstance(frame, bytes):
            op = frame[0]
            if op == 1:
                sub, t = struct.unpack_from("<IQ", frame, 1)
                self.got.messages[self._subs[sub]].append((t, frame[13:]))
            elif op == 2:
                self.got.times.append(struct.unpack_from("<Q", frame, 1)[0])
            return
        msg = json.loads(frame)
        op = msg.get("op")
        if op == "serverInfo":
            self.got.server_info = msg
        elif op == "advertise":
            new = []
            for ch in msg["channels"]:
                self.got.channels[ch["topic"]] = ch
                new.append(ch)
            self._subscribe(new)
        elif op == "parameterValues":
            self.got.parameters[msg.get("id", "")] = msg["parameters"]

    def _subscribe(self, channels: list[dict[str, Any]]) -> None:
        subs = []
        for ch in channels:
            self._subs[self._next] = ch["topic"]
            subs.append({"id": self._next, "channelId": ch["id"]})
            self._next += 1
        if subs:
            self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def pump(self, seconds: float) -> None:
        """Receive for ``seconds`` (returns early when the server closes)."""
        t_end = time.monotonic() + seconds
        while (left := t_end - time.monotonic()) > 0:
            try:
                self._handle(self.ws.recv(timeout=min(left, 0.5)))
            except TimeoutError:
                continue
            except Exception:  # connection closed by the server at the end of the run
                return

    def request(self, op: str, req_id: str, timeout_s: float = 20.0, **body: Any
                ) -> list[dict[str, Any]]:
        """Send ``getParameters``/``setParameters`` and wait for its ``parameterValues``."""
        self.ws.send(json.dumps({"op": op, "id": req_id, **body}))
        t_end = time.monotonic() + timeout_s
        while req_id not in self.got.parameters:
            if time.monotonic() > t_end:
                raise TimeoutError(f"no parameterValues for {op} {req_id}")
            try:
                self._handle(self.ws.recv(timeout=0.5))
            except TimeoutError:
                continue
        return self.got.parameters[req_id]

    def count(self, topic: str) -> int:
        return len(self.got.messages.get(topic, []))


def decode_cdr(channel: dict[str, Any], payload: bytes) -> Any:
    """Deserialize ``payload`` with the ``ros2msg`` schema the channel advertised (parsed
    afresh, so a schema that does not match the bytes fails)."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    assert channel["encoding"] == "cdr" and channel["schemaEncoding"] == "ros2msg"
    name, text = channel["schemaName"], channel["schema"]
    parts = [p.strip() for p in text.split("=" * 80)]
    types = dict(get_types_from_msg(parts[0], name))
    for part in parts[1:]:
        head, _, body = part.partition("\n")
        dep = head.removeprefix("MSG: ").strip()
        pkg, _, typ = dep.partition("/")
        types.update(get_types_from_msg(body, f"{pkg}/msg/{typ.split('/')[-1]}"))
    ts = get_typestore(Stores.EMPTY)
    ts.register(types)
    return ts.deserialize_cdr(payload, name)


def decode_protobuf(channel: dict[str, Any], payload: bytes) -> Any:
    """Decode ``payload`` with the protobuf FileDescriptorSet the channel advertised."""
    import base64

    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    assert channel["encoding"] == "protobuf" and channel["schemaEncoding"] == "protobuf"
    fds = descriptor_pb2.FileDescriptorSet.FromString(base64.b64decode(channel["schema"]))
    pool = descriptor_pool.DescriptorPool()
    for fd in fds.file:
        pool.Add(fd)
    cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(channel["schemaName"]))
    return cls.FromString(payload)


#: Messages per sim second of each live channel (lar_msgs.topics: truth 100 Hz; sensors,
#: GPS, commands, the 50-sample winch batch, /clock at window ends and the scene: 10 Hz).
TRUTH = ("/lar/truth/platform", "/lar/truth/aerostat")


def expected_rates(topics: list[str]) -> dict[str, float]:
    return {t: 100.0 if t in TRUTH else 10.0 for t in topics}


def rates(c: FoxgloveClient, topics: list[str], t0: int, t1: int) -> dict[str, float]:
    """Messages per sim second of each topic with log times in [t0, t1) [ns]."""
    return {t: sum(t0 <= s < t1 for s, _ in c.got.messages.get(t, [])) / ((t1 - t0) * 1e-9)
            for t in topics}


def set_kp_during_run(c: FoxgloveClient, at_ns: int, kp: float) -> tuple[Any, Any, int]:
    """Wait until sim time ``at_ns``, set the controller's K_P, read it back; returns
    (set reply, get reply, sim time of the set [ns])."""
    while not c.got.messages.get("/clock") or c.got.messages["/clock"][-1][0] < at_ns:
        c.pump(0.05)
    back = c.request("setParameters", "kp", parameters=[
        {"name": "/lar_controller.kp", "value": kp}])
    t_set = c.got.messages["/clock"][-1][0]
    got = c.request("getParameters", "get", parameterNames=["/lar_controller.kp"])
    return back, got, t_set


def command_jitter(c: FoxgloveClient, t0: int, t1: int) -> float:
    """Std of the tick-to-tick change of the winch commands with log times in [t0, t1)."""
    import numpy as np

    ch = c.got.channels["/lar/winch/commands"]
    u = np.array([np.asarray(decode_cdr(ch, d).data) for t, d in
                  c.got.messages["/lar/winch/commands"] if t0 <= t < t1])
    return float(np.std(np.diff(u, axis=0)))
