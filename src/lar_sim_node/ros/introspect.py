"""Introspection of a running graph without the ros2 CLI: topics and parameters.

Used by ``lar topic`` and ``lar param``. Each function joins the graph's domain (the
``ROS_DOMAIN_ID`` of the environment or the one given) with LOCALHOST discovery, does its
job and leaves.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from lar_msgs import convert as cv
from lar_msgs.topics import TOPIC_BY_NAME
from lar_sim_node.errors import LarError

__all__ = [
    "IntrospectionError",
    "describe_params",
    "dump_params",
    "echo",
    "get_param",
    "hz",
    "list_params",
    "list_topics",
    "session",
    "set_param",
]


class IntrospectionError(LarError, RuntimeError):
    """The graph could not be reached or refused the request."""


@contextmanager
def session(domain_id: int | None = None, *, network: bool = False) -> Iterator[Any]:
    """An rclpy node of our own on the graph's domain (yields the node)."""
    import rclpy
    from rclpy.node import Node
    from rclpy.signals import SignalHandlerOptions

    if not network:
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    if domain_id is not None:
        os.environ["ROS_DOMAIN_ID"] = str(domain_id)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=domain_id,
               signal_handler_options=SignalHandlerOptions.NO)
    node = Node(f"lar_cli_{os.getpid()}", context=ctx, start_parameter_services=False)
    try:
        yield node
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)


def _spin(node: Any, seconds: float, until: Callable[[], bool] | None = None) -> None:
    from rclpy.executors import SingleThreadedExecutor

    ex = SingleThreadedExecutor(context=node.context)
    ex.add_node(node)
    end = time.perf_counter() + seconds
    try:
        while (left := end - time.perf_counter()) > 0 and not (until and until()):
            ex.spin_once(timeout_sec=min(left, 0.1))
    finally:
        ex.remove_node(node)
        ex.shutdown()


def list_topics(node: Any, wait_s: float = 5.0,
                settle_s: float = 3.0) -> list[tuple[str, list[str]]]:
    """Topic names and types seen on the graph.

    Discovery can take seconds (up to 3.2 s measured on loopback), so this waits until the
    list, with something beyond our own node's topics, has not changed for
    ``settle_s``, or until ``wait_s`` has passed.
    """
    own = {"/rosout", "/parameter_events"}
    end = time.perf_counter() + wait_s
    seen: dict[str, list[str]] = {}
    stable_since = time.perf_counter()
    while time.perf_counter() < end:
        _spin(node, 0.1)
        grew = False
        for name, types in node.get_topic_names_and_types():
            if name not in seen:
                seen[name], grew = list(types), True
        if grew:
            stable_since = time.perf_counter()
        elif set(seen) - own and time.perf_counter() - stable_since >= settle_s:
            break
    return sorted(seen.items())


def _qos_and_type(node: Any, topic: str, wait_s: float) -> tuple[Any, Any]:
    from lar_msgs.ros.qos import to_rclpy

    if topic in TOPIC_BY_NAME:
        row = TOPIC_BY_NAME[topic]
        return cv.msg_class(row.msg_type), to_rclpy(row.qos)
    end = time.perf_counter() + wait_s
    while time.perf_counter() < end:
        for name, types in node.get_topic_names_and_types():
            if name == topic and types:
                return cv.msg_class(types[0]), 10
        _spin(node, 0.1)
    raise IntrospectionError(f"topic {topic!r}: not in the lar_msgs table and not seen on "
                             f"the graph within {wait_s} s")


def echo(node: Any, topic: str, *, count: int = 1, timeout_s: float = 10.0,
         on_message: Callable[[Any], None] | None = None) -> list[Any]:
    """Receive ``count`` messages of ``topic`` (raises if none arrive in ``timeout_s``)."""
    msg_type, qos = _qos_and_type(node, topic, timeout_s)
    got: list[Any] = []

    def cb(msg: Any) -> None:
        got.append(msg)
        if on_message is not None:
            on_message(msg)

    sub = node.create_subscription(msg_type, topic, cb, qos)
    _spin(node, timeout_s, until=lambda: len(got) >= count)
    node.destroy_subscription(sub)
    if not got:
        raise IntrospectionError(f"topic {topic!r}: no message within {timeout_s} s")
    return got[:count]


def hz(node: Any, topic: str, *, window_s: float = 3.0) -> dict[str, float]:
    """Wall-clock rate of ``topic`` over ``window_s`` (and the sim-time rate from stamps)."""
    msg_type, qos = _qos_and_type(node, topic, window_s)
    wall: list[float] = []
    stamps: list[float] = []

    def cb(msg: Any) -> None:
        wall.append(time.perf_counter())
        header = getattr(msg, "header", None)
        if header is not None:
            stamps.append(cv.time_from_msg(header.stamp))
        elif hasattr(msg, "clock"):
            stamps.append(cv.clock_from_msg(msg))

    sub = node.create_subscription(msg_type, topic, cb, qos)
    _spin(node, window_s)
    node.destroy_subscription(sub)
    out = {"messages": float(len(wall)), "rate_hz": 0.0, "sim_rate_hz": 0.0}
    if len(wall) > 1:
        out["rate_hz"] = (len(wall) - 1) / (wall[-1] - wall[0])
    if len(stamps) > 1 and stamps[-1] > stamps[0]:
        out["sim_rate_hz"] = (len(stamps) - 1) / (stamps[-1] - stamps[0])
    return out


def _client(node: Any, target: str, timeout_s: float) -> Any:
    from rclpy.parameter_client import AsyncParameterClient

    client = AsyncParameterClient(node, target)
    ok: list[bool] = []
    end = time.perf_counter() + timeout_s
    while time.perf_counter() < end and not ok:
        if client.services_are_ready():
            ok.append(True)
        else:
            _spin(node, 0.1)
    if not ok:
        raise IntrospectionError(f"node {target!r}: parameter services not found within "
                                 f"{timeout_s} s")
    return client


def _wait(node: Any, future: Any, timeout_s: float, what: str) -> Any:
    _spin(node, timeout_s, until=future.done)
    if not future.done():
        raise IntrospectionError(f"{what}: no answer within {timeout_s} s")
    return future.result()


def _node_name(name: str) -> str:
    name = name.lstrip("/")
    return name if name.startswith("lar_") or name.startswith("/") else f"lar_{name}"


def get_param(node: Any, target: str, name: str, timeout_s: float = 30.0) -> object:
    """Value of parameter ``name`` of node ``target`` (``controller`` = ``lar_controller``)."""
    from rclpy.parameter import parameter_value_to_python

    target = _node_name(target)
    client = _client(node, target, timeout_s)
    res = _wait(node, client.get_parameters([name]), timeout_s, f"{target} get {name}")
    if not res.values or res.values[0].type == 0:
        raise IntrospectionError(f"node {target!r}: no parameter {name!r}")
    return parameter_value_to_python(res.values[0])


def set_param(node: Any, target: str, name: str, value: object,
              timeout_s: float = 30.0) -> None:
    """Set parameter ``name`` of ``target``; raise with the node's reason if refused."""
    from rclpy.parameter import Parameter

    target = _node_name(target)
    client = _client(node, target, timeout_s)
    res = _wait(node, client.set_parameters([Parameter(name, value=value)]), timeout_s,
                f"{target} set {name}")
    r = res.results[0]
    if not r.successful:
        raise IntrospectionError(f"node {target!r} refused {name}={value!r}: {r.reason}")


def list_params(node: Any, target: str, timeout_s: float = 30.0) -> list[str]:
    """Sorted names of every parameter of ``target``."""
    target = _node_name(target)
    client = _client(node, target, timeout_s)
    res = _wait(node, client.list_parameters([], 0), timeout_s, f"{target} list")
    return sorted(res.result.names)


#: rcl_interfaces ParameterType numbers → names shown by ``lar param describe``.
_TYPE_NAMES = {1: "bool", 2: "integer", 3: "double", 4: "string", 5: "byte_array",
               6: "bool_array", 7: "integer_array", 8: "double_array", 9: "string_array"}


def describe_params(node: Any, target: str, names: list[str] | None = None,
                    timeout_s: float = 30.0) -> list[dict[str, object]]:
    """Descriptors of ``names`` (default: all) of ``target`` as plain dicts: name, type,
    description, constraints, read_only, range ``[from, to]`` when the node gave one."""
    target = _node_name(target)
    names = names or list_params(node, target, timeout_s)
    client = _client(node, target, timeout_s)
    res = _wait(node, client.describe_parameters(names), timeout_s, f"{target} describe")
    out: list[dict[str, object]] = []
    for d in res.descriptors:
        row: dict[str, object] = {"name": d.name, "type": _TYPE_NAMES.get(d.type, "not set"),
                                  "description": d.description,
                                  "constraints": d.additional_constraints,
                                  "read_only": bool(d.read_only)}
        for r in list(d.floating_point_range) + list(d.integer_range):
            row["range"] = [r.from_value, r.to_value]
        out.append(row)
    unknown = [n for n, d in zip(names, res.descriptors, strict=False) if d.type == 0]
    if unknown:
        raise IntrospectionError(f"node {target!r}: no parameter {', '.join(map(repr, unknown))}")
    return out


def dump_params(node: Any, target: str, timeout_s: float = 30.0) -> dict[str, object]:
    """Every parameter of ``target`` as ``{node: {"ros__parameters": {...}}}`` (the
    params-file layout ``--params-file`` reads back)."""
    from rclpy.parameter import parameter_value_to_python

    target = _node_name(target)
    names = list_params(node, target, timeout_s)
    client = _client(node, target, timeout_s)
    res = _wait(node, client.get_parameters(names), timeout_s, f"{target} dump")
    values = {n: parameter_value_to_python(v) for n, v in zip(names, res.values, strict=True)}
    return {target: {"ros__parameters": values}}
